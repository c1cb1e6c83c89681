// Order-preserving matching of two contours' sample descriptors by dynamic programming (the
// matching of the inner-distance shape context, Ling and Jacobs 2007): sample i of contour A
// is matched to sample j of contour B (read from a starting offset), both in contour order,
// each sample matched at most once; a sample left out costs `skip`. The cost of a matched
// pair is the squared Hellinger distance of their histograms, 1 - <sqrt a_i, sqrt b_j> (the
// arrays hold the square roots), so it lies in [0, 1] for normalised histograms.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "filters.hpp"  // GEODESIA_SIMD_CLONES

namespace geodesia::shapes {

// <a, b> over n floats, in 8 partial sums (vectorised without reassociating one sum).
inline float dot(const float* a, const float* b, int64_t n) {
    float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    int64_t i = 0;
    for (; i + 8 <= n; i += 8)
        for (int l = 0; l < 8; ++l) acc[l] += a[i + l] * b[i + l];
    float s = 0;
    for (; i < n; ++i) s += a[i] * b[i];
    for (int l = 0; l < 8; ++l) s += acc[l];
    return s;
}

// The least total cost of an order-preserving matching of a's k samples to b's k samples,
// b read from sample `start` on (cyclically), over k: matched pairs cost their Hellinger
// distance, each sample left out of either contour costs `skip`. Only pairs with
// |i - j| <= band are considered (a Sakoe-Chiba band; band >= k: all). d holds (k+1)^2
// doubles of scratch. a and b: (k, bins) rows of square-rooted histograms.
GEODESIA_SIMD_CLONES
inline double match_contours(const float* a, const float* b, int64_t k, int64_t bins, int64_t start, double skip,
                             int64_t band, std::vector<double>& d) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    const int64_t w = k + 1;
    d.assign(static_cast<size_t>(w * w), inf);
    for (int64_t j = 0; j <= std::min(k, band); ++j) d[j] = skip * double(j);
    for (int64_t i = 1; i <= k; ++i) {
        const float* ai = a + (i - 1) * bins;
        double* row = d.data() + i * w;
        const double* up = row - w;
        const int64_t lo = std::max<int64_t>(0, i - band), hi = std::min(k, i + band);
        if (lo == 0) row[0] = skip * double(i);
        for (int64_t j = std::max<int64_t>(1, lo); j <= hi; ++j) {
            const float* bj = b + ((j - 1 + start) % k) * bins;
            const double cost = 1.0 - double(dot(ai, bj, bins));
            row[j] = std::min({up[j - 1] + cost, up[j] + skip, row[j - 1] + skip});
        }
    }
    return d[static_cast<size_t>(w * w - 1)] / double(k);
}

}  // namespace geodesia::shapes
