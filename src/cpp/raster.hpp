// Scanline rasterisation of planar triangles on the pixel grid (geodesia.meshing.raster):
// the pixels of each closed triangle row by row, their barycentric coordinates, which
// triangle holds each pixel, and the squared error of a P1 function on each triangle. The
// arithmetic is that of the vectorised numpy code it replaces, operation for operation, so
// the results are the same to the bit: vertices sorted by row (stably), the rows between
// ceil(top - eps) and floor(bottom + eps) clipped to the grid, on each row the columns
// between the long side and the short one (by the same formulas), eps = 1e-9.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace geodesia {

struct RasterGrid {
    const double* points;  // (n, 2) (row, col), finite
    const int64_t* faces;  // (m, 3) indices into points
    int64_t h, w;          // the pixel grid, h, w >= 1
};

// Barycentric coordinates of (r, q) in the triangle (a, b, c) (each (row, col)).
inline void barycentric(const double* a, const double* b, const double* c, double r, double q, double* out) {
    const double d = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    const double l1 = ((r - a[0]) * (c[1] - a[1]) - (q - a[1]) * (c[0] - a[0])) / d;
    const double l2 = ((b[0] - a[0]) * (q - a[1]) - (b[1] - a[1]) * (r - a[0])) / d;
    out[0] = 1.0 - l1 - l2, out[1] = l1, out[2] = l2;
}

// f(row, c_lo, c_hi) for each row of triangle t with columns c_lo..c_hi (inclusive) in it.
template <class F>
void scan_triangle(const RasterGrid& g, int64_t t, F&& f) {
    constexpr double eps = 1e-9;
    const double* v[3];
    for (int k = 0; k < 3; ++k) v[k] = g.points + 2 * g.faces[3 * t + k];
    // stable sort of the three vertices by row
    if (v[1][0] < v[0][0]) std::swap(v[0], v[1]);
    if (v[2][0] < v[1][0]) {
        std::swap(v[1], v[2]);
        if (v[1][0] < v[0][0]) std::swap(v[0], v[1]);
    }
    const double area =
        std::fabs((v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[1][1] - v[0][1]) * (v[2][0] - v[0][0]));
    if (!(area > 0)) return;
    const auto clip = [](double x, int64_t hi) { return static_cast<int64_t>(std::min(std::max(x, 0.0), double(hi))); };
    const int64_t r_lo = clip(std::ceil(v[0][0] - eps), g.h - 1), r_hi = clip(std::floor(v[2][0] + eps), g.h - 1);
    for (int64_t row = r_lo; row <= r_hi; ++row) {
        const double y = static_cast<double>(row);
        const double x_long = v[0][1] + (y - v[0][0]) * (v[2][1] - v[0][1]) / (v[2][0] - v[0][0]);
        const bool upper = (y <= v[1][0]) && (v[1][0] > v[0][0]);
        const double x_short = upper ? v[0][1] + (y - v[0][0]) * (v[1][1] - v[0][1]) / (v[1][0] - v[0][0])
                                     : v[1][1] + (y - v[1][0]) * (v[2][1] - v[1][1]) / (v[2][0] - v[1][0]);
        if (!(std::isfinite(x_long) && std::isfinite(x_short))) continue;
        const int64_t c_lo = clip(std::ceil(std::min(x_long, x_short) - eps), g.w - 1);
        const int64_t c_hi = clip(std::floor(std::max(x_long, x_short) + eps), g.w - 1);
        if (c_hi >= c_lo) f(row, c_lo, c_hi);
    }
}

// The triangle's vertices in their own order
inline void corners(const RasterGrid& g, int64_t t, const double** a) {
    for (int k = 0; k < 3; ++k) a[k] = g.points + 2 * g.faces[3 * t + k];
}

// Every (pixel, triangle) pair of the triangles [0, m) in order, rows then columns, with
// barycentric coordinates (appended to pix, tri, bary).
inline void scan_pixels(const RasterGrid& g, int64_t m, std::vector<int64_t>& pix, std::vector<int64_t>& tri,
                        std::vector<double>& bary) {
    size_t k = 0;  // (counted first: the vectors are allocated once)
    for (int64_t t = 0; t < m; ++t) scan_triangle(g, t, [&](int64_t, int64_t c0, int64_t c1) { k += c1 - c0 + 1; });
    pix.reserve(pix.size() + k), tri.reserve(tri.size() + k), bary.reserve(bary.size() + 3 * k);
    for (int64_t t = 0; t < m; ++t) {
        const double* a[3];
        corners(g, t, a);
        scan_triangle(g, t, [&](int64_t row, int64_t c0, int64_t c1) {
            for (int64_t c = c0; c <= c1; ++c) {
                pix.push_back(row * g.w + c);
                tri.push_back(t);
                double b[3];
                barycentric(a[0], a[1], a[2], static_cast<double>(row), static_cast<double>(c), b);
                bary.insert(bary.end(), b, b + 3);
            }
        });
    }
}

// Which triangle holds each pixel (the last one, by index, of those whose closed triangle
// holds it; -1: none), into owner (h w).
inline void pixel_owners(const RasterGrid& g, int64_t m, int64_t* owner) {
    std::fill(owner, owner + g.h * g.w, int64_t(-1));
    for (int64_t t = 0; t < m; ++t)
        scan_triangle(g, t, [&](int64_t row, int64_t c0, int64_t c1) { std::fill(owner + row * g.w + c0, owner + row * g.w + c1 + 1, t); });
}

// The squared error of the P1 function of values against image on each triangle's own
// pixels (a pixel on a shared side counts in each), into err (m).
inline void triangle_errors(const RasterGrid& g, int64_t m, const double* values, const double* image, double* err) {
    for (int64_t t = 0; t < m; ++t) {
        const double* a[3];
        corners(g, t, a);
        const int64_t* f = g.faces + 3 * t;
        const double v0 = values[f[0]], v1 = values[f[1]], v2 = values[f[2]];
        double sum = 0.0;
        scan_triangle(g, t, [&](int64_t row, int64_t c0, int64_t c1) {
            for (int64_t c = c0; c <= c1; ++c) {
                double b[3];
                barycentric(a[0], a[1], a[2], static_cast<double>(row), static_cast<double>(c), b);
                // (the order numpy's einsum("ij,ij->i") sums three terms in)
                const double e = ((b[0] * v0 + b[2] * v2) + b[1] * v1) - image[row * g.w + c];
                sum += e * e;
            }
        });
        err[t] = sum;
    }
}

// The normal equations of the L2 fit of P1 values on a raster (pixel k: pixel[k], in
// increasing order, held by triangle face[k] with weights[3 k..3 k + 3)): A^T A as CSR
// (sorted columns, exact zeros dropped) and A^T f, every entry summed pixel by pixel in
// increasing pixel order, as scipy's sparse products sum them (so the same to the bit).
struct NormalEquations {
    std::vector<int64_t> indptr, indices;
    std::vector<double> data, rhs;
};
inline NormalEquations p1_normal_equations(const int64_t* pixel, const int64_t* face, const double* weights, int64_t k,
                                           const int64_t* faces, int64_t m, int64_t nv, const double* image) {
    NormalEquations out;
    std::vector<uint8_t> used(static_cast<size_t>(m), 0);
    for (int64_t q = 0; q < k; ++q) used[face[q]] = 1;
    std::vector<int64_t> keys;  // i nv + j of every pair of vertices of a triangle that holds a pixel
    for (int64_t t = 0; t < m; ++t)
        if (used[t])
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) keys.push_back(faces[3 * t + a] * nv + faces[3 * t + b]);
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    out.indptr.assign(static_cast<size_t>(nv) + 1, 0);
    for (const int64_t key : keys) ++out.indptr[key / nv + 1], out.indices.push_back(key % nv);
    for (int64_t i = 0; i < nv; ++i) out.indptr[i + 1] += out.indptr[i];
    std::vector<int64_t> slot(static_cast<size_t>(9 * m), -1);  // per triangle, where its 9 pairs sum
    for (int64_t t = 0; t < m; ++t)
        if (used[t])
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) {
                    const int64_t key = faces[3 * t + a] * nv + faces[3 * t + b];
                    slot[9 * t + 3 * a + b] = std::lower_bound(keys.begin(), keys.end(), key) - keys.begin();
                }
    out.data.assign(keys.size(), 0.0);
    out.rhs.assign(static_cast<size_t>(nv), 0.0);
    for (int64_t q = 0; q < k; ++q) {
        const double* w = weights + 3 * q;
        const int64_t* s = slot.data() + 9 * face[q];
        const int64_t* f = faces + 3 * face[q];
        for (int a = 0; a < 3; ++a) {
            for (int b = 0; b < 3; ++b) out.data[s[3 * a + b]] += w[a] * w[b];
            out.rhs[f[a]] += w[a] * image[pixel[q]];
        }
    }
    // exact zeros dropped (scipy's products store none)
    int64_t at = 0;
    for (int64_t i = 0, e = 0; i < nv; ++i) {
        for (const int64_t end = out.indptr[i + 1]; e < end; ++e)
            if (out.data[e] != 0) out.data[at] = out.data[e], out.indices[at++] = out.indices[e];
        out.indptr[i + 1] = at;
    }
    out.data.resize(static_cast<size_t>(at));
    out.indices.resize(static_cast<size_t>(at));
    return out;
}

// The P1 image of values on a raster, at its pixels (out[k] for pixel k), summed as numpy's
// einsum("ij,ij->i") sums three terms.
inline void p1_render(const int64_t* face, const double* weights, int64_t k, const int64_t* faces, const double* values,
                      double* out) {
    for (int64_t q = 0; q < k; ++q) {
        const double* w = weights + 3 * q;
        const int64_t* f = faces + 3 * face[q];
        out[q] = (w[0] * values[f[0]] + w[2] * values[f[2]]) + w[1] * values[f[1]];
    }
}

}  // namespace geodesia
