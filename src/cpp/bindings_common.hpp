// What the nanobind binding files share: the array type they accept and the argument check
// that turns into a Python ValueError.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <stdexcept>
#include <string>

namespace geodesia::bind {

namespace nb = nanobind;

// C-contiguous CPU array of T (Python validates and converts before calling).
template <class T>
using CArray = nb::ndarray<T, nb::c_contig, nb::device::cpu>;

// std::invalid_argument, which nanobind raises as ValueError.
inline void require(bool ok, const std::string& msg) {
    if (!ok) throw std::invalid_argument(msg);
}

}  // namespace geodesia::bind
