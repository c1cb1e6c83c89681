// What the nanobind binding files share: the array type they accept and the argument check
// that turns into a Python ValueError.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "progress.hpp"
#include "state.hpp"

namespace geodesia::bind {

namespace nb = nanobind;

// C-contiguous CPU array of T (Python validates and converts before calling).
template <class T>
using CArray = nb::ndarray<T, nb::c_contig, nb::device::cpu>;

// A numpy array that takes over v: (rows,) when cols is 0, else (rows, cols).
template <class T>
nb::ndarray<nb::numpy, T> to_numpy(std::vector<T>&& v, size_t rows, size_t cols = 0) {
    auto* own = new std::vector<T>(std::move(v));
    nb::capsule owner(own, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    const size_t shape[2] = {rows, cols};
    return nb::ndarray<nb::numpy, T>(own->data(), cols ? 2 : 1, shape, owner);
}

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

// The ident of the thread that runs Python's signal handlers (the main thread), read once
// when the module is imported (bindings.cpp); other threads never see a pending Ctrl-C.
inline unsigned long& signal_thread() {
    static unsigned long ident = 0;
    return ident;
}

// The poll hook of a solve run in the calling thread: runs Python's pending signal handlers
// (Ctrl-C raises KeyboardInterrupt there). True when one raised; its exception stays pending.
inline bool python_signal_raised() {
    nb::gil_scoped_acquire gil;
    return PyErr_CheckSignals() != 0;
}

// Runs solve(progress) with the GIL released. With no progress handle (a solve in the calling
// thread: Python's worker-thread path passes one and cancels it itself) on the main thread, the
// solve gets a local one that polls python_signal_raised, and the exception a signal handler
// raised (Ctrl-C's KeyboardInterrupt) propagates once the solve has unwound. Elsewhere progress
// stays null (the solvers accept that: no reports, no stop).
template <class Solve>
auto released(Progress* progress, Solve&& solve) {
    Progress local;
    if (!progress && PyThread_get_thread_ident() == signal_thread()) {
        local.set_poll(&python_signal_raised);
        progress = &local;
    }
    try {
        nb::gil_scoped_release release;
        return solve(progress);
    } catch (const Cancelled&) {
        if (PyErr_Occurred()) throw nb::python_error();
        throw;
    }
}

}  // namespace geodesia::bind
