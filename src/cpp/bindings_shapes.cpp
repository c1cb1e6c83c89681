// nanobind binding of the contour matching of geodesia.shapes (contour_match.hpp): Python
// (geodesia.shapes.retrieval) builds the square-rooted histograms and picks each pair's
// starting offset; this layer checks shapes, indices and parameters and matches the pairs on
// all cores with the GIL released (Ctrl-C stops it between blocks of pairs).
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "bindings_common.hpp"
#include "contour_match.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using geodesia::bind::CArray;
using geodesia::bind::require;

// The DP matching cost of each pair (q, s): contour q of `a` against contour s of `b` (b =
// a, or the mirrored histograms), s read from `start`. a, b: (n, k, bins) float32.
nb::ndarray<nb::numpy, double> match_pairs(CArray<const float> a, CArray<const float> b, CArray<const int64_t> pairs,
                                           CArray<const int64_t> start, double skip, int64_t band, int threads) {
    require(a.ndim() == 3 && b.ndim() == 3, "a and b must be (shapes, samples, bins) arrays");
    for (size_t ax = 0; ax < 3; ++ax) require(a.shape(ax) == b.shape(ax), "a and b must have the same shape");
    const int64_t n = int64_t(a.shape(0)), k = int64_t(a.shape(1)), bins = int64_t(a.shape(2));
    require(k > 0 && bins > 0, "a must hold at least one sample and one bin");
    require(pairs.ndim() == 2 && pairs.shape(1) == 2, "pairs must be a (p, 2) array");
    const int64_t p = int64_t(pairs.shape(0));
    require(start.ndim() == 1 && int64_t(start.shape(0)) == p, "start must have one offset per pair");
    require(std::isfinite(skip) && skip >= 0, "skip must be finite and >= 0");
    require(band >= 1, "band must be >= 1");
    require(threads >= 0, "threads must be >= 0 (0: all cores)");
    const int64_t* pr = pairs.data();
    const int64_t* st = start.data();
    for (int64_t i = 0; i < 2 * p; ++i) require(pr[i] >= 0 && pr[i] < n, "pairs must index the shapes");
    for (int64_t i = 0; i < p; ++i) require(st[i] >= 0 && st[i] < k, "start must be in [0, samples)");
    std::vector<double> out(static_cast<size_t>(p));
    const float *pa = a.data(), *pb = b.data();
    const unsigned nt = threads == 0 ? 1024u : unsigned(threads);
    geodesia::bind::released(nullptr, [&](geodesia::Progress* prog) {
        constexpr int64_t per = 64;  // pairs per block
        geodesia::for_blocks_cancellable((p + per - 1) / per, nt, prog, [&](int64_t blk) {
            std::vector<double> scratch;
            for (int64_t i = blk * per; i < std::min(p, (blk + 1) * per); ++i)
                out[i] = geodesia::shapes::match_contours(pa + pr[2 * i] * k * bins, pb + pr[2 * i + 1] * k * bins, k,
                                                          bins, st[i], skip, band, scratch);
        });
        return 0;
    });
    return geodesia::bind::to_numpy(std::move(out), size_t(p));
}

}  // namespace

void bind_shapes(nb::module_& m) {
    m.def("match_contours", &match_pairs, nb::kw_only(), "a"_a, "b"_a, "pairs"_a, "start"_a, "skip"_a, "band"_a,
          "threads"_a = 0,
          "Order-preserving DP matching cost of contour pairs (Hellinger costs of square-rooted histograms, "
          "`skip` per sample left out, |i - j| <= band), over the samples; see geodesia.shapes.retrieval.");
}
