// Small numerical pieces of the upwind schemes: the local quadratic solve, and helpers.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>

// The named steps of the solvers' inner loops are forced inline: splitting a hot function
// into steps must not add calls.
#if defined(__GNUC__) || defined(__clang__)
#define GEODESIA_INLINE inline __attribute__((always_inline))
#else
#define GEODESIA_INLINE inline
#endif

namespace geodesia {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Exponent e of the power of two 2^e nearest the geometric mean of lo and hi, within
// [-1000, 1000] so that 2^e and 2^-e are both normal numbers.
inline int pow2_exponent(double lo, double hi) {
    const long e = std::lround(0.5 * (std::log2(lo) + std::log2(hi)));
    return static_cast<int>(std::max(-1000L, std::min(1000L, e)));
}

// Upwind terms alpha_k (u - w_k) of the local update, one per axis (w = inf: none);
// u1 is the neighbour value behind each term (for the causality check).
template <int D>
struct Terms {
    std::array<double, D> a2{}, w{}, u1{};
};

template <int D>
inline void cswap(Terms<D>& t, int x, int y) {
    const bool sw = t.w[y] < t.w[x];
    const double wx = sw ? t.w[y] : t.w[x], wy = sw ? t.w[x] : t.w[y];
    const double ax = sw ? t.a2[y] : t.a2[x], ay = sw ? t.a2[x] : t.a2[y];
    const double ux = sw ? t.u1[y] : t.u1[x], uy = sw ? t.u1[x] : t.u1[y];
    t.w[x] = wx, t.w[y] = wy, t.a2[x] = ax, t.a2[y] = ay, t.u1[x] = ux, t.u1[y] = uy;
}

// Solve sum a2 (u - w)^2 = W2 over the terms, adding them in increasing w while the
// solution stays above the next w (the upwind condition). Closed form with the stable
// discriminant A W2 - sum_{a<b} a2_a a2_b (w_a - w_b)^2. *umax: largest u1 used.
template <int D>
inline double solve_terms(Terms<D>& t, double W2, double* umax) {
    if constexpr (D == 2) {
        cswap(t, 0, 1);
    } else if constexpr (D == 3) {
        cswap(t, 0, 1);
        cswap(t, 1, 2);
        cswap(t, 0, 1);
    }
    *umax = t.u1[0];
    if (!(t.w[0] < kInf)) return kInf;
    double result = t.w[0] + std::sqrt(W2 / t.a2[0]);
    if constexpr (D >= 2) {
        if (result > t.w[1]) {
            const double d01 = t.w[1] - t.w[0];
            double A = t.a2[0] + t.a2[1], B = t.a2[0] * t.w[0] + t.a2[1] * t.w[1];
            double cross = t.a2[0] * t.a2[1] * d01 * d01;
            result = (B + std::sqrt(std::max(0.0, A * W2 - cross))) / A;
            *umax = std::max(t.u1[0], t.u1[1]);
            if constexpr (D >= 3) {
                if (result > t.w[2]) {
                    const double d02 = t.w[2] - t.w[0], d12 = t.w[2] - t.w[1];
                    cross += t.a2[2] * (t.a2[0] * d02 * d02 + t.a2[1] * d12 * d12);
                    A += t.a2[2];
                    B += t.a2[2] * t.w[2];
                    result = (B + std::sqrt(std::max(0.0, A * W2 - cross))) / A;
                    *umax = std::max(*umax, t.u1[2]);
                }
            }
        }
    }
    return result;
}

// The larger root u of A d^2 - 2 B d + C = 1, d = u - w0: the update from a sum of terms
// sum_k a_k (u - w_k)^2 kept as A = sum a_k, B = sum a_k (w_k - w0), C = sum a_k (w_k - w0)^2.
inline double quadratic_root(double w0, double A, double B, double C) {
    return w0 + (B + std::sqrt(std::max(0.0, B * B - A * (C - 1.0)))) / A;
}

// sum_k a_k (u - w_k)^2 = 1 over the n terms with w_k < u, any n (insertion sort: the
// Riemannian update, n <= 6; solve_terms above is the isotropic one, per axis);
// umax: the largest up_k of the terms used. Terms join in increasing w while the sum of
// those already in, Q(u) = A d^2 - 2 B d + C at d = u - w_0, is still below 1 at the next
// w (so the root lies beyond it); one square root at the end, where
// B^2 - A (C - 1) = A - sum_{i<j} a_i a_j (w_i - w_j)^2.
inline double solve_upwind(double* a, double* w, double* up, int n, double* umax) {
    for (int i = 1; i < n; ++i)
        for (int j = i; j > 0 && w[j] < w[j - 1]; --j) {
            std::swap(w[j], w[j - 1]);
            std::swap(a[j], a[j - 1]);
            std::swap(up[j], up[j - 1]);
        }
    double A = 0, B = 0, C = 0, w0 = 0;
    *umax = -kInf;
    for (int t = 0; t < n; ++t) {
        if (a[t] <= 0) continue;
        if (A == 0) w0 = w[t];
        const double d = w[t] - w0;
        if (A > 0 && (A * d - 2 * B) * d + C >= 1.0) break;
        A += a[t];
        B += a[t] * d;
        C += a[t] * d * d;
        *umax = std::max(*umax, up[t]);
    }
    return A == 0 ? kInf : quadratic_root(w0, A, B, C);
}

template <int D>
std::string format_index(const int64_t* c) {
    std::ostringstream s;
    s << "(";
    for (int k = 0; k < D; ++k) s << (k ? ", " : "") << c[k];
    s << (D == 1 ? ",)" : ")");
    return s.str();
}

// ---- the iterative (Gauss-Seidel) scheme, shared by the isotropic and Riemannian solvers

// One update u <- Gamma(u) at a point. Known neighbours are those not above the current
// value; a stale value below all of them is recomputed from every finite neighbour.
// solve(lim, &label) returns the local update. Returns false (u unchanged) when no
// neighbour is known; else updates u, *label and the largest relative change.
template <class Solve>
inline bool gauss_seidel_update(double& u, Solve&& solve, int32_t* label, double* change) {
    constexpr double kMax = std::numeric_limits<double>::max();  // inf itself is unknown
    const double old = u;
    double nv = solve(std::min(old, kMax), label);
    if (!(nv < kInf) && old < kInf) nv = solve(kMax, label);
    if (!(nv < kInf)) return false;
    const double dv = old == kInf ? kInf : std::fabs(nv - old) / (1.0 + std::fabs(nv));
    if (dv > *change) *change = dv;
    u = nv;
    return true;
}

struct SweepResult {
    int64_t sweeps = 0;
    double residual = 0;  // largest relative change in the last sweep
    bool converged = false;
};

// Sweeps in the 2^D axis orders, sweep(dir) returning the largest change, until 2^D sweeps
// in a row change nothing by more than tol, or max_sweeps; after(sweeps) runs after each.
template <int D, class Sweep, class After>
SweepResult gauss_seidel(double tol, int64_t max_sweeps, Sweep&& sweep, After&& after) {
    constexpr int ndir = 1 << D;
    SweepResult r;
    int quiet = 0;
    for (int64_t k = 0; k < max_sweeps; ++k) {
        r.residual = sweep(static_cast<int>(k % ndir));
        r.sweeps = k + 1;
        after(r.sweeps);
        quiet = r.residual <= tol ? quiet + 1 : 0;
        if (quiet >= ndir) {
            r.converged = true;
            break;
        }
    }
    return r;
}

}  // namespace geodesia
