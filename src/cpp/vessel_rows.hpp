// The per-row work of one vesselness scale (bindings_filters.cpp, on hessian_rows' rows):
// the scale-normalised Hessian, S^2 and the bright-tube screen in vectorisable loops over a
// row's chunk, then the eigenvalues (filters.hpp's closed form, double) of the screened
// voxels only, then the outputs. The same operations per voxel as one scalar loop would do.
#pragma once

#include <algorithm>
#include <cstdint>

#include "filters.hpp"
#include "tube_terms3.hpp"

namespace geodesia::filters {

struct RowTask {
    int d = 3;
    float scale[6] = {1, 1, 1, 1, 1, 1};  // h_i h_j: entries in index units are divided by it
    float sig2 = 1;                        // then multiplied by sigma^2
    VesselParams vp;
    bool norm_only = false;       // only S^2's maximum (the automatic gamma's first pass)
    float* first = nullptr;       // or the gamma-free terms into first and s2
    float* s2 = nullptr;
    bool run_best = false;        // or the response folded into the running best
    Best best{};
    int k = 0;
    float two_g2 = 1;
};

constexpr int64_t kChunk = 256;  // voxels of a row per pass of vessel_row's loops

// fa[x] = the 3-D terms where cand[x], x < w: the screened voxels gathered into contiguous
// arrays (no branch), the terms in a loop the compiler vectorises, then scattered.
GEODESIA_SIMD_CLONES inline void screened_terms3(const VesselParams& vp, const float (*hn)[kChunk], const int32_t* cand, int64_t w,
                            float* fa) {
    int32_t idx[kChunk];
    int64_t m = 0;
    for (int64_t x = 0; x < w; ++x) {
        idx[m] = static_cast<int32_t>(x);
        m += cand[x];
    }
    double g[6][kChunk], v[kChunk];
    for (int c = 0; c < 6; ++c)
        for (int64_t i = 0; i < m; ++i) g[c][i] = hn[c][idx[i]];
    const double two_a2 = 2 * vp.alpha * vp.alpha, two_b2 = 2 * vp.beta * vp.beta;
    if (vp.sato) {
        for (int64_t i = 0; i < m; ++i)
            v[i] = tube_first3<true>(g[0][i], g[1][i], g[2][i], g[3][i], g[4][i], g[5][i], two_a2, two_b2);
    } else {
        for (int64_t i = 0; i < m; ++i)
            v[i] = tube_first3<false>(g[0][i], g[1][i], g[2][i], g[3][i], g[4][i], g[5][i], two_a2, two_b2);
    }
    for (int64_t i = 0; i < m; ++i) fa[idx[i]] = static_cast<float>(v[i]);
}

// One row: n values at grid offset off, entries hr[c]; returns the row's largest S^2.
GEODESIA_SIMD_CLONES inline float vessel_row(const RowTask& T, int64_t off, int64_t n, const float* const* hr) {
    const int d = T.d, nc = d * (d + 1) / 2;
    float hn[6][kChunk], sq[kChunk], fa[kChunk];
    int32_t cand[kChunk];
    float m = 0;
    for (int64_t x0 = 0; x0 < n; x0 += kChunk) {
        const int64_t w = std::min(kChunk, n - x0);
        for (int c = 0; c < nc; ++c) {
            const float sc = T.scale[c], s2f = T.sig2;
            const float* src = hr[c] + x0;
            for (int64_t x = 0; x < w; ++x) hn[c][x] = (src[x] / sc) * s2f;
        }
        if (d == 3) {
            for (int64_t x = 0; x < w; ++x) {
                const double h[6] = {hn[0][x], hn[1][x], hn[2][x], hn[3][x], hn[4][x], hn[5][x]};
                sq[x] = static_cast<float>(frobenius2(3, h));
            }
        } else {
            for (int64_t x = 0; x < w; ++x) {
                const double h[3] = {hn[0][x], hn[1][x], hn[2][x]};
                sq[x] = static_cast<float>(frobenius2(2, h));
            }
        }
        for (int64_t x = 0; x < w; ++x) m = std::max(m, sq[x]);
        if (T.norm_only) continue;
        if (d == 3) {
            for (int64_t x = 0; x < w; ++x)
                cand[x] = tube_candidate(hn[0][x], hn[1][x], hn[2][x], hn[3][x], hn[4][x], hn[5][x]);
        } else {
            for (int64_t x = 0; x < w; ++x) cand[x] = double(hn[0][x]) + double(hn[2][x]) < 0;
        }
        for (int64_t x = 0; x < w; ++x) fa[x] = 0.0f;
        if (d == 3) {
            screened_terms3(T.vp, hn, cand, w, fa);
        } else {
            for (int64_t x = 0; x < w; ++x) {
                if (!cand[x]) continue;
                const double h[3] = {hn[0][x], hn[1][x], hn[2][x]};
                fa[x] = static_cast<float>(tube_first(2, h, T.vp));
            }
        }
        const int64_t o = off + x0;
        if (T.first) {
            std::copy(fa, fa + w, T.first + o);
            std::copy(sq, sq + w, T.s2 + o);
        }
        if (T.run_best) {
            float resp[kChunk];
            for (int64_t x = 0; x < w; ++x) resp[x] = combine(fa[x], sq[x], T.two_g2, T.vp.sato);
            T.best.update(o, w, T.k, resp);
        }
    }
    return m;
}

}  // namespace geodesia::filters
