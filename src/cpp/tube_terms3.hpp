// Branch-free 3-D bright-tube terms (Frangi's gamma-free factor or Sato's response) of
// scale-normalised Hessians, for vessel_rows.hpp's loop over a chunk's screened voxels: the
// same closed form as filters.hpp's eig3 (Smith 1961) in double, with the library's acos,
// sincos and exp replaced by polynomials that the compiler vectorises (4 lanes with AVX2):
//  * phi = acos(r) / 3 in [0, pi / 3] from w = sqrt((1 - |r|) / 2): phi = (2/3) asin(w) for
//    r >= 0, pi / 3 - (2/3) asin(w) for r < 0, so cos phi and sin phi follow from
//    C(w) = cos((2/3) asin w) and S(w) = sin((2/3) asin w), fitted as polynomials in w^2 on
//    [0, 1/2] (degree 14, Chebyshev least squares; max error 2e-14 against numpy's);
//  * exp(x), x <= 0: x = k ln 2 + t, a degree-13 Taylor polynomial in t (|t| <= ln 2 / 2,
//    truncation 4e-18), 2^k from the exponent bits; x is clamped at -708 (the result stays
//    a normal double, and rounds to 0 in float32 as exp(x) does).
// Vectorising needs -fno-trapping-math (the selects of values; CMakeLists.txt sets it for
// bindings_filters.cpp alone), which changes no result.
// The eigenvalues and terms equal eig3's and tube_first's to double round-off times the
// eigenvalues' conditioning, far below float32 round-off.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "filters.hpp"

namespace geodesia::filters {

constexpr double kCosPsi[15] = {0.9999999999999859,   -0.22222222221012833, -0.06584362316797496, -0.0341410352181481,
                                -0.021679969886302657, -0.015252593713528629, -0.012188507759208206, -0.003988916626285616,
                                -0.03590516017763365,  0.10613816781440988,  -0.31861681692437316, 0.6023739018283003,
                                -0.7853652742845887,   0.6041724880359903,   -0.22506010910679272};
constexpr double kSinPsi[15] = {0.6666666666666741,   0.06172839505497767, 0.0264060366513808,  0.015438392702653849,
                                0.01041312635438708,  0.007593872680169981, 0.00625032751065531, 0.0018809099391168139,
                                0.019756378287661785, -0.05920875173815533, 0.17713520465121657, -0.3350912124779416,
                                0.4366099166603421,   -0.3358264521329582,  0.12497661813039124};

// c[0] + c[1] z + ... + c[14] z^14, unrolled (the vectoriser takes no inner loop).
inline double horner15(const double* c, double z) {
    double v = c[14] * z + c[13];
    v = v * z + c[12];
    v = v * z + c[11];
    v = v * z + c[10];
    v = v * z + c[9];
    v = v * z + c[8];
    v = v * z + c[7];
    v = v * z + c[6];
    v = v * z + c[5];
    v = v * z + c[4];
    v = v * z + c[3];
    v = v * z + c[2];
    v = v * z + c[1];
    return v * z + c[0];
}

// exp(x) for x <= 0 (see the header).
inline double exp_neg(double x0) {
    const double x = x0 > -708.0 ? x0 : -708.0;
    const double shift = 6755399441055744.0;  // 1.5 * 2^52: rounds to an integer in the low bits
    const double ts = x * 1.4426950408889634 + shift;
    const double kd = ts - shift;
    const double t = (x - kd * 0.693147180369123816490) - kd * 1.90821492927058770002e-10;
    double p = (1.0 / 6227020800.0) * t + 1.0 / 479001600.0;  // sum t^i / i!, i <= 13
    p = p * t + 1.0 / 39916800.0;
    p = p * t + 1.0 / 3628800.0;
    p = p * t + 1.0 / 362880.0;
    p = p * t + 1.0 / 40320.0;
    p = p * t + 1.0 / 5040.0;
    p = p * t + 1.0 / 720.0;
    p = p * t + 1.0 / 120.0;
    p = p * t + 1.0 / 24.0;
    p = p * t + 1.0 / 6.0;
    p = p * t + 0.5;
    p = p * t + 1.0;
    p = p * t + 1.0;
    int64_t kb;
    std::memcpy(&kb, &ts, sizeof kb);
    const int64_t bits = (kb - int64_t(0x4338000000000000) + 1023) << 52;  // 0x4338...: shift's bits
    double two_k;
    std::memcpy(&two_k, &bits, sizeof two_k);
    return p * two_k;
}

// Ascending eigenvalues of a symmetric 3 x 3 (a00, a01, a02, a11, a12, a22), as eig3.
inline void eig3_poly(double a0, double a1, double a2, double a3, double a4, double a5, double& lo, double& mid,
                      double& hi) {
    const double q = (a0 + a3 + a5) / 3.0;
    const double b00 = a0 - q, b11 = a3 - q, b22 = a5 - q;
    const double p2 = (b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * (a1 * a1 + a2 * a2 + a4 * a4)) / 6.0;
    const double p = std::sqrt(p2);
    const double det = b00 * (b11 * b22 - a4 * a4) - a1 * (a1 * b22 - a4 * a2) + a2 * (a1 * a4 - b11 * a2);
    const double den = 2.0 * p2 * p;
    double r = det / (den > 0 ? den : 1.0);
    r = p > 0 ? r : 0.0;
    r = r > 1.0 ? 1.0 : (r < -1.0 ? -1.0 : r);
    const double ar = r < 0 ? -r : r;
    const double z = 0.5 * (1.0 - ar), w = std::sqrt(z);
    const double cw = horner15(kCosPsi, z), sw = w * horner15(kSinPsi, z);
    const double h3 = 0.8660254037844386;  // sqrt(3) / 2: phi = pi / 3 - psi for r < 0
    const double c = r < 0 ? 0.5 * cw + h3 * sw : cw;
    const double sn = r < 0 ? h3 * cw - 0.5 * sw : sw;
    hi = q + 2.0 * p * c;
    lo = q - p * (c + std::sqrt(3.0) * sn);
    mid = 3.0 * q - hi - lo;
}

// tube_first(3, h, vp) without branches: the eigenvalues sorted by |l| (insertion sort's
// compare-exchanges), 0 unless the two largest are negative.
template <bool Sato>
inline double tube_first3(double h0, double h1, double h2, double h3, double h4, double h5, double two_a2,
                          double two_b2) {
    double l0, l1, l2;
    eig3_poly(h0, h1, h2, h3, h4, h5, l0, l1, l2);
    const auto cx = [](double& a, double& b) {
        const bool sw = std::fabs(b) < std::fabs(a);
        const double lo = sw ? b : a, hi = sw ? a : b;
        a = lo;
        b = hi;
    };
    cx(l0, l1);
    cx(l1, l2);
    cx(l0, l1);
    const bool ok = (l1 < 0) & (l2 < 0);
    const double m0 = ok ? -l1 : 1.0, m1 = ok ? -l2 : 1.0;
    double v;
    if (Sato) {
        v = std::sqrt(l1 * l2);
    } else {
        const double rb2 = l0 * l0 / (m0 * m1), ra = m0 / m1;
        v = (1.0 - exp_neg(-(ra * ra) / two_a2)) * exp_neg(-rb2 / two_b2);
    }
    return ok ? v : 0.0;
}

}  // namespace geodesia::filters
