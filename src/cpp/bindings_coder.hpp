// What the bindings of range-coded streams share (bindings_coder.cpp, bindings_raster.cpp):
// a Python RangeEncoder's state in, checked, and out again with the bytes written.
#pragma once

#include <nanobind/nanobind.h>

#include <cstdint>

#include "bindings_common.hpp"
#include "rangecoder.hpp"

namespace geodesia::bind {

inline constexpr int64_t kValueLimit = int64_t(1) << 40;  // |values| coded (the Exp-Golomb codes stay within 64 bits)

inline geodesia::RangeCoder coder(uint64_t low, uint64_t range, uint64_t cache, int64_t cache_size) {
    require(low < (uint64_t(1) << 33) && range >= 1 && range <= 0xFFFFFFFFu && cache <= 0xFF && cache_size >= 1,
            "not a range coder state");
    geodesia::RangeCoder rc;
    rc.low = low, rc.range = range, rc.cache = cache, rc.cache_size = cache_size;
    return rc;
}

inline nb::tuple state(const geodesia::RangeCoder& rc) {
    return nb::make_tuple(rc.low, rc.range, rc.cache, rc.cache_size,
                          nb::bytes(reinterpret_cast<const char*>(rc.out.data()), rc.out.size()));
}

}  // namespace geodesia::bind
