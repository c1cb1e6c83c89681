// What the nanobind binding files share: the array type they accept and the argument check
// that turns into a Python ValueError.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <stdexcept>
#include <string>

#include "state.hpp"

namespace geodesia::bind {

namespace nb = nanobind;

// C-contiguous CPU array of T (Python validates and converts before calling).
template <class T>
using CArray = nb::ndarray<T, nb::c_contig, nb::device::cpu>;

// std::invalid_argument, which nanobind raises as ValueError.
inline void require(bool ok, const std::string& msg) {
    if (!ok) throw std::invalid_argument(msg);
}

// Front.stop of a solver's stop code (state.hpp).
inline const char* stop_name(int stop) {
    static const char* names[] = {"complete", "targets", "max_distance", "max_sweeps"};
    return names[stop];
}

// The info dict of a march.
inline nb::dict info_dict(const MarchInfo& info) {
    nb::dict r;
    r["accepted"] = info.accepted;
    r["sweeps"] = info.sweeps;
    r["residual"] = info.residual;
    r["queue_peak"] = info.queue_peak;
    r["stop"] = stop_name(info.stop);
    return r;
}

}  // namespace geodesia::bind
