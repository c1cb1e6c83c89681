// Grid geometry: index arithmetic, padding, per-axis spacing.
//
// A grid has two index spaces:
//  * the C-order index i into the user's arrays (cost, distance, labels), stride[k];
//  * the index p into an array padded with kPad layers on every side, pstride[k]. A
//    solver that stores a sentinel in the padding (the isotropic march: NaN distances;
//    A*: wall states) reads neighbours and second neighbours in its inner loop without
//    bounds checks.
// Moving to a neighbour along axis k adds stride[k] to i and pstride[k] to p. The
// Riemannian solver uses the unpadded index only (its stencils record which neighbours
// lie inside the grid).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace geodesia {

constexpr int kPad = 2;  // second-order stencils look two points away

template <int D>
struct Grid {
    std::array<int64_t, D> n{}, stride{}, pn{}, pstride{};
    std::array<double, D> h{};
    int64_t size = 1, psize = 1;

    Grid(const int64_t* shape, const double* spacing) {
        for (int k = 0; k < D; ++k) {
            if (shape[k] <= 0) throw std::invalid_argument("grid: empty axis");
            if (!(spacing[k] > 0) || !std::isfinite(spacing[k]))
                throw std::invalid_argument("grid: spacing must be finite and > 0");
            n[k] = shape[k];
            pn[k] = shape[k] + 2 * kPad;
            h[k] = spacing[k];
        }
        for (int k = D - 1; k >= 0; --k) {
            stride[k] = size;
            pstride[k] = psize;
            size *= n[k];
            psize *= pn[k];
        }
    }

    int64_t index(const int64_t* c) const {
        int64_t i = 0;
        for (int k = 0; k < D; ++k) i += c[k] * stride[k];
        return i;
    }
    int64_t padded(const int64_t* c) const {
        int64_t p = 0;
        for (int k = 0; k < D; ++k) p += (c[k] + kPad) * pstride[k];
        return p;
    }
    // Coordinates of an unpadded index. Divisions: called once per accepted point
    // at most, and only by schemes that need positions (source factoring).
    void coords(int64_t i, int64_t* c) const {
        for (int k = 0; k < D - 1; ++k) {
            c[k] = i / stride[k];
            i -= c[k] * stride[k];
        }
        c[D - 1] = i;
    }
    bool inside(const int64_t* c) const {
        for (int k = 0; k < D; ++k)
            if (c[k] < 0 || c[k] >= n[k]) return false;
        return true;
    }

    // The cell of a point x in index coordinates: base = floor(x) clipped to the grid.
    // Returns false when x lies outside the grid (or is NaN).
    bool cell_base(const double* x, std::array<int64_t, D>& base) const {
        for (int k = 0; k < D; ++k) {
            if (!(x[k] >= 0) || !(x[k] <= static_cast<double>(n[k] - 1))) return false;
            base[k] = std::min<int64_t>(static_cast<int64_t>(std::floor(x[k])), n[k] - 1);
        }
        return true;
    }

    // Visit the grid points c of x's cell with |c_k - x_k| < 1 on every axis (one point
    // when x is a grid point, 2^D in general): f(c).
    template <class F>
    void for_each_cell_corner(const double* x, const std::array<int64_t, D>& base, F&& f) const {
        for (int corner = 0; corner < (1 << D); ++corner) {
            std::array<int64_t, D> c{};
            bool ok = true;
            for (int k = 0; k < D; ++k) {
                c[k] = base[k] + ((corner >> k) & 1);
                if (c[k] >= n[k] || std::fabs(static_cast<double>(c[k]) - x[k]) >= 1.0) ok = false;
            }
            if (ok) f(c.data());
        }
    }

    // Visit every grid point with axis k running backwards where bit k of dir is set
    // (the 2^D Gauss-Seidel sweep orders): f(c).
    template <class F>
    void sweep(int dir, F&& f) const {
        std::array<int64_t, D> c{};
        for (int k = 0; k < D; ++k) c[k] = ((dir >> k) & 1) ? n[k] - 1 : 0;
        for (int64_t t = 0; t < size; ++t) {
            f(c.data());
            for (int k = D - 1; k >= 0; --k) {
                if ((dir >> k) & 1) {
                    if (--c[k] >= 0) break;
                    c[k] = n[k] - 1;
                } else {
                    if (++c[k] < n[k]) break;
                    c[k] = 0;
                }
            }
        }
    }

    // Visit every grid point in C order: f(i, p, c).
    template <class F>
    void for_each(F&& f) const {
        std::array<int64_t, D> c{};
        int64_t p = padded(c.data());
        const int64_t row = n[D - 1];
        for (int64_t i = 0; i < size; i += row) {
            for (int64_t x = 0; x < row; ++x) {
                c[D - 1] = x;
                f(i + x, p + x, c.data());
            }
            c[D - 1] = 0;
            // odometer over the outer axes
            for (int k = D - 2; k >= 0; --k) {
                if (++c[k] < n[k]) break;
                c[k] = 0;
            }
            p = padded(c.data());
        }
    }
};

}  // namespace geodesia
