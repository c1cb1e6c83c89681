// nanobind module geodesia._core. Python (geodesia.grid.march) validates arguments and
// allocates the outputs; this layer re-checks what the core relies on (shapes, dtypes,
// contiguity) and runs the solvers with the GIL released.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <type_traits>
#include <stdexcept>
#include <memory>
#include <string>
#include <vector>

#include "bindings_common.hpp"
#include "isotropic.hpp"
#include "riemann.hpp"
#include "riemann_fps.hpp"
#include "selling.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using geodesia::bind::CArray;
using geodesia::bind::require;

// a has the shape of the grid (shape[0, d)).
template <class A>
void grid_shaped(const A& a, const std::vector<size_t>& shape, const char* name) {
    require(a.ndim() == shape.size(), std::string(name) + " must have the grid shape");
    for (size_t k = 0; k < shape.size(); ++k)
        require(a.shape(k) == shape[k], std::string(name) + " must have the grid shape");
}

template <class A>
std::vector<size_t> shape_of(const A& a) {
    std::vector<size_t> shape(a.ndim());
    for (size_t k = 0; k < a.ndim(); ++k) shape[k] = a.shape(k);
    return shape;
}

// Seeds (n, d) with one value each, n >= 1; flat targets inside a grid of n points.
void check_points(const CArray<const double>& seeds, const CArray<const double>& seed_values,
                  const CArray<const int64_t>& targets, int d, int64_t n) {
    require(seeds.ndim() == 2 && static_cast<int>(seeds.shape(1)) == d && seeds.shape(0) > 0,
            "seeds must have shape (n, ndim) with n >= 1");
    require(seed_values.ndim() == 1 && seed_values.shape(0) == seeds.shape(0),
            "seed_values must have one value per seed");
    require(targets.ndim() == 1, "targets must be a flat index array");
    for (size_t t = 0; t < targets.shape(0); ++t)
        require(targets.data()[t] >= 0 && targets.data()[t] < n, "targets index out of range");
}

// Fast marching or sweeps for an isotropic cost, into the caller's distance, labels
// (optional) and state, each of the grid shape and fully written. Returns the info dict.
nb::dict march_isotropic(CArray<const double> cost, CArray<const double> spacing, CArray<const double> seeds,
                         CArray<const double> seed_values, std::optional<CArray<const uint8_t>> mask,
                         CArray<const int64_t> targets, CArray<double> distance, std::optional<CArray<int32_t>> labels,
                         CArray<uint8_t> state, int order, bool factoring, double max_distance, bool iterative,
                         double tol, int64_t max_sweeps, double bucket_width, geodesia::Progress* progress) {
    const int d = static_cast<int>(cost.ndim());
    require(d >= 1 && d <= 3, "cost must be 1-, 2- or 3-dimensional");
    require(spacing.ndim() == 1 && static_cast<int>(spacing.shape(0)) == d, "spacing must have one value per axis");
    require(cost.size() < (size_t(1) << 62), "grid too large");
    const int64_t n = static_cast<int64_t>(cost.size());
    check_points(seeds, seed_values, targets, d, n);
    require(seeds.shape(0) < (size_t(1) << 31), "too many seeds");
    require(order == 1 || order == 2, "order must be 1 or 2");
    require(max_sweeps > 0, "max_sweeps must be > 0");
    require(bucket_width >= 0 && std::isfinite(bucket_width), "bucket_width must be finite and >= 0");
    const std::vector<size_t> grid = shape_of(cost);
    grid_shaped(distance, grid, "distance");
    grid_shaped(state, grid, "state");
    if (labels) grid_shaped(*labels, grid, "labels");
    if (mask) grid_shaped(*mask, grid, "mask");

    int64_t shape[3];
    for (int k = 0; k < d; ++k) shape[k] = static_cast<int64_t>(grid[k]);
    geodesia::IsoInput in;
    in.cost = cost.data();
    in.mask = mask ? mask->data() : nullptr;
    in.seeds = seeds.data();
    in.seed_values = seed_values.data();
    in.n_seeds = static_cast<int64_t>(seeds.shape(0));
    in.targets = targets.data();
    in.n_targets = static_cast<int64_t>(targets.shape(0));
    geodesia::IsoOutput out;
    out.distance = distance.data();
    out.labels = labels ? labels->data() : nullptr;
    out.state = state.data();
    geodesia::IsoOptions opt;
    opt.order = order;
    opt.factoring = factoring;
    opt.max_distance = max_distance;
    opt.iterative = iterative;
    opt.tol = tol;
    opt.max_sweeps = max_sweeps;
    opt.bucket_width = bucket_width;
    const geodesia::MarchInfo info = geodesia::bind::released(progress, [&](geodesia::Progress* prog) {
        opt.progress = prog;
        switch (d) {
            case 1: return geodesia::solve_isotropic<1>(shape, spacing.data(), in, out, opt);
            case 2: return geodesia::solve_isotropic<2>(shape, spacing.data(), in, out, opt);
            default: return geodesia::solve_isotropic<3>(shape, spacing.data(), in, out, opt);
        }
    });
    return geodesia::bind::info_dict(info);
}

template <int D>
void selling_all(const double* t, int64_t n, double* rho, int32_t* off) {
    constexpr int M = D * (D + 1) / 2;
    int64_t failed = -1;
    {
        nb::gil_scoped_release release;
        for (int64_t a = 0; a < n && failed < 0; ++a) {
            geodesia::SellingStencil<D> st;
            if (geodesia::selling<D>(t + a * D * D, st) < 0) {
                failed = a;
                break;
            }
            for (int k = 0; k < M; ++k) {
                rho[a * M + k] = st.rho[k];
                for (int r = 0; r < D; ++r) off[(a * M + k) * D + r] = st.v[k][r];
            }
        }
    }
    require(failed < 0, "tensors: Selling's algorithm did not settle at tensor " +
                            std::to_string(failed) + " (not positive definite, or too anisotropic)");
}

// Fills rho (n, M) and offsets (n, M, d) in place for tensors (n, d, d), d = 2 or 3.
void selling_decomposition(CArray<const double> tensors, CArray<double> rho, CArray<int32_t> offsets) {
    require(tensors.ndim() == 3 && tensors.shape(1) == tensors.shape(2) &&
                (tensors.shape(1) == 2 || tensors.shape(1) == 3),
            "tensors must have shape (n, d, d) with d = 2 or 3");
    const int d = static_cast<int>(tensors.shape(1));
    const size_t n = tensors.shape(0), M = static_cast<size_t>(d * (d + 1) / 2);
    require(rho.ndim() == 2 && rho.shape(0) == n && rho.shape(1) == M, "rho must have shape (n, d(d+1)/2)");
    require(offsets.ndim() == 3 && offsets.shape(0) == n && offsets.shape(1) == M &&
                offsets.shape(2) == static_cast<size_t>(d),
            "offsets must have shape (n, d(d+1)/2, d)");
    if (d == 2) selling_all<2>(tensors.data(), static_cast<int64_t>(n), rho.data(), offsets.data());
    else selling_all<3>(tensors.data(), static_cast<int64_t>(n), rho.data(), offsets.data());
}

// Ghost cells of a tensor field (see edge_reach), into pad (d, 2); false when a Selling
// decomposition does not settle.
bool edge_reach(CArray<const double> tensors, CArray<const double> spacing, CArray<int64_t> pad) {
    const int d = static_cast<int>(tensors.ndim()) - 2;
    require(d == 2 || d == 3, "tensors must have shape (*shape, d, d) with d = 2 or 3");
    require(tensors.shape(d) == static_cast<size_t>(d) && tensors.shape(d + 1) == static_cast<size_t>(d),
            "tensors must have shape (*shape, d, d)");
    require(spacing.ndim() == 1 && static_cast<int>(spacing.shape(0)) == d, "spacing must have one value per axis");
    require(pad.ndim() == 2 && static_cast<int>(pad.shape(0)) == d && pad.shape(1) == 2, "pad must have shape (d, 2)");
    int64_t shape[3];
    for (int k = 0; k < d; ++k) {
        shape[k] = static_cast<int64_t>(tensors.shape(k));
        require(shape[k] > 0, "tensors must not be empty");
    }
    nb::gil_scoped_release release;
    return d == 2 ? geodesia::edge_reach<2>(tensors.data(), shape, spacing.data(), pad.data())
                  : geodesia::edge_reach<3>(tensors.data(), shape, spacing.data(), pad.data());
}

// Stencils of a tensor field, built once (opaque to Python, held by RiemannianMetric).
struct Stencils {
    int d = 0;
    std::unique_ptr<geodesia::RiemannStencils<2>> s2;
    std::unique_ptr<geodesia::RiemannStencils<3>> s3;
    std::vector<size_t> shape;  // the solver's grid (ghost cells included)
    std::vector<size_t> inner;  // the field's grid
    size_t bytes() const { return s2 ? s2->bytes() : s3->bytes(); }
};

Stencils* build_stencils(CArray<const double> tensors, CArray<const double> spacing, CArray<const int64_t> pad) {
    const int d = static_cast<int>(tensors.ndim()) - 2;
    require(d == 2 || d == 3, "tensors must have shape (*shape, d, d) with d = 2 or 3");
    require(tensors.shape(d) == static_cast<size_t>(d) && tensors.shape(d + 1) == static_cast<size_t>(d),
            "tensors must have shape (*shape, d, d)");
    require(spacing.ndim() == 1 && static_cast<int>(spacing.shape(0)) == d, "spacing must have one value per axis");
    require(pad.ndim() == 2 && static_cast<int>(pad.shape(0)) == d && pad.shape(1) == 2,
            "pad must have shape (d, 2): ghost cells before and after each axis");
    size_t n = 1;
    int64_t shape[3];
    auto* out = new Stencils();
    std::unique_ptr<Stencils> guard(out);
    for (int k = 0; k < d; ++k) {
        shape[k] = static_cast<int64_t>(tensors.shape(k));
        require(pad.data()[2 * k] >= 0 && pad.data()[2 * k + 1] >= 0 && pad.data()[2 * k] + pad.data()[2 * k + 1] < 65536,
                "pad must be in [0, 65536) per axis");
        out->inner.push_back(tensors.shape(k));
        out->shape.push_back(tensors.shape(k) + static_cast<size_t>(pad.data()[2 * k] + pad.data()[2 * k + 1]));
        n *= out->shape.back();
    }
    require(n < (size_t(1) << 32), "grid too large for the Riemannian solver (2^32 points)");
    out->d = d;
    {
        nb::gil_scoped_release release;
        if (d == 2)
            out->s2 = std::make_unique<geodesia::RiemannStencils<2>>(shape, spacing.data(), tensors.data(), pad.data());
        else out->s3 = std::make_unique<geodesia::RiemannStencils<3>>(shape, spacing.data(), tensors.data(), pad.data());
    }
    return guard.release();
}

// Riemannian fast marching or sweeps, into the caller's distance, labels (optional) and
// state, each of the solver's grid shape (ghost cells included) and fully written. Returns
// the info dict.
nb::dict march_riemann(const Stencils& st, CArray<const double> tensors, CArray<const double> seeds,
                       CArray<const double> seed_values, std::optional<CArray<const uint8_t>> mask,
                       CArray<const int64_t> targets, CArray<double> distance, std::optional<CArray<int32_t>> labels,
                       CArray<uint8_t> state, int order, bool factoring, double max_distance, bool iterative,
                       double tol, int64_t max_sweeps, geodesia::Progress* progress) {
    const int d = st.d;
    require(tensors.ndim() == static_cast<size_t>(d + 2) && tensors.shape(d) == static_cast<size_t>(d) &&
                tensors.shape(d + 1) == static_cast<size_t>(d),
            "tensors must have shape (*shape, d, d) and match the stencils");
    for (int k = 0; k < d; ++k) require(tensors.shape(k) == st.inner[k], "tensors must match the stencils");
    grid_shaped(distance, st.shape, "distance (ghost cells included)");
    grid_shaped(state, st.shape, "state");
    if (labels) grid_shaped(*labels, st.shape, "labels");
    if (mask) grid_shaped(*mask, st.shape, "mask");
    check_points(seeds, seed_values, targets, d, static_cast<int64_t>(distance.size()));
    require(order == 1 || order == 2, "order must be 1 or 2");
    require(max_sweeps > 0, "max_sweeps must be > 0");
    geodesia::RiemannInput in;
    in.tensors = tensors.data();
    in.mask = mask ? mask->data() : nullptr;
    in.seeds = seeds.data();
    in.n_seeds = static_cast<int64_t>(seeds.shape(0));
    in.seed_values = seed_values.data();
    in.targets = targets.data();
    in.n_targets = static_cast<int64_t>(targets.shape(0));
    in.max_distance = max_distance;
    in.factoring = factoring;
    in.order = order;
    in.iterative = iterative;
    in.tol = tol;
    in.max_sweeps = max_sweeps;
    const geodesia::MarchInfo info = geodesia::bind::released(progress, [&](geodesia::Progress* prog) {
        in.progress = prog;
        auto go = [&](const auto& stencils) {
            using S = std::decay_t<decltype(stencils)>;
            geodesia::RiemannSolver<S::kDim> s(stencils, in, distance.data(), labels ? labels->data() : nullptr,
                                               state.data());
            return s.run();
        };
        return d == 2 ? go(*st.s2) : go(*st.s3);
    });
    return geodesia::bind::info_dict(info);
}

// Farthest-point sampling of a 2-D Riemannian metric (riemann_fps.hpp): samples first..n - 1
// into points and radii from the map (distance, labels) of the first ones, on the field's
// grid (no ghost cells), distances in the core's unit. Returns how many samples there are.
int64_t fps_riemann(const Stencils& st, CArray<const double> tensors, std::optional<CArray<const uint8_t>> mask,
                    CArray<double> distance, CArray<int32_t> labels, CArray<int64_t> points, CArray<double> radii,
                    int64_t first, int order, bool factoring, bool stop_unreachable, bool prune,
                    geodesia::Progress* progress) {
    require(st.d == 2, "farthest-point sampling in the core needs a 2-D metric");
    require(tensors.ndim() == 4 && tensors.shape(2) == 2 && tensors.shape(3) == 2 && tensors.shape(0) == st.inner[0] &&
                tensors.shape(1) == st.inner[1],
            "tensors must have shape (h, w, 2, 2) and match the stencils");
    grid_shaped(distance, st.inner, "distance");
    grid_shaped(labels, st.inner, "labels");
    if (mask) grid_shaped(*mask, st.shape, "mask (ghost cells included)");
    const size_t n = points.ndim() == 2 ? points.shape(0) : 0;
    require(points.ndim() == 2 && points.shape(1) == 2, "points must have shape (n, 2)");
    require(radii.ndim() == 1 && radii.shape(0) == n, "radii must have one value per point");
    require(n < (size_t(1) << 31), "too many samples");
    require(first >= 1 && static_cast<size_t>(first) <= n, "first must be in [1, n]");
    require(order == 1 || order == 2, "order must be 1 or 2");
    bool ok = true;  // (one require: a message is a std::string)
    for (size_t i = 0; i < distance.size(); ++i) ok &= distance.data()[i] >= 0;
    require(ok, "distance must be >= 0 (inf: unreached), without NaN");
    geodesia::RiemannInput in;
    in.tensors = tensors.data();
    in.mask = mask ? mask->data() : nullptr;
    in.factoring = factoring;
    in.order = order;
    geodesia::FpsState s;
    s.distance = distance.data();
    s.labels = labels.data();
    s.points = points.data();
    s.radii = radii.data();
    s.first = first;
    s.n = static_cast<int64_t>(n);
    s.stop_unreachable = stop_unreachable;
    s.prune = prune;
    return geodesia::bind::released(progress, [&](geodesia::Progress* prog) {
        in.progress = prog;
        if (prog) prog->total.store(s.n - s.first, std::memory_order_relaxed);
        geodesia::RiemannFps<2> fps(*st.s2, in);
        return fps.run(s);
    });
}

}  // namespace

void bind_paths(nb::module_& m);  // bindings_paths.cpp
void bind_mesh(nb::module_& m);   // bindings_mesh.cpp
void bind_filters(nb::module_& m);  // bindings_filters.cpp
void bind_shapes(nb::module_& m);   // bindings_shapes.cpp
void bind_relocate(nb::module_& m);  // bindings_relocate.cpp
void bind_raster(nb::module_& m);   // bindings_raster.cpp
void bind_coder(nb::module_& m);    // bindings_coder.cpp

NB_MODULE(_core, m) {
    bind_paths(m);
    bind_mesh(m);
    bind_filters(m);
    bind_shapes(m);
    bind_relocate(m);
    bind_raster(m);
    bind_coder(m);
    m.doc() = "geodesia native core (fast marching and iterative eikonal solvers)";
    geodesia::bind::signal_thread() =
        nb::cast<unsigned long>(nb::module_::import_("threading").attr("main_thread")().attr("ident"));
    nb::class_<geodesia::Progress>(m, "Progress",
                                   "Progress of a solve running in another thread, and a way to stop it.")
        .def(nb::init<>())
        .def_prop_ro("done", [](const geodesia::Progress& p) { return p.done.load(); },
                     "accepted points (fast marching) or sweeps done (iterative)")
        .def_prop_ro("total", [](const geodesia::Progress& p) { return p.total.load(); },
                     "points to accept (fast marching), 0 when unknown")
        .def("cancel", [](geodesia::Progress& p) { p.cancel.store(true); },
             "ask the solve to stop: it raises geodesia._core.Cancelled");
    nb::exception<geodesia::Cancelled>(m, "Cancelled");
    nb::class_<Stencils>(m, "RiemannStencils", "Selling stencils and reverse lists of a tensor field")
        .def_prop_ro("nbytes", &Stencils::bytes, "memory held, in bytes");
    m.def("build_stencils", &build_stencils, "tensors"_a, "spacing"_a, "pad"_a, nb::rv_policy::take_ownership,
          "Selling stencils of a tensor field (physical step metric H, index-space dual).");
    // the outputs are written in place: no implicit conversion (a converted copy would lose them)
    m.def("march_riemann", &march_riemann, nb::kw_only(), "stencils"_a, "tensors"_a, "seeds"_a, "seed_values"_a,
          "mask"_a.none(), "targets"_a, "distance"_a.noconvert(), "labels"_a.noconvert().none(), "state"_a.noconvert(),
          "order"_a, "factoring"_a, "max_distance"_a, "iterative"_a, "tol"_a, "max_sweeps"_a,
          "progress"_a.none() = nb::none(),
          "Riemannian fast marching or sweeps into the caller's distance, labels and state (the solver's grid, "
          "ghost cells included); see geodesia.march. Returns the info dict.");
    m.def("fps_riemann", &fps_riemann, nb::kw_only(), "stencils"_a, "tensors"_a, "mask"_a.none(),
          "distance"_a.noconvert(), "labels"_a.noconvert(), "points"_a.noconvert(), "radii"_a.noconvert(), "first"_a,
          "order"_a, "factoring"_a, "stop_unreachable"_a, "prune"_a = false, "progress"_a.none() = nb::none(),
          "Farthest-point sampling of a 2-D Riemannian metric from the map of the first samples (in place); returns "
          "the number of samples.");
    m.def("edge_reach", &edge_reach, "tensors"_a, "spacing"_a, "pad"_a,
          "Ghost cells: how far the Selling offsets of each face reach out (in place); false if one does not settle.");
    m.def("selling_decomposition", &selling_decomposition, "tensors"_a, "rho"_a, "offsets"_a,
          "Selling's decomposition D = sum rho_i v_i v_i^T of each SPD tensor (in place).");
    m.def("march_isotropic", &march_isotropic, nb::kw_only(), "cost"_a, "spacing"_a, "seeds"_a, "seed_values"_a,
          "mask"_a.none(), "targets"_a, "distance"_a.noconvert(), "labels"_a.noconvert().none(), "state"_a.noconvert(),
          "order"_a, "factoring"_a, "max_distance"_a, "iterative"_a, "tol"_a, "max_sweeps"_a, "bucket_width"_a,
          "progress"_a.none() = nb::none(),
          "Isotropic eikonal solver into the caller's distance, labels and state; see geodesia.march. "
          "bucket_width 0: the exact queue. Returns the info dict.");
}
