// nanobind bindings of the Gaussian filters and the vesselness (filters.hpp); Python
// (geodesia.metrics.vessels) validates the arguments and allocates the outputs, this layer
// re-checks what the core relies on (dtypes, shapes, contiguity, finite scales) and runs
// with the GIL released on all cores.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/vector.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bindings_common.hpp"
#include "filters.hpp"
#include "vessel_rows.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using geodesia::bind::CArray;
using geodesia::bind::require;
namespace gf = geodesia::filters;

constexpr double kTruncate = 5.0;  // as geodesia.metrics._filters (scipy's truncate)

template <class A>
void same_shape(const A& a, const std::vector<int64_t>& shape, const char* name) {
    require(a.ndim() == shape.size(), std::string(name) + " must have the image's shape");
    for (size_t k = 0; k < shape.size(); ++k)
        require(static_cast<int64_t>(a.shape(k)) == shape[k], std::string(name) + " must have the image's shape");
}

template <class A>
std::vector<int64_t> shape_of(const A& a) {
    std::vector<int64_t> s(a.ndim());
    for (size_t k = 0; k < a.ndim(); ++k) s[k] = static_cast<int64_t>(a.shape(k));
    return s;
}

unsigned thread_count(int threads) {
    require(threads >= 0, "threads must be >= 0 (0: all cores)");
    return threads == 0 ? 1024u : static_cast<unsigned>(threads);
}

struct Outputs {
    std::optional<CArray<float>> best, before, after, prev;
    std::optional<CArray<int32_t>> kbest;
    bool given() const { return best || kbest || before || after || prev; }
    bool all() const { return best && kbest && before && after && prev; }
    gf::Best view() { return {best->data(), kbest->data(), before->data(), after->data(), prev->data()}; }
    void check(const std::vector<int64_t>& shape) {
        require(!given() || all(), "give all of best, kbest, before, after and prev, or none");
        if (!all()) return;
        same_shape(*best, shape, "best");
        same_shape(*kbest, shape, "kbest");
        same_shape(*before, shape, "before");
        same_shape(*after, shape, "after");
        same_shape(*prev, shape, "prev");
    }
};

// One scale of the vesselness: with best & co, the response (gamma) folded into the running
// best; else with first and s2, the gamma-free terms; else nothing. Returns max S^2.
double vesselness_scale(CArray<const float> image, CArray<const double> spacing, double sigma, bool sato, double alpha,
                        double beta, double gamma, int k, std::optional<CArray<float>> first,
                        std::optional<CArray<float>> s2, std::optional<CArray<float>> best,
                        std::optional<CArray<int32_t>> kbest, std::optional<CArray<float>> before,
                        std::optional<CArray<float>> after, std::optional<CArray<float>> prev,
                        std::optional<CArray<float>> scratch, int threads) {
    const int d = static_cast<int>(image.ndim());
    require(d == 2 || d == 3, "image must be 2- or 3-dimensional");
    const auto shape = shape_of(image);
    for (int a = 0; a < d; ++a) require(shape[a] > 0, "image must not be empty");
    require(spacing.ndim() == 1 && spacing.shape(0) == size_t(d), "spacing must have one value per axis");
    const double* h = spacing.data();
    for (int a = 0; a < d; ++a) require(std::isfinite(h[a]) && h[a] > 0, "spacing must be finite and > 0");
    require(std::isfinite(sigma) && sigma > 0, "sigma must be finite and > 0");
    int64_t side = 0;
    for (int a = 0; a < d; ++a) side = std::max(side, shape[a]);
    for (int a = 0; a < d; ++a)
        require(sigma / h[a] <= double(side), "sigma must be at most the image's largest side in samples");
    require(std::isfinite(alpha) && alpha > 0 && std::isfinite(beta) && beta > 0, "alpha and beta must be > 0");
    require(k >= 0, "k must be >= 0");
    require(first.has_value() == s2.has_value(), "give both first and s2, or neither");
    Outputs out{best, before, after, prev, kbest};
    out.check(shape);
    require(!(out.all() && first), "give either the terms (first, s2) or the running best, not both");
    require(!out.all() || sato || (std::isfinite(gamma) && gamma > 0), "gamma must be finite and > 0");
    if (first) {
        same_shape(*first, shape, "first");
        same_shape(*s2, shape, "s2");
    }
    const unsigned nt = thread_count(threads);
    std::vector<gf::AxisKernels> ks(d);
    for (int a = 0; a < d; ++a) {
        const double s = sigma / h[a] / std::sqrt(2.0);
        ks[a] = {gf::gaussian_kernel(s, 0, kTruncate), gf::gaussian_kernel(s, 1, kTruncate)};
    }
    // scale normalisation sigma^2 / (h_i h_j), in float32 as the numpy path
    gf::RowTask task;
    task.d = d;
    for (int i = 0, c = 0; i < d; ++i)
        for (int j = i; j < d; ++j, ++c) task.scale[c] = static_cast<float>(h[i] * h[j]);
    task.sig2 = static_cast<float>(sigma * sigma);
    task.vp = gf::VesselParams{sato, alpha, beta};
    task.two_g2 = static_cast<float>(2 * gamma * gamma);
    task.first = first ? first->data() : nullptr;
    task.s2 = s2 ? s2->data() : nullptr;
    task.run_best = out.all();
    task.norm_only = !task.run_best && !task.first;  // the first pass of the automatic gamma
    if (task.run_best) task.best = out.view();
    task.k = k;
    gf::Scratch work;
    if (scratch) {
        int64_t n = 1;
        for (auto v : shape) n *= v;
        require(scratch->ndim() == 1 && int64_t(scratch->shape(0)) == 3 * n, "scratch must hold 3 floats per voxel");
        work.use(scratch->data(), size_t(n));
    }
    std::vector<double> block_max;
    geodesia::bind::released(nullptr, [&](geodesia::Progress* prog) {  // Ctrl-C stops it between blocks
        int64_t n0 = shape[0], plane = 1;
        for (int a = 1; a < d; ++a) plane *= shape[a];
        block_max.assign(gf::stage_b_blocks(n0, plane), 0.0);
        gf::hessian_rows(image.data(), d, shape.data(), ks, work, nt, prog,
                         [&](int64_t b, int64_t off, int64_t n, const float* const* hr) {
                             block_max[b] = std::max(block_max[b], double(gf::vessel_row(task, off, n, hr)));
                         });
        return 0;
    });
    double m = 0;
    for (double v : block_max) m = std::max(m, v);
    return m;
}

// Scales 0 .. K-1's responses from their kept terms (first[k], s2[k]), folded into the
// running best in order: voxel chunk by voxel chunk, so that the running best stays in cache
// over the scales (the same updates as K calls of one scale each).
void vesselness_update(std::vector<CArray<const float>> first, std::vector<CArray<const float>> s2, double gamma,
                       bool sato, CArray<float> best, CArray<int32_t> kbest, CArray<float> before, CArray<float> after,
                       CArray<float> prev, int threads) {
    require(!first.empty() && first.size() == s2.size(), "give first and s2 for each of the scales, at least one");
    require(sato || (std::isfinite(gamma) && gamma > 0), "gamma must be finite and > 0");
    const auto shape = shape_of(best);
    for (size_t k = 0; k < first.size(); ++k) {
        same_shape(first[k], shape, "first");
        same_shape(s2[k], shape, "s2");
    }
    Outputs out{best, before, after, prev, kbest};
    out.check(shape);
    const unsigned nt = thread_count(threads);
    int64_t n = 1;
    for (auto s : shape) n *= s;
    const float two_g2 = static_cast<float>(2 * gamma * gamma);
    gf::Best bst = out.view();
    std::vector<const float*> f, q;
    for (size_t k = 0; k < first.size(); ++k) {
        f.push_back(first[k].data());
        q.push_back(s2[k].data());
    }
    const int ns = static_cast<int>(f.size());
    nb::gil_scoped_release release;
    const int64_t cw = 1 << 16;
    geodesia::for_blocks((n + cw - 1) / cw, nt, [&](int64_t b) {
        float resp[256];
        for (int64_t i0 = b * cw; i0 < std::min(n, (b + 1) * cw); i0 += 256) {
            const int64_t w = std::min<int64_t>(256, n - i0);
            for (int k = 0; k < ns; ++k) {
                for (int64_t j = 0; j < w; ++j) resp[j] = gf::combine(f[k][i0 + j], q[k][i0 + j], two_g2, sato);
                bst.update(i0, w, k, resp);
            }
        }
        return true;
    });
}

// The best scale per voxel, refined on log(sigma) by a parabola through the best response
// and its neighbours' (vessels._refine); 0 where best <= 0.
void vesselness_refine(CArray<const double> logsig, CArray<const float> best, CArray<const int32_t> kbest,
                       CArray<const float> before, CArray<const float> after, CArray<double> scale, int threads) {
    const auto shape = shape_of(best);
    same_shape(kbest, shape, "kbest");
    same_shape(before, shape, "before");
    same_shape(after, shape, "after");
    same_shape(scale, shape, "scale");
    require(logsig.ndim() == 1 && logsig.shape(0) > 0, "logsig must be a non-empty vector");
    const int64_t ns = static_cast<int64_t>(logsig.shape(0));
    const double* x = logsig.data();
    int64_t n = 1;
    for (auto s : shape) n *= s;
    const int32_t* kb = kbest.data();
    bool in_range = true;  // one require: its message is a std::string built per call
    for (int64_t i = 0; i < n; ++i) in_range &= kb[i] >= 0 && kb[i] < ns;
    require(in_range, "kbest must index logsig");
    const float *bst = best.data(), *y0 = before.data(), *y2 = after.data();
    double* out = scale.data();
    const unsigned nt = thread_count(threads);
    nb::gil_scoped_release release;
    const int64_t cw = 1 << 16;
    geodesia::for_blocks((n + cw - 1) / cw, nt, [&](int64_t blk) {
        for (int64_t i = blk * cw; i < std::min(n, (blk + 1) * cw); ++i) {
            const int32_t k = kb[i];
            double v = x[k];
            if (k > 0 && k < ns - 1 && std::isfinite(y0[i]) && std::isfinite(y2[i])) {
                const double xa = x[k - 1], xb = x[k], xc = x[k + 1];
                const double a = y0[i], b = bst[i], c = y2[i];
                const double num = (xb - xa) * (xb - xa) * (b - c) - (xb - xc) * (xb - xc) * (b - a);
                const double den = (xb - xa) * (b - c) - (xb - xc) * (b - a);
                const double xv = den > 0 ? xb - 0.5 * num / den : xb;
                v = std::min(std::max(xv, xa), xc);
            }
            out[i] = bst[i] <= 0 ? 0.0 : std::exp(v);
        }
        return true;
    });
}

}  // namespace

void bind_filters(nb::module_& m) {
    m.def("vesselness_scale", &vesselness_scale, nb::kw_only(), "image"_a, "spacing"_a, "sigma"_a, "sato"_a, "alpha"_a,
          "beta"_a, "gamma"_a, "k"_a, "first"_a.noconvert().none(), "s2"_a.noconvert().none(),
          "best"_a.noconvert().none(), "kbest"_a.noconvert().none(), "before"_a.noconvert().none(),
          "after"_a.noconvert().none(), "prev"_a.noconvert().none(), "scratch"_a.noconvert().none() = nb::none(),
          "threads"_a = 0,
          "One scale of the Hessian vesselness (float32 Gaussian derivatives, closed-form eigenvalues): the "
          "gamma-free terms into first/s2, or the response folded into the running best; see "
          "geodesia.metrics.vesselness_filter. Returns the largest S^2.");
    m.def("vesselness_update", &vesselness_update, nb::kw_only(), "first"_a, "s2"_a, "gamma"_a, "sato"_a,
          "best"_a.noconvert(), "kbest"_a.noconvert(), "before"_a.noconvert(), "after"_a.noconvert(),
          "prev"_a.noconvert(), "threads"_a = 0,
          "Scales 0..K-1's responses from their kept terms (lists first, s2), folded into the running best in order.");
    m.def("vesselness_refine", &vesselness_refine, nb::kw_only(), "logsig"_a, "best"_a, "kbest"_a, "before"_a,
          "after"_a, "scale"_a.noconvert(), "threads"_a = 0,
          "The best scale per voxel refined on log(sigma) between its neighbours (0 where best <= 0).");
}
