// nanobind bindings of the path tools (backtrack: geodesia.grid.backtracking validates
// its arguments; march_astar: geodesia.grid.astar); this layer re-checks what the core
// relies on and releases the GIL (Ctrl-C still stops them: bindings_common.hpp, released).
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/tuple.h>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bindings_common.hpp"
#include "astar.hpp"
#include "backtrack.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using geodesia::bind::CArray;
using geodesia::bind::require;

template <int D>
geodesia::BacktrackResult run(const int64_t* shape, const geodesia::BacktrackInput& in, const double* start) {
    geodesia::Backtracker<D> b(shape, in);
    return b.run(start);
}

// Returns (points (n, d), seed index or -1, number of discrete steps).
nb::tuple backtrack(CArray<const double> u, CArray<const uint8_t> state, std::optional<CArray<const double>> cost,
                    std::optional<CArray<const double>> tensors, CArray<const double> spacing,
                    CArray<const double> seeds, CArray<const double> start, double step, int64_t max_steps) {
    const int d = static_cast<int>(u.ndim());
    require(d >= 1 && d <= 3, "distance must be 1-, 2- or 3-dimensional");
    require(state.ndim() == u.ndim(), "state must have the shape of distance");
    for (int k = 0; k < d; ++k) require(state.shape(k) == u.shape(k), "state must have the shape of distance");
    require(cost.has_value() != tensors.has_value(), "give exactly one of cost and tensors");
    if (cost) {
        require(cost->ndim() == u.ndim(), "cost must have the shape of distance");
        for (int k = 0; k < d; ++k) require(cost->shape(k) == u.shape(k), "cost must have the shape of distance");
    } else {
        require(d >= 2 && tensors->ndim() == size_t(d + 2), "tensors must have shape (*shape, d, d), d = 2 or 3");
        for (int k = 0; k < d; ++k) require(tensors->shape(k) == u.shape(k), "tensors must have the shape of distance");
        require(tensors->shape(d) == size_t(d) && tensors->shape(d + 1) == size_t(d), "tensors must be d x d");
    }
    require(spacing.ndim() == 1 && spacing.shape(0) == size_t(d), "spacing must have one value per axis");
    require(seeds.ndim() == 2 && seeds.shape(1) == size_t(d), "seeds must have shape (n, ndim)");
    require(start.ndim() == 1 && start.shape(0) == size_t(d), "start must have ndim values");
    require(std::isfinite(step) && step > 0 && step <= 1, "step must be in (0, 1]");
    require(max_steps >= 0, "max_steps must be >= 0");
    int64_t shape[3];
    for (int k = 0; k < d; ++k) {
        shape[k] = static_cast<int64_t>(u.shape(k));
        require(start.data()[k] >= 0 && start.data()[k] <= static_cast<double>(shape[k] - 1),
                "start must lie inside the grid");
    }
    geodesia::BacktrackInput in;
    in.u = u.data();
    in.state = state.data();
    in.cost = cost ? cost->data() : nullptr;
    in.tensors = tensors ? tensors->data() : nullptr;
    in.spacing = spacing.data();
    in.seeds = seeds.data();
    in.n_seeds = static_cast<int64_t>(seeds.shape(0));
    in.step = step;
    in.max_steps = max_steps;
    const geodesia::BacktrackResult r = geodesia::bind::released(nullptr, [&](geodesia::Progress* prog) {
        in.progress = prog;
        switch (d) {
            case 1: return run<1>(shape, in, start.data());
            case 2: return run<2>(shape, in, start.data());
            default: return run<3>(shape, in, start.data());
        }
    });
    const size_t n = r.points.size() / static_cast<size_t>(d);
    auto* data = new double[r.points.size()];
    std::copy(r.points.begin(), r.points.end(), data);
    nb::capsule owner(data, [](void* q) noexcept { delete[] static_cast<double*>(q); });
    size_t shp[2] = {n, static_cast<size_t>(d)};
    return nb::make_tuple(nb::ndarray<nb::numpy, double>(data, 2, shp, owner), r.seed, r.discrete_steps);
}

// Goal-directed march for a leg, into the caller's distance and state (the grid shape,
// fully written). Returns the info dict (stop: "targets" once every target is accepted).
nb::dict march_astar(CArray<const double> cost, CArray<const double> spacing, std::optional<CArray<const uint8_t>> mask,
                     CArray<const double> seeds, CArray<const double> seed_values, CArray<const double> goal,
                     CArray<const int64_t> targets, double weight, int order, CArray<double> distance,
                     CArray<uint8_t> state) {
    const int d = static_cast<int>(cost.ndim());
    require(d >= 1 && d <= 3, "cost must be 1-, 2- or 3-dimensional");
    require(spacing.ndim() == 1 && spacing.shape(0) == size_t(d), "spacing must have one value per axis");
    require(seeds.ndim() == 2 && seeds.shape(1) == size_t(d) && seeds.shape(0) > 0, "seeds must have shape (n, ndim)");
    require(seed_values.ndim() == 1 && seed_values.shape(0) == seeds.shape(0), "one seed value per seed");
    require(goal.ndim() == 1 && goal.shape(0) == size_t(d), "goal must have ndim values");
    require(targets.ndim() == 1, "targets must be flat indices");
    require(std::isfinite(weight) && weight >= 0 && weight <= 1, "weight must be in [0, 1]");
    require(order == 1 || order == 2, "order must be 1 or 2");
    const auto same = [&](const auto& a, const char* name) {
        require(a.ndim() == cost.ndim(), std::string(name) + " must have the shape of cost");
        for (int k = 0; k < d; ++k) require(a.shape(k) == cost.shape(k), std::string(name) + " must have the shape of cost");
    };
    if (mask) same(*mask, "mask");
    same(distance, "distance");
    same(state, "state");
    int64_t shape[3];
    for (int k = 0; k < d; ++k) shape[k] = static_cast<int64_t>(cost.shape(k));
    const int64_t n = static_cast<int64_t>(cost.size());
    for (size_t t = 0; t < targets.shape(0); ++t)
        require(targets.data()[t] >= 0 && targets.data()[t] < n, "targets index out of range");
    geodesia::AStarInput in;
    in.cost = cost.data();
    in.mask = mask ? mask->data() : nullptr;
    in.seeds = seeds.data();
    in.seed_values = seed_values.data();
    in.n_seeds = static_cast<int64_t>(seeds.shape(0));
    in.goal = goal.data();
    in.targets = targets.data();
    in.n_targets = static_cast<int64_t>(targets.shape(0));
    in.weight = weight;
    in.order = order;
    const geodesia::MarchInfo info = geodesia::bind::released(nullptr, [&](geodesia::Progress* prog) {
        in.progress = prog;
        return geodesia::march_astar(d, shape, spacing.data(), in, distance.data(), state.data());
    });
    return geodesia::bind::info_dict(info);
}

}  // namespace

void bind_paths(nb::module_& m) {
    m.def("backtrack", &backtrack, nb::kw_only(), "distance"_a, "state"_a, "cost"_a.none(), "tensors"_a.none(),
          "spacing"_a, "seeds"_a, "start"_a, "step"_a, "max_steps"_a,
          "Descend a distance map along the upwind geodesic flow; see geodesia.grid.backtracking. "
          "Returns (points, seed, discrete_steps).");
    m.def("march_astar", &march_astar, nb::kw_only(), "cost"_a, "spacing"_a, "mask"_a.none(), "seeds"_a,
          "seed_values"_a, "goal"_a, "targets"_a, "weight"_a, "order"_a, "distance"_a.noconvert(),
          "state"_a.noconvert(),
          "Goal-directed fast marching for a leg into the caller's distance and state; see geodesia.grid.astar. "
          "Returns the info dict.");
}
