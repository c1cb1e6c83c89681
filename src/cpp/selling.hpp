// Selling's decomposition of a symmetric positive definite matrix D (d = 2, 3):
//   D = sum_i rho_i v_i v_i^T,   rho_i >= 0,   v_i integer offsets,
// with d (d + 1) / 2 terms (3 in 2D, 6 in 3D). It gives the adaptive stencils of the
// monotone and causal Riemannian eikonal schemes (Mirebeau 2014; ANCHORS.md, section 3):
// the offsets widen with the anisotropy of D, and D is reproduced exactly.
//
// Algorithm: start from the superbase (e_1, ..., e_d, -sum e_k) and, while two of its
// vectors make an acute angle for D (b_i . D b_j > 0), apply Selling's flip, which strictly
// lowers sum_i |b_i|_D^2; the superbase ends D-obtuse and the weights are -b_i . D b_j.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace geodesia {

template <int D>
struct SellingStencil {
    static constexpr int M = D * (D + 1) / 2;
    std::array<double, M> rho{};
    std::array<std::array<int32_t, D>, M> v{};
};

template <int D>
using Superbase = std::array<std::array<int64_t, D>, D + 1>;

template <int D>
Superbase<D> canonical_superbase() {  // (e_1, ..., e_d, -sum e_k)
    Superbase<D> b{};
    for (int k = 0; k < D; ++k) {
        b[k][k] = 1;
        b[D][k] = -1;
    }
    return b;
}

namespace selling_detail {

// dots[i][j] = b_i . D b_j (i < j), from the superbase in doubles.
template <int D>
inline void products(const double* m, const Superbase<D>& b, double (&dots)[D + 1][D + 1]) {
    constexpr int B = D + 1;
    double bd[B][D], Db[B][D];
    for (int i = 0; i < B; ++i)
        for (int r = 0; r < D; ++r) bd[i][r] = static_cast<double>(b[i][r]);
    for (int i = 0; i < B; ++i)
        for (int r = 0; r < D; ++r) {
            double x = 0;
            for (int c = 0; c < D; ++c) x += m[r * D + c] * bd[i][c];
            Db[i][r] = x;
        }
    for (int i = 0; i < B; ++i)
        for (int j = i + 1; j < B; ++j) {
            double x = 0;
            for (int r = 0; r < D; ++r) x += bd[i][r] * Db[j][r];
            dots[i][j] = x;
        }
}

// The first pair (i, j) in order with b_i . D b_j > tol (or NaN); false when the superbase
// is obtuse.
template <int D>
inline bool acute_pair(const double (&dots)[D + 1][D + 1], double tol, int& i, int& j) {
    for (i = 0; i < D + 1; ++i)
        for (j = i + 1; j < D + 1; ++j)
            if (!(dots[i][j] <= tol)) return true;
    return false;
}

// Selling's flip of the acute pair (i, j).
template <int D>
inline void flip(Superbase<D>& b, int i, int j) {
    if constexpr (D == 2) {
        const int k = 3 - i - j;  // (b_i, b_j, b_k) -> (-b_i, b_j, b_i - b_j)
        for (int r = 0; r < 2; ++r) {
            b[k][r] = b[i][r] - b[j][r];
            b[i][r] = -b[i][r];
        }
    } else {
        for (int k = 0; k < D + 1; ++k) {  // b_k += b_i for the two others; b_i = -b_i
            if (k == i || k == j) continue;
            for (int r = 0; r < 3; ++r) b[k][r] += b[i][r];
        }
        for (int r = 0; r < 3; ++r) b[i][r] = -b[i][r];
    }
}

// The stencil of an obtuse superbase: per pair (i, j), rho = -b_i . D b_j (0 in [-tol, 0])
// and the offset orthogonal to the other superbase vectors.
template <int D>
inline void stencil(const Superbase<D>& b, const double (&dots)[D + 1][D + 1], SellingStencil<D>& out) {
    constexpr int B = D + 1;
    int t = 0;
    for (int i = 0; i < B; ++i)
        for (int j = i + 1; j < B; ++j, ++t) {
            const double w = -dots[i][j];
            out.rho[t] = w > 0 ? w : 0.0;
            if constexpr (D == 2) {
                const int k = 3 - i - j;  // v = b_k rotated by a quarter turn
                out.v[t] = {static_cast<int32_t>(-b[k][1]), static_cast<int32_t>(b[k][0])};
            } else {
                int k = -1, l = -1;  // v = b_k x b_l for the two other superbase vectors
                for (int q = 0; q < B; ++q)
                    if (q != i && q != j) (k < 0 ? k : l) = q;
                const auto& x = b[k];
                const auto& y = b[l];
                out.v[t] = {static_cast<int32_t>(x[1] * y[2] - x[2] * y[1]),
                            static_cast<int32_t>(x[2] * y[0] - x[0] * y[2]),
                            static_cast<int32_t>(x[0] * y[1] - x[1] * y[0])};
            }
        }
}

}  // namespace selling_detail

// From the superbase b (any superbase: a field's neighbouring tensors are close, so the
// superbase found for one point is a good start for the next), which ends D-obtuse.
// Returns the number of flips, or -1 if the iteration did not settle within max_flips
// (which only happens for non-positive-definite or wildly anisotropic input). The test
// b_i . D b_j > tol with tol a tiny multiple of trace(D) keeps rounding from cycling;
// weights in [-tol, 0] are set to 0.
template <int D>
int selling(const double* m, SellingStencil<D>& out, Superbase<D>& b, int max_flips = 10000) {
    static_assert(D == 2 || D == 3, "Selling's decomposition is implemented for d = 2, 3");
    double trace = 0;
    for (int k = 0; k < D; ++k) trace += m[k * D + k];
    const double tol = 1e-13 * trace;
    double dots[D + 1][D + 1];  // b_i . D b_j, recomputed after each flip
    int flips = 0;
    for (;;) {
        selling_detail::products<D>(m, b, dots);
        int i, j;
        if (!selling_detail::acute_pair<D>(dots, tol, i, j)) break;
        if (++flips > max_flips) return -1;
        selling_detail::flip<D>(b, i, j);
    }
    selling_detail::stencil<D>(b, dots, out);
    return flips;
}

template <int D>
int selling(const double* m, SellingStencil<D>& out, int max_flips = 10000) {
    Superbase<D> b = canonical_superbase<D>();
    return selling<D>(m, out, b, max_flips);
}

}  // namespace geodesia
