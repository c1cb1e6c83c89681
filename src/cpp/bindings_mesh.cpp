// nanobind bindings of the triangle-mesh solvers (geodesia.mesh.march validates the
// arguments; this layer re-checks what the core relies on and releases the GIL).
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "bindings_common.hpp"
#include "mesh_march.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using geodesia::bind::CArray;
using geodesia::bind::require;

geodesia::MeshTopology* build_topology(CArray<const int32_t> faces, int64_t n_vertices) {
    require(faces.ndim() == 2 && faces.shape(1) == 3, "faces must have shape (m, 3)");
    nb::gil_scoped_release release;
    return new geodesia::MeshTopology(faces.data(), static_cast<int64_t>(faces.shape(0)), n_vertices);
}

// Holds a reference to its topology (keep_alive in the binding).
geodesia::MeshGeometry* build_geometry(const geodesia::MeshTopology& topo, CArray<const double> lengths, bool unfolding) {
    require(lengths.ndim() == 2 && lengths.shape(1) == 3 && lengths.shape(0) == static_cast<size_t>(topo.nf),
         "lengths must have shape (m, 3), one row per face");
    nb::gil_scoped_release release;
    return new geodesia::MeshGeometry(topo, lengths.data(), unfolding);
}

nb::dict march_mesh(const geodesia::MeshGeometry& geo, CArray<const int32_t> seeds, CArray<const double> seed_values,
                    CArray<const int32_t> seed_labels, CArray<const int32_t> targets, CArray<double> distance,
                    std::optional<CArray<int32_t>> labels, CArray<uint8_t> state, double max_distance, bool factoring,
                    double factor_offset, bool bounded, bool iterative, double tol, int64_t max_sweeps,
                    std::optional<CArray<const double>> sweep_keys, geodesia::Progress* progress) {
    const auto nv = static_cast<size_t>(geo.topo.nv);
    require(distance.ndim() == 1 && distance.shape(0) == nv, "distance must have one value per vertex");
    require(state.ndim() == 1 && state.shape(0) == nv, "state must have one value per vertex");
    if (labels) require(labels->ndim() == 1 && labels->shape(0) == nv, "labels must have one value per vertex");
    require(seeds.ndim() == 1 && seeds.shape(0) >= 1, "seeds must be a non-empty vertex index array");
    require(seed_values.ndim() == 1 && seed_values.shape(0) == seeds.shape(0), "seed_values must have one value per seed");
    require(seed_labels.ndim() == 1 && seed_labels.shape(0) == seeds.shape(0), "seed_labels must have one value per seed");
    for (size_t s = 0; s < seeds.shape(0); ++s)
        require(seeds.data()[s] >= 0 && static_cast<size_t>(seeds.data()[s]) < nv, "seeds index out of range");
    require(targets.ndim() == 1, "targets must be a flat vertex index array");
    for (size_t s = 0; s < targets.shape(0); ++s)
        require(targets.data()[s] >= 0 && static_cast<size_t>(targets.data()[s]) < nv, "targets index out of range");
    require(max_sweeps > 0, "max_sweeps must be > 0");
    if (sweep_keys) require(sweep_keys->ndim() == 2 && sweep_keys->shape(0) == nv && sweep_keys->shape(1) == 8,
                         "sweep_keys must have shape (n, 8)");
    geodesia::MeshOptions opt;
    opt.max_distance = max_distance;
    opt.factoring = factoring;
    opt.bounded = bounded;
    opt.iterative = iterative;
    opt.tol = tol;
    opt.max_sweeps = max_sweeps;
    opt.sweep_keys = sweep_keys ? sweep_keys->data() : nullptr;
    const geodesia::MarchInfo info = geodesia::bind::released(progress, [&](geodesia::Progress* prog) {
        opt.progress = prog;
        geodesia::MeshSolver solver(geo, distance.data(), labels ? labels->data() : nullptr, state.data(), opt);
        return solver.run(seeds.data(), seed_values.data(), seed_labels.data(), static_cast<int64_t>(seeds.shape(0)),
                          targets.data(), static_cast<int64_t>(targets.shape(0)), factor_offset);
    });
    return geodesia::bind::info_dict(info);
}

}  // namespace

void bind_mesh(nb::module_& m) {
    nb::class_<geodesia::MeshTopology>(m, "MeshTopology", "Corner and edge adjacency of a triangle mesh")
        .def_ro("n_vertices", &geodesia::MeshTopology::nv)
        .def_ro("n_faces", &geodesia::MeshTopology::nf)
        .def_prop_ro("nbytes", &geodesia::MeshTopology::bytes, "memory held, in bytes")
        .def("check", [](const geodesia::MeshTopology& t) {
            geodesia::MeshTopology::Report r;
            {
                nb::gil_scoped_release release;
                r = t.check();
            }
            auto* dup = new uint8_t[r.duplicate.size()];
            std::copy(r.duplicate.begin(), r.duplicate.end(), dup);
            nb::capsule owner(dup, [](void* p) noexcept { delete[] static_cast<uint8_t*>(p); });
            size_t shape[1] = {r.duplicate.size()};
            nb::dict d;
            d["bad_edges"] = r.bad_edges;
            d["bad_edge"] = nb::make_tuple(r.bad_edge[0], r.bad_edge[1]);
            d["bad_edge_face"] = r.first_bad_edge_face;
            d["duplicates"] = r.duplicates;
            d["duplicate"] = nb::ndarray<nb::numpy, uint8_t>(dup, 1, shape, owner);
            d["bad_vertices"] = r.bad_vertices;
            d["bad_vertex"] = r.first_bad_vertex;
            d["fans"] = r.fans;
            return d;
        }, "manifold checks: edges in > 2 faces, duplicate faces, vertices in several fans")
        .def_prop_ro("opposite", [](const geodesia::MeshTopology& t) {
            auto* buf = new int32_t[t.opp.size()];
            std::copy(t.opp.begin(), t.opp.end(), buf);
            nb::capsule owner(buf, [](void* p) noexcept { delete[] static_cast<int32_t*>(p); });
            size_t shape[2] = {static_cast<size_t>(t.nf), 3};
            return nb::ndarray<nb::numpy, int32_t>(buf, 2, shape, owner);
        }, nb::rv_policy::automatic, "corner across the edge opposite each corner (3 f + k), -1 on boundary and non-manifold edges");
    nb::class_<geodesia::MeshGeometry>(m, "MeshGeometry", "Edge lengths of a metric on a mesh, and its obtuse-corner splits")
        .def_prop_ro("nbytes", &geodesia::MeshGeometry::bytes, "memory held, in bytes")
        .def_ro("n_obtuse", &geodesia::MeshGeometry::n_obtuse, "obtuse corners")
        .def("splits", [](const geodesia::MeshGeometry& g) {
            // (corner, split vertex, |xd|^2, <xa, xd>, <xb, xd>) of every split obtuse corner
            const size_t k = g.splits.size();
            auto* corner = new int32_t[k];
            auto* vert = new int32_t[k];
            auto* gram = new double[3 * k];
            for (size_t c = 0; c < g.split.size(); ++c) {
                const int32_t sp = g.split[c];
                if (sp < 0) continue;
                corner[sp] = static_cast<int32_t>(c);
                vert[sp] = g.splits[sp].d;
                gram[3 * sp] = g.splits[sp].gdd;
                gram[3 * sp + 1] = g.splits[sp].gad;
                gram[3 * sp + 2] = g.splits[sp].gbd;
            }
            auto own_i = [](int32_t* p) { return nb::capsule(p, [](void* q) noexcept { delete[] static_cast<int32_t*>(q); }); };
            nb::capsule own_g(gram, [](void* q) noexcept { delete[] static_cast<double*>(q); });
            size_t s1[1] = {k}, s2[2] = {k, 3};
            return nb::make_tuple(nb::ndarray<nb::numpy, int32_t>(corner, 1, s1, own_i(corner)),
                                  nb::ndarray<nb::numpy, int32_t>(vert, 1, s1, own_i(vert)),
                                  nb::ndarray<nb::numpy, double>(gram, 2, s2, own_g));
        }, "split obtuse corners: (corner, split vertex, Gram entries |xd|^2, <xa, xd>, <xb, xd>)")
        .def_ro("n_unsplit", &geodesia::MeshGeometry::n_unsplit, "obtuse corners left to edge updates (no split vertex)");
    m.def("mesh_topology", &build_topology, "faces"_a, "n_vertices"_a, nb::rv_policy::take_ownership,
          "Adjacency of a triangle mesh (faces: (m, 3) int32).");
    m.def("mesh_geometry", &build_geometry, "topology"_a, "lengths"_a, "unfolding"_a, nb::rv_policy::take_ownership,
          nb::keep_alive<0, 1>(), "Metric edge lengths (m, 3) and the unfolding splits of obtuse corners.");
    m.def("march_mesh", &march_mesh, nb::kw_only(), "geometry"_a, "seeds"_a, "seed_values"_a, "seed_labels"_a,
          "targets"_a, "distance"_a.noconvert(), "labels"_a.noconvert().none(), "state"_a.noconvert(),
          "max_distance"_a, "factoring"_a, "factor_offset"_a, "bounded"_a, "iterative"_a, "tol"_a, "max_sweeps"_a,
          "sweep_keys"_a.none(), "progress"_a.none() = nb::none(),
          "Eikonal solve on a triangle mesh, in place on distance/labels/state (no conversion: float64, int32, "
          "uint8); see geodesia.march. Returns the info dict.");
}
