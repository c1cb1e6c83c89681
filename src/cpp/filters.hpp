// Separable Gaussian derivative filters in float32 and the multiscale Hessian vesselness
// built on them (geodesia.metrics.vessels).
//
// Kernels are scipy.ndimage.gaussian_filter1d's: truncated at int(truncate * s + 0.5)
// samples, the order-0 weights normalised to sum 1, the order-1 weights t / s^2 times them;
// boundaries are scipy's "reflect" (half-sample symmetric, period 2n). A Hessian entry is,
// as in scikit-image's hessian_matrix(use_gaussian_derivatives=True), two first-order passes
// at s / sqrt(2) per axis; along each axis the two passes run one after the other on the same
// line (reflecting the intermediate, as scipy does), so results match scipy's to float32
// round-off (sums are float32 here, double in scipy).
//
// Layout of one scale's work (d = 3, axes z, y, x; d = 2 drops the plane stage's y passes):
//  stage A, chunks of the trailing offsets: the axis-0 passes of the three axis-0 variants
//           (g0 g0, g1 g0, g1 g1) into three volumes (the caller's Scratch, reused across
//           scales);
//  stage B, blocks of axis-0 indices: the remaining passes of the six (three) entries in
//           per-thread plane and row buffers, and a caller's per-row callback on the entries
//           (vessel_rows.hpp: eigenvalues, responses, the running best scale): no per-entry
//           volume.
// Where an even and an odd kernel filter the same input along a strided axis, one pass
// (vpass2) computes both from the same loads (5 of the 15 strided passes). Each output's sum
// is the same sequence of float operations whichever pass computes it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "progress.hpp"

// x86-64: the passes also get an AVX2 clone, chosen at load time (portable wheels). Not
// under ThreadSanitizer: the clones' IFUNC resolvers are instrumented and run while the
// loader relocates the module, before the sanitizer's runtime can serve them (a crash).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && !defined(__SANITIZE_THREAD__)
#define GEODESIA_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define GEODESIA_SIMD_CLONES
#endif

namespace geodesia::filters {

// Half a symmetric (order 0) or antisymmetric (order 1) correlation kernel: w[t], t = 0..r.
struct Kernel {
    int64_t r = 0;
    bool odd = false;
    std::vector<float> w;
};

inline Kernel gaussian_kernel(double sigma, int order, double truncate) {
    Kernel k;
    k.r = static_cast<int64_t>(truncate * sigma + 0.5);
    k.odd = order == 1;
    std::vector<double> phi(k.r + 1);
    double sum = 0;
    for (int64_t t = 0; t <= k.r; ++t) {
        phi[t] = std::exp(-0.5 / (sigma * sigma) * double(t) * double(t));
        sum += t == 0 ? phi[t] : 2 * phi[t];
    }
    k.w.resize(k.r + 1);
    for (int64_t t = 0; t <= k.r; ++t) {
        const double p = phi[t] / sum;
        k.w[t] = static_cast<float>(order == 1 ? double(t) / (sigma * sigma) * p : p);
    }
    return k;
}

// scipy's "reflect": ... b a | a b c ... c b a | a b ...
inline int64_t reflect(int64_t i, int64_t n) {
    const int64_t p = 2 * n;
    i %= p;
    if (i < 0) i += p;
    return i < n ? i : p - 1 - i;
}

// reflect without the division for the indices inside (the passes' inner index loops).
inline int64_t reflect_in(int64_t i, int64_t n) { return (i >= 0 && i < n) ? i : reflect(i, n); }

// out[x] = sum_t k(t) (p[t][x] +- p[-t][x]) (+ k(0) p[0][x]) for x in [0, w), p[t] the
// samples t after: a block of kBlock outputs stays in registers over t (GCC / Clang vector
// types: four 8-lane accumulators; elsewhere an array the compiler may keep in memory). The
// same operations in the same order either way, so the same sums.
constexpr int64_t kBlock = 32;

#if defined(__GNUC__)
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // inlined helpers: no call passes a V8
#endif
typedef float V8 __attribute__((vector_size(32)));
inline V8 load8(const float* p) {
    V8 v;
    __builtin_memcpy(&v, p, sizeof v);
    return v;
}
inline void store8(float* p, V8 v) { __builtin_memcpy(p, &v, sizeof v); }

template <bool Odd>
inline void taps_block(const float* kw, int64_t r, const float* const* p, float* o, int64_t x0) {
    V8 acc[4];
    for (int j = 0; j < 4; ++j) acc[j] = Odd ? V8{} : kw[0] * load8(p[0] + x0 + 8 * j);
    for (int64_t t = 1; t <= r; ++t) {
        const float* a = p[-t] + x0;
        const float* b = p[t] + x0;
        const float wt = kw[t];
        for (int j = 0; j < 4; ++j) {
            if (Odd) acc[j] += (load8(b + 8 * j) - load8(a + 8 * j)) * wt;
            else acc[j] += (load8(a + 8 * j) + load8(b + 8 * j)) * wt;
        }
    }
    for (int j = 0; j < 4; ++j) store8(o + x0 + 8 * j, acc[j]);
}

// An even (k0) and an odd (k1) kernel of one radius on the same input: taps_block's two sums,
// one load of each sample pair.
inline void taps2_block(const float* k0, const float* k1, int64_t r, const float* const* p, float* o0, float* o1,
                        int64_t x0) {
    V8 e[4], od[4];
    for (int j = 0; j < 4; ++j) {
        e[j] = k0[0] * load8(p[0] + x0 + 8 * j);
        od[j] = V8{};
    }
    for (int64_t t = 1; t <= r; ++t) {
        const float* a = p[-t] + x0;
        const float* b = p[t] + x0;
        const float w0 = k0[t], w1 = k1[t];
        for (int j = 0; j < 4; ++j) {
            const V8 va = load8(a + 8 * j), vb = load8(b + 8 * j);
            e[j] += (va + vb) * w0;
            od[j] += (vb - va) * w1;
        }
    }
    for (int j = 0; j < 4; ++j) {
        store8(o0 + x0 + 8 * j, e[j]);
        store8(o1 + x0 + 8 * j, od[j]);
    }
}
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#else
template <bool Odd>
inline void taps_block(const float* kw, int64_t r, const float* const* p, float* o, int64_t x0) {
    float acc[kBlock];
    for (int64_t j = 0; j < kBlock; ++j) acc[j] = Odd ? 0.0f : kw[0] * p[0][x0 + j];
    for (int64_t t = 1; t <= r; ++t) {
        const float* a = p[-t] + x0;
        const float* b = p[t] + x0;
        const float wt = kw[t];
        for (int64_t j = 0; j < kBlock; ++j) acc[j] += (Odd ? b[j] - a[j] : a[j] + b[j]) * wt;
    }
    for (int64_t j = 0; j < kBlock; ++j) o[x0 + j] = acc[j];
}

inline void taps2_block(const float* k0, const float* k1, int64_t r, const float* const* p, float* o0, float* o1,
                        int64_t x0) {
    taps_block<false>(k0, r, p, o0, x0);
    taps_block<true>(k1, r, p, o1, x0);
}
#endif

inline void taps(const Kernel& k, const float* const* p, float* o, int64_t w) {
    const float* kw = k.w.data();
    int64_t x0 = 0;
    for (; x0 + kBlock <= w; x0 += kBlock) {
        if (k.odd) taps_block<true>(kw, k.r, p, o, x0);
        else taps_block<false>(kw, k.r, p, o, x0);
    }
    for (int64_t x = x0; x < w; ++x) {
        float acc = k.odd ? 0.0f : kw[0] * p[0][x];
        for (int64_t t = 1; t <= k.r; ++t) acc += (k.odd ? p[t][x] - p[-t][x] : p[-t][x] + p[t][x]) * kw[t];
        o[x] = acc;
    }
}

// taps of the even k0 into o0 and the odd k1 (of k0's radius) into o1.
inline void taps2(const Kernel& k0, const Kernel& k1, const float* const* p, float* o0, float* o1, int64_t w) {
    int64_t x0 = 0;
    for (; x0 + kBlock <= w; x0 += kBlock) taps2_block(k0.w.data(), k1.w.data(), k0.r, p, o0, o1, x0);
    for (int64_t x = x0; x < w; ++x) {
        float e = k0.w[0] * p[0][x], od = 0.0f;
        for (int64_t t = 1; t <= k0.r; ++t) {
            e += (p[-t][x] + p[t][x]) * k0.w[t];
            od += (p[t][x] - p[-t][x]) * k1.w[t];
        }
        o0[x] = e;
        o1[x] = od;
    }
}

// Along a strided axis of n elements, each a contiguous vector of width w:
// out[i * os + x] = sum_t k(t) in[reflect(i + t) * is + x].
GEODESIA_SIMD_CLONES inline void vpass(const float* in, int64_t is, float* out, int64_t os, int64_t n, int64_t w,
                                       const Kernel& k) {
    const float* small[2 * 64 + 1];
    std::vector<const float*> big;
    const float** ptr = small;
    if (k.r > 64) {
        big.resize(2 * k.r + 1);
        ptr = big.data();
    }
    for (int64_t i = 0; i < n; ++i) {
        for (int64_t t = -k.r; t <= k.r; ++t) ptr[t + k.r] = in + reflect_in(i + t, n) * is;
        taps(k, ptr + k.r, out + i * os, w);
    }
}

// vpass of the even k0 into out0 and the odd k1 into out1 (the same sums), one pass over in.
GEODESIA_SIMD_CLONES inline void vpass2(const float* in, int64_t is, float* out0, float* out1, int64_t os, int64_t n,
                                        int64_t w, const Kernel& k0, const Kernel& k1) {
    if (k0.odd || !k1.odd || k0.r != k1.r) {
        vpass(in, is, out0, os, n, w, k0);
        vpass(in, is, out1, os, n, w, k1);
        return;
    }
    const float* small[2 * 64 + 1];
    std::vector<const float*> big;
    const float** ptr = small;
    if (k0.r > 64) {
        big.resize(2 * k0.r + 1);
        ptr = big.data();
    }
    for (int64_t i = 0; i < n; ++i) {
        for (int64_t t = -k0.r; t <= k0.r; ++t) ptr[t + k0.r] = in + reflect_in(i + t, n) * is;
        taps2(k0, k1, ptr + k0.r, out0 + i * os, out1 + i * os, w);
    }
}

// A contiguous line of n samples: out[i] = sum_t k(t) in[reflect(i + t)]; pad holds n + 2 r.
GEODESIA_SIMD_CLONES inline void lpass(const float* in, float* out, int64_t n, const Kernel& k, float* pad) {
    const int64_t r = k.r;
    for (int64_t i = -r; i < 0; ++i) pad[i + r] = in[reflect(i, n)];
    std::copy(in, in + n, pad + r);
    for (int64_t i = n; i < n + r; ++i) pad[i + r] = in[reflect(i, n)];
    const float* ptr[2 * 64 + 1];
    std::vector<const float*> big;
    const float** p = ptr;
    if (r > 64) {
        big.resize(2 * r + 1);
        p = big.data();
    }
    for (int64_t t = -r; t <= r; ++t) p[t + r] = pad + r + t;
    taps(k, p + r, out, n);
}

// The first-order kernels of one axis at s / sqrt(2).
struct AxisKernels {
    Kernel g0, g1;
};

// Scratch volumes of stage A (kept by the caller across scales).
struct Scratch {
    float* v00 = nullptr;  // uninitialised: every value is written first
    float* v10 = nullptr;
    float* v11 = nullptr;
    size_t size = 0;
    std::unique_ptr<float[]> own;
    // The caller's 3 n floats (kept across scales: no fresh pages to fault in per scale).
    void use(float* ext, size_t n) {
        own.reset();
        v00 = ext;
        v10 = ext + n;
        v11 = ext + 2 * n;
        size = n;
    }
    void resize(size_t n) {
        if (n == size) return;
        own.reset(new float[3 * n]);
        v00 = own.get();
        v10 = v00 + n;
        v11 = v10 + n;
        size = n;
    }
};

// Stage B's blocks: axis-0 indices per block, and their number.
inline int64_t stage_b_per(int64_t plane) { return std::max<int64_t>(1, (1 << 14) / plane); }
inline int64_t stage_b_blocks(int64_t n0, int64_t plane) { return (n0 + stage_b_per(plane) - 1) / stage_b_per(plane); }

// Calls row(block, offset, n, h) for every row of the grid (the last axis), h[c] pointing at
// the row's n values of the Hessian entry c in np.triu_indices order, unscaled (index units).
// Blocks of axis-0 indices run on up to `threads` threads; returns the number of blocks (row
// calls of one block come from one thread, in order). Throws Cancelled if asked between blocks.
template <class Row>
int64_t hessian_rows(const float* img, int d, const int64_t* shape, const std::vector<AxisKernels>& ks,
                     Scratch& s, unsigned threads, Progress* prog, Row&& row) {
    const int64_t n0 = shape[0];
    const int64_t nx = shape[d - 1];
    const int64_t ny = d == 3 ? shape[1] : 1;
    const int64_t plane = ny * nx;  // voxels per axis-0 index
    const size_t total = static_cast<size_t>(n0 * plane);
    s.resize(total);
    // stage A: axis 0, chunks of the trailing offsets
    const int64_t cw = 128;
    const int64_t chunks = (plane + cw - 1) / cw;
    for_blocks_cancellable(chunks, threads, prog, [&](int64_t c) {
        const int64_t a = c * cw, w = std::min(cw, plane - a);
        std::unique_ptr<float[]> i0(new float[n0 * w]), i1(new float[n0 * w]);
        vpass2(img + a, plane, i0.get(), i1.get(), w, n0, w, ks[0].g0, ks[0].g1);
        vpass(i0.get(), w, s.v00 + a, plane, n0, w, ks[0].g0);
        vpass2(i1.get(), w, s.v10 + a, s.v11 + a, plane, n0, w, ks[0].g0, ks[0].g1);
    });
    // stage B: blocks of axis-0 indices
    const int64_t per = stage_b_per(plane);
    const int64_t blocks = stage_b_blocks(n0, plane);
    const AxisKernels& kx = ks[d - 1];
    const int64_t rmax = std::max(kx.g0.r, kx.g1.r);
    const int nc = d * (d + 1) / 2;
    for_blocks_cancellable(blocks, threads, prog, [&](int64_t b) {
        // uninitialised: pad, tmp, out; d = 3: 4 y intermediates, 6 y results
        std::unique_ptr<float[]> buf(new float[(nx + 2 * rmax) + nx + nc * nx + (d == 3 ? 10 * plane : 0)]);
        float* pad = buf.get();
        float* tmp = pad + nx + 2 * rmax;
        float* out = tmp + nx;
        float* pl = out + nc * nx;
        float* h[6];
        for (int c = 0; c < nc; ++c) h[c] = out + c * nx;
        const auto xx = [&](const float* in, const Kernel& a, const Kernel& bk, float* o) {
            lpass(in, tmp, nx, a, pad);
            lpass(tmp, o, nx, bk, pad);
        };
        for (int64_t i = b * per; i < std::min(n0, (b + 1) * per); ++i) {
            const float* p00 = s.v00 + i * plane;
            const float* p10 = s.v10 + i * plane;
            const float* p11 = s.v11 + i * plane;
            if (d == 2) {
                xx(p11, kx.g0, kx.g0, h[0]);
                xx(p10, kx.g0, kx.g1, h[1]);
                xx(p00, kx.g1, kx.g1, h[2]);
                row(b, i * plane, nx, static_cast<const float* const*>(h));
                continue;
            }
            const AxisKernels& ky = ks[1];
            float* ja0 = pl;
            float* ja1 = ja0 + plane;
            float* jb0 = ja1 + plane;
            float* jc0 = jb0 + plane;
            float* y00a = jc0 + plane;  // from v00: y g0 g0, y g1 g1, y g1 g0
            float* y11a = y00a + plane;
            float* y10a = y11a + plane;
            float* y01b = y10a + plane;  // from v10: y g0 g1, y g0 g0
            float* y00b = y01b + plane;
            float* y00c = y00b + plane;  // from v11: y g0 g0
            vpass2(p00, nx, ja0, ja1, nx, ny, nx, ky.g0, ky.g1);
            vpass(p10, nx, jb0, nx, ny, nx, ky.g0);
            vpass(p11, nx, jc0, nx, ny, nx, ky.g0);
            vpass(ja0, nx, y00a, nx, ny, nx, ky.g0);
            vpass2(ja1, nx, y10a, y11a, nx, ny, nx, ky.g0, ky.g1);
            vpass2(jb0, nx, y00b, y01b, nx, ny, nx, ky.g0, ky.g1);
            vpass(jc0, nx, y00c, nx, ny, nx, ky.g0);
            for (int64_t y = 0; y < ny; ++y) {
                const int64_t o = y * nx;
                xx(y00c + o, kx.g0, kx.g0, h[0]);  // H00: z g1 g1
                xx(y01b + o, kx.g0, kx.g0, h[1]);  // H01: z g1 g0, y g0 g1
                xx(y00b + o, kx.g0, kx.g1, h[2]);  // H02: z g1 g0, x g0 g1
                xx(y11a + o, kx.g0, kx.g0, h[3]);  // H11: y g1 g1
                xx(y10a + o, kx.g0, kx.g1, h[4]);  // H12: y g1 g0, x g0 g1
                xx(y00a + o, kx.g1, kx.g1, h[5]);  // H22: x g1 g1
                row(b, i * plane + o, nx, static_cast<const float* const*>(h));
            }
        }
    });
    return blocks;
}

// Ascending eigenvalues of a symmetric 2 x 2 (a00, a01, a11) matrix.
inline void eig2(const double* a, double* lam) {
    const double m = 0.5 * (a[0] + a[2]);
    const double r = std::hypot(0.5 * (a[0] - a[2]), a[1]);
    lam[0] = m - r;
    lam[1] = m + r;
}

// Ascending eigenvalues of a symmetric 3 x 3 (a00, a01, a02, a11, a12, a22) matrix: the
// trigonometric solution of the characteristic cubic (Smith 1961), as sym_eigvals.
inline void eig3(const double* a, double* lam) {
    const double q = (a[0] + a[3] + a[5]) / 3.0;
    const double b00 = a[0] - q, b11 = a[3] - q, b22 = a[5] - q;
    const double a01 = a[1], a02 = a[2], a12 = a[4];
    const double p2 = (b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * (a01 * a01 + a02 * a02 + a12 * a12)) / 6.0;
    const double p = std::sqrt(p2);
    const double det = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) + a02 * (a01 * a12 - b11 * a02);
    const double r = p > 0 ? det / (2.0 * p2 * p) : 0.0;
    const double phi = std::acos(std::min(1.0, std::max(-1.0, r))) / 3.0;
    // cos(phi + 2 pi / 3) = -cos(phi) / 2 - sin(phi) sqrt(3) / 2: one sine and cosine
    const double c = std::cos(phi), sn = std::sin(phi);
    const double hi = q + 2.0 * p * c;
    const double lo = q - p * (c + std::sqrt(3.0) * sn);
    lam[0] = lo;
    lam[1] = 3.0 * q - hi - lo;
    lam[2] = hi;
}

struct VesselParams {
    bool sato = false;
    double alpha = 0.5, beta = 0.5;
};

// S^2 = sum l_i^2, the squared Frobenius norm of h (np.triu_indices order).
inline double frobenius2(int d, const double* h) {
    if (d == 2) return h[0] * h[0] + h[2] * h[2] + 2.0 * h[1] * h[1];
    return h[0] * h[0] + h[3] * h[3] + h[5] * h[5] + 2.0 * (h[1] * h[1] + h[2] * h[2] + h[4] * h[4]);
}

// With eigenvalues a <= b <= c, the two largest |l| are negative iff b + c < 0 (then b < 0
// too), and b + c is the largest eigenvalue of tr I - H: iff N = H - tr I is positive
// definite. Sylvester's leading minors of N, each allowed a round-off margin (by Cauchy's
// interlacing a minor of a matrix whose least eigenvalue is -e >= -tol is at least -e times
// the norm's power), select the voxels whose eigenvalues are worth computing: a superset
// of the bright-tube voxels, so the eigenvalues alone still decide.
// Branch-free (the row loop vectorises it), with the trace's sign: the row's screen in 3-D.
inline int32_t tube_candidate(double h0, double h1, double h2, double h3, double h4, double h5) {
    const double tr = h0 + h3 + h5;
    const double n00 = h0 - tr, n11 = h3 - tr, n22 = h5 - tr;
    const double f2 = n00 * n00 + n11 * n11 + n22 * n22 + 2.0 * (h1 * h1 + h2 * h2 + h4 * h4);
    const double f = std::sqrt(f2), tol = 1e-9 * f;
    const double d2 = n00 * n11 - h1 * h1;
    const double d3 = n00 * (n11 * n22 - h4 * h4) - h1 * (h1 * n22 - h4 * h2) + h2 * (h1 * h4 - n11 * h2);
    return int32_t(tr < 0) & int32_t(n00 >= -tol) & int32_t(d2 >= -tol * f) & int32_t(d3 >= -tol * f2);
}

// Frangi's gamma-free factor A (0 off bright tubes) or Sato's response of one
// scale-normalised Hessian h (np.triu_indices order), as vessels._terms, for a voxel that
// passed the row's screen (a negative trace, and in 3-D tube_candidate): a bright tube has a
// negative trace (l1 + l2 <= |l1| - |l2| <= 0, and ld < 0), so the others skip the
// eigenvalues and their A is 0.
inline double tube_first(int d, const double* h, const VesselParams& vp) {
    double lam[3];
    if (d == 2) eig2(h, lam);
    else eig3(h, lam);
    // |l1| <= ... <= |ld| (a stable insertion sort)
    for (int i = 1; i < d; ++i)
        for (int j = i; j > 0 && std::fabs(lam[j]) < std::fabs(lam[j - 1]); --j) std::swap(lam[j], lam[j - 1]);
    const bool ok = lam[1] < 0 && (d == 2 || lam[2] < 0);
    if (!ok) return 0.0;
    if (vp.sato) return d == 2 ? -lam[1] : std::sqrt(lam[1] * lam[2]);
    if (d == 2) {
        const double rb = lam[0] / -lam[1];
        return std::exp(-(rb * rb) / (2 * vp.beta * vp.beta));
    }
    const double m0 = -lam[1], m1 = -lam[2];
    const double rb2 = lam[0] * lam[0] / (m0 * m1);
    const double ra = m0 / m1;
    const double plate = 1.0 - std::exp(-(ra * ra) / (2 * vp.alpha * vp.alpha));
    return plate * std::exp(-rb2 / (2 * vp.beta * vp.beta));
}

// The running best over the scales (vessels._best_scale, one voxel): scale k's response v.
struct Best {
    float* best;
    int32_t* kbest;
    float* before;
    float* after;
    float* prev;  // the previous scale's response, replaced by this one
    // Voxels i0 .. i0 + n - 1, responses v[0 .. n-1]: branch-free (vectorised where FP
    // compares may be assumed not to trap), every array written.
    inline void update(int64_t i0, int64_t n, int k, const float* v) const {
        const float nan = std::nanf("");
        for (int64_t j = 0; j < n; ++j) {
            const int64_t i = i0 + j;
            const float vi = v[j], b = best[i], pv = prev[i];
            const int32_t kb = kbest[i];
            const bool up = vi > b;
            const float a = (k > 0 && kb == k - 1) ? vi : after[i];
            best[i] = up ? vi : b;
            kbest[i] = up ? k : kb;
            after[i] = up ? nan : a;
            before[i] = up ? (k == 0 ? nan : pv) : before[i];
            prev[i] = vi;
        }
    }
};

// Frangi's combination with gamma, in float32 as vessels._combine.
// A zero first term (off tubes: most voxels) gives 0 without the exponential, as the product.
inline float combine(float first, float s2, float two_g2, bool sato) {
    if (sato || first == 0.0f) return first;
    return first * (1.0f - std::exp(-s2 / two_g2));
}

}  // namespace geodesia::filters
