// nanobind bindings of the codec's range-coded streams (rangecoder.hpp). Each kernel takes
// a Python RangeEncoder's state (low, range, cache, cache_size) and returns the new state,
// the bytes it wrote, and what else it computes (geodesia.meshing.rangecoder's
// RangeEncoder.run); arguments are checked here, the coding runs with the GIL released.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "bindings_common.hpp"
#include "bindings_coder.hpp"
#include "rangecoder.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using geodesia::bind::CArray;
using geodesia::bind::coder;
using geodesia::bind::kValueLimit;
using geodesia::bind::require;
using geodesia::bind::state;

// Bits values[j] under probs[ctx[j]] (probs adapted in place).
nb::tuple range_bits(uint64_t low, uint64_t range, uint64_t cache, int64_t cache_size, CArray<int32_t> probs,
                     CArray<const int64_t> ctx, CArray<const int64_t> values) {
    geodesia::RangeCoder rc = coder(low, range, cache, cache_size);
    require(probs.ndim() == 1 && ctx.ndim() == 1 && values.ndim() == 1 && ctx.shape(0) == values.shape(0),
            "probs, ctx and values must be 1-D, ctx and values of one length");
    bool ok = true;
    for (size_t i = 0; i < probs.shape(0); ++i) ok &= probs.data()[i] >= 1 && probs.data()[i] <= 2047;
    require(ok, "probs must be in [1, 2047]");
    for (size_t j = 0; j < ctx.shape(0); ++j) ok &= ctx.data()[j] >= 0 && static_cast<size_t>(ctx.data()[j]) < probs.shape(0);
    require(ok, "ctx index out of range");
    {
        nb::gil_scoped_release release;
        geodesia::code_bits(rc, probs.data(), ctx.data(), values.data(), static_cast<int64_t>(ctx.shape(0)));
    }
    return state(rc);
}

// Predicted values (streams.encode_values) over the graph (indptr, indices).
nb::tuple range_values(uint64_t low, uint64_t range, uint64_t cache, int64_t cache_size, CArray<const int64_t> values,
                       CArray<const int64_t> indptr, CArray<const int64_t> indices, int64_t start) {
    geodesia::RangeCoder rc = coder(low, range, cache, cache_size);
    const size_t n = values.ndim() == 1 ? values.shape(0) : 0;
    require(values.ndim() == 1 && indptr.ndim() == 1 && indices.ndim() == 1 && indptr.shape(0) == n + 1,
            "values must be (n,), indptr (n + 1,), indices 1-D");
    bool ok = indptr.data()[0] == 0 && static_cast<size_t>(indptr.data()[n]) == indices.shape(0);
    for (size_t i = 0; i < n; ++i) ok &= indptr.data()[i] <= indptr.data()[i + 1];
    require(ok, "indptr must rise from 0 to len(indices)");
    for (size_t e = 0; e < indices.shape(0); ++e) ok &= indices.data()[e] >= 0 && static_cast<size_t>(indices.data()[e]) < n;
    require(ok, "indices out of range");
    for (size_t i = 0; i < n; ++i) ok &= values.data()[i] > -kValueLimit && values.data()[i] < kValueLimit;
    require(ok && start > -kValueLimit && start < kValueLimit, "values must lie within +-2^40");
    {
        nb::gil_scoped_release release;
        geodesia::code_values(rc, values.data(), static_cast<int64_t>(n), indptr.data(), indices.data(), start);
    }
    return state(rc);
}

// Distinct points (n, 2) of an h x w grid (streams.encode_points); also returns their order.
nb::tuple range_points(uint64_t low, uint64_t range, uint64_t cache, int64_t cache_size, CArray<const int64_t> points,
                       int64_t h, int64_t w) {
    geodesia::RangeCoder rc = coder(low, range, cache, cache_size);
    require(points.ndim() == 2 && points.shape(1) == 2, "points must have shape (n, 2)");
    require(h >= 1 && w >= 1 && h < (int64_t(1) << 31) && w < (int64_t(1) << 31), "shape must be two sizes in [1, 2^31)");
    const size_t n = points.shape(0);
    bool ok = true;
    for (size_t i = 0; i < n; ++i) {
        const int64_t r = points.data()[2 * i], c = points.data()[2 * i + 1];
        ok &= r >= 0 && r < h && c >= 0 && c < w;
    }
    require(ok, "points must lie in the grid");
    std::vector<int64_t> order(n);
    {
        nb::gil_scoped_release release;
        geodesia::code_points(rc, points.data(), static_cast<int64_t>(n), h, w, order.data());
    }
    nb::tuple st = state(rc);
    return nb::make_tuple(st[0], st[1], st[2], st[3], st[4], geodesia::bind::to_numpy(std::move(order), n));
}

}  // namespace

void bind_coder(nb::module_& m) {
    m.def("range_bits", &range_bits, "low"_a, "range"_a, "cache"_a, "cache_size"_a, "probs"_a.noconvert(), "ctx"_a,
          "values"_a, "Range-code bits values[j] under probs[ctx[j]]; returns (low, range, cache, cache_size, bytes).");
    m.def("range_values", &range_values, "low"_a, "range"_a, "cache"_a, "cache_size"_a, "values"_a, "indptr"_a,
          "indices"_a, "start"_a,
          "Range-code predicted integer values (geodesia.meshing.streams.encode_values); returns the new state and bytes.");
    m.def("range_points", &range_points, "low"_a, "range"_a, "cache"_a, "cache_size"_a, "points"_a, "h"_a, "w"_a,
          "Range-code distinct grid points by kd-tree counts (geodesia.meshing.streams.encode_points); returns the new "
          "state, the bytes and the coded order.");
}
