// Edge flips of planar triangulations (geodesia.meshing.flips) for the two gains the codec
// uses, total variation and L2 error of a P1 function: the rounds of flip_edges (interior
// edges, convex quads, each triangle's best edge, the flips that both triangles chose)
// with the numpy code's arithmetic and orders, so the same faces come out.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>
#include <vector>

#include "raster.hpp"

namespace geodesia {

// Interior edges: (a, b) in triangle t1 = (a, b, c) and (b, a) in t2 = (b, a, d), by key
// min(a, b) nv + max(a, b) (edge_table: a stable sort of the 3 m half-edges by key).
struct Edges {
    std::vector<int64_t> a, b, c, d, t1, t2, key;
    size_t size() const { return a.size(); }
};
inline Edges edge_table(const int64_t* f, int64_t m, int64_t nv) {
    std::vector<int64_t> key(static_cast<size_t>(3 * m)), order(static_cast<size_t>(3 * m));
    for (int64_t h = 0; h < 3 * m; ++h) {
        const int64_t a = f[h], b = f[3 * (h / 3) + (h % 3 + 1) % 3];
        key[h] = std::min(a, b) * nv + std::max(a, b);
    }
    std::iota(order.begin(), order.end(), int64_t(0));
    std::stable_sort(order.begin(), order.end(), [&](int64_t x, int64_t y) { return key[x] < key[y]; });
    Edges e;
    for (size_t q = 0; q + 1 < order.size(); ++q) {
        const int64_t i = order[q], j = order[q + 1];
        if (key[i] != key[j]) continue;
        e.a.push_back(f[i]), e.b.push_back(f[3 * (i / 3) + (i % 3 + 1) % 3]), e.c.push_back(f[3 * (i / 3) + (i % 3 + 2) % 3]);
        e.d.push_back(f[3 * (j / 3) + (j % 3 + 2) % 3]), e.t1.push_back(i / 3), e.t2.push_back(j / 3), e.key.push_back(key[i]);
    }
    return e;
}

inline double signed_area(const double* p, int64_t i, int64_t j, int64_t k) {
    const double *a = p + 2 * i, *b = p + 2 * j, *c = p + 2 * k;
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

// Both new triangles (c, a, d) and (d, b, c) counter-clockwise (convex_edges).
inline bool convex(const double* p, const int64_t* f, const Edges& e, size_t q) {
    const int64_t* u = f + 3 * e.t1[q];
    const int64_t* v = f + 3 * e.t2[q];
    const double scale = std::fabs(signed_area(p, u[0], u[1], u[2])) + std::fabs(signed_area(p, v[0], v[1], v[2]));
    return signed_area(p, e.c[q], e.a[q], e.d[q]) > 1e-9 * scale && signed_area(p, e.d[q], e.b[q], e.c[q]) > 1e-9 * scale;
}

// area * |grad| of the linear function of values on triangle (i, j, k), twice (flips._tv)
inline double tv(const double* p, const double* v, int64_t i, int64_t j, int64_t k) {
    const double dv1 = v[j] - v[i], dv2 = v[k] - v[i];
    const double e10 = p[2 * j] - p[2 * i], e11 = p[2 * j + 1] - p[2 * i + 1];
    const double e20 = p[2 * k] - p[2 * i], e21 = p[2 * k + 1] - p[2 * i + 1];
    return std::hypot(dv1 * e21 - dv2 * e11, dv2 * e10 - dv1 * e20);
}

// The edges to flip together (select_flips): among ok ones, by gain (largest first, ties by
// key), each triangle votes for its first; an edge both its triangles chose is taken.
inline std::vector<int64_t> select_flips(const std::vector<double>& g, const std::vector<uint8_t>& ok, const Edges& e,
                                         int64_t m) {
    std::vector<int64_t> cand;
    for (size_t q = 0; q < e.size(); ++q)
        if (ok[q]) cand.push_back(static_cast<int64_t>(q));
    std::stable_sort(cand.begin(), cand.end(),
                     [&](int64_t x, int64_t y) { return -g[x] < -g[y] || (-g[x] == -g[y] && e.key[x] < e.key[y]); });
    std::vector<int64_t> best(static_cast<size_t>(m), static_cast<int64_t>(cand.size()));
    for (size_t r = 0; r < cand.size(); ++r) {
        int64_t& b1 = best[e.t1[cand[r]]];
        int64_t& b2 = best[e.t2[cand[r]]];
        b1 = std::min<int64_t>(b1, r), b2 = std::min<int64_t>(b2, r);
    }
    std::vector<int64_t> take;
    for (size_t r = 0; r < cand.size(); ++r)
        if (best[e.t1[cand[r]]] == int64_t(r) && best[e.t2[cand[r]]] == int64_t(r)) take.push_back(cand[r]);
    return take;
}

// The faces with the edges take (sharing no triangle) flipped (apply_flips).
inline void apply_flips(int64_t* f, const Edges& e, const std::vector<int64_t>& take) {
    for (const int64_t q : take) f[3 * e.t1[q]] = e.c[q], f[3 * e.t1[q] + 1] = e.a[q], f[3 * e.t1[q] + 2] = e.d[q];
    for (const int64_t q : take) f[3 * e.t2[q]] = e.d[q], f[3 * e.t2[q] + 1] = e.b[q], f[3 * e.t2[q] + 2] = e.c[q];
}

// Rounds of flips while the gain is above tol times its largest value (flip_edges), faces
// (m, 3) counter-clockwise, flipped in place. gain(faces, edges, ok, out): the gain of the ok
// edges (0 elsewhere).
template <class Gain>
void flip_rounds(const double* p, int64_t nv, int64_t* f, int64_t m, int max_rounds, double tol, Gain&& gain) {
    for (int round = 0; round < max_rounds; ++round) {
        const Edges e = edge_table(f, m, nv);
        if (e.size() == 0) return;
        std::vector<uint8_t> ok(e.size());
        for (size_t q = 0; q < e.size(); ++q) ok[q] = convex(p, f, e, q);
        std::vector<double> g(e.size(), 0.0);
        gain(f, e, ok, g);
        double top = 0.0;
        for (size_t q = 0; q < e.size(); ++q) top = std::max(top, std::fabs(g[q]));
        const double bar = tol * std::max(top, 1e-300);
        bool any = false;
        for (size_t q = 0; q < e.size(); ++q) any |= (ok[q] = ok[q] && g[q] > bar);
        if (!any) return;
        apply_flips(f, e, select_flips(g, ok, e, m));
    }
}

// tv_flips: the total variation of the P1 function of values.
inline void tv_flips(const double* p, int64_t nv, int64_t* f, int64_t m, const double* v, int max_rounds, double tol) {
    flip_rounds(p, nv, f, m, max_rounds, tol, [&](const int64_t* fc, const Edges& e, const std::vector<uint8_t>& ok,
                                                   std::vector<double>& g) {
        for (size_t q = 0; q < e.size(); ++q) {
            if (!ok[q]) continue;
            const int64_t *u = fc + 3 * e.t1[q], *w = fc + 3 * e.t2[q];
            const double old = tv(p, v, u[0], u[1], u[2]) + tv(p, v, w[0], w[1], w[2]);
            g[q] = old - (tv(p, v, e.c[q], e.a[q], e.d[q]) + tv(p, v, e.d[q], e.b[q], e.c[q]));
        }
    });
}

// The squared error of the P1 function on one triangle (triangle_errors, raster.hpp).
inline double triangle_error(const double* p, int64_t w, int64_t h, const double* v, const double* image, int64_t i,
                             int64_t j, int64_t k) {
    const int64_t tri[3] = {i, j, k};
    const RasterGrid g{p, tri, h, w};
    double err;
    triangle_errors(g, 1, v, image, &err);
    return err;
}

// The L2 gains of flips (flips.l2_gains): the errors of the triangles (i, j, k), in that
// order (the scan and the arithmetic depend on it), computed once and kept, for the rounds
// of one set of values and image.
class L2Gains {
public:
    L2Gains(const double* p, const double* v, const double* image, int64_t h, int64_t w)
        : p_(p), v_(v), image_(image), h_(h), w_(w) {}
    double error(int64_t i, int64_t j, int64_t k) {
        const auto [it, fresh] = cache_.try_emplace(Tri{i, j, k}, 0.0);
        if (fresh) it->second = triangle_error(p_, w_, h_, v_, image_, i, j, k);
        return it->second;
    }
    // g[q] for the ok edges of faces fc
    void operator()(const int64_t* fc, const Edges& e, const std::vector<uint8_t>& ok, std::vector<double>& g) {
        for (size_t q = 0; q < e.size(); ++q) {
            if (!ok[q]) continue;
            const int64_t *u = fc + 3 * e.t1[q], *x = fc + 3 * e.t2[q];
            const double n1 = error(e.c[q], e.a[q], e.d[q]), n2 = error(e.d[q], e.b[q], e.c[q]);
            g[q] = error(u[0], u[1], u[2]) + error(x[0], x[1], x[2]) - n1 - n2;
        }
    }

private:
    struct Tri {
        int64_t i, j, k;
        bool operator==(const Tri& o) const { return i == o.i && j == o.j && k == o.k; }
    };
    struct Hash {
        size_t operator()(const Tri& t) const {
            uint64_t x = static_cast<uint64_t>(t.i) * 0x9E3779B97F4A7C15ull;
            x ^= static_cast<uint64_t>(t.j) + 0x7F4A7C159E3779B9ull + (x << 6) + (x >> 2);
            x ^= static_cast<uint64_t>(t.k) + 0x94D049BB133111EBull + (x << 6) + (x >> 2);
            return static_cast<size_t>(x);
        }
    };
    const double *p_, *v_, *image_;
    int64_t h_, w_;
    std::unordered_map<Tri, double, Hash> cache_;
};

// l2_flips: the squared error of the P1 function of values against image (h, w).
inline void l2_flips(const double* p, int64_t nv, int64_t* f, int64_t m, const double* v, const double* image, int64_t h,
                     int64_t w, int max_rounds, double tol) {
    L2Gains gains(p, v, image, h, w);
    flip_rounds(p, nv, f, m, max_rounds, tol, gains);
}

}  // namespace geodesia
