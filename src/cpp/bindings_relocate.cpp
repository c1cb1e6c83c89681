// nanobind binding of the vertex relocation kernel (relocate.hpp) of
// geodesia.meshing.relocate.move_gains: shapes, indices and values checked here; the vertices
// are scored in blocks on all cores with the GIL released (Ctrl-C stops it between blocks).
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/pair.h>

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "bindings_common.hpp"
#include "relocate.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using geodesia::bind::CArray;
using geodesia::bind::require;
using geodesia::bind::to_numpy;
template <class T>
using Out = nb::ndarray<nb::numpy, T>;

std::pair<Out<int64_t>, Out<double>> move_gains(CArray<const double> points, CArray<const int64_t> faces,
                                                CArray<const double> values, CArray<const double> image,
                                                CArray<const int64_t> moves, int threads) {
    require(points.ndim() == 2 && points.shape(1) == 2, "points must be an (n, 2) array");
    require(faces.ndim() == 2 && faces.shape(1) == 3, "faces must be an (m, 3) array");
    require(image.ndim() == 2 && image.shape(0) >= 1 && image.shape(1) >= 1, "image must be a non-empty 2-D array");
    require(moves.ndim() == 2 && moves.shape(1) == 2 && moves.shape(0) >= 1, "moves must be a (k, 2) array, k >= 1");
    require(threads >= 0, "threads must be >= 0 (0: all cores)");
    const int64_t n = int64_t(points.shape(0)), m = int64_t(faces.shape(0)), k = int64_t(moves.shape(0));
    const int64_t h = int64_t(image.shape(0)), w = int64_t(image.shape(1));
    require(values.ndim() == 1 && int64_t(values.shape(0)) == n, "values must have one entry per point");
    bool ok = true;
    for (int64_t i = 0; i < n; ++i) {
        const double r = points.data()[2 * i], c = points.data()[2 * i + 1];
        ok &= r == std::floor(r) && c == std::floor(c) && r >= 0 && c >= 0 && r <= double(h - 1) && c <= double(w - 1);
    }
    require(ok, "points must be grid points (integer row, col) inside the image");
    for (int64_t i = 0; i < n; ++i) ok &= std::isfinite(values.data()[i]);
    require(ok, "values must be finite");
    for (int64_t i = 0; i < h * w; ++i) ok &= std::isfinite(image.data()[i]);
    require(ok, "image must be finite");
    for (int64_t i = 0; i < 3 * m; ++i) ok &= faces.data()[i] >= 0 && faces.data()[i] < n;
    require(ok, "faces must index the points");
    for (int64_t i = 0; i < 2 * k; ++i) ok &= std::abs(moves.data()[i]) <= (int64_t(1) << 30);
    require(ok && moves.data()[0] == 0 && moves.data()[1] == 0, "moves must start with (0, 0) and stay below 2**30");
    std::vector<int64_t> best(static_cast<size_t>(n));
    std::vector<double> gain(static_cast<size_t>(n));
    const geodesia::meshing::MoveInput in{points.data(), n, faces.data(), m, values.data(), image.data(),
                                          h, w, moves.data(), k};
    const unsigned nt = threads == 0 ? 1024u : unsigned(threads);
    geodesia::bind::released(nullptr, [&](geodesia::Progress* prog) {
        const geodesia::meshing::Stars stars(in);
        constexpr int64_t per = 64;  // vertices per block
        geodesia::for_blocks_cancellable((n + per - 1) / per, nt, prog, [&](int64_t blk) {
            geodesia::meshing::best_moves(in, stars, blk * per, std::min(n, (blk + 1) * per), best.data(), gain.data());
        });
        return 0;
    });
    return {to_numpy(std::move(best), size_t(n)), to_numpy(std::move(gain), size_t(n))};
}

}  // namespace

void bind_relocate(nb::module_& m) {
    m.def("move_gains", &move_gains, nb::kw_only(), "points"_a, "faces"_a, "values"_a, "image"_a, "moves"_a,
          "threads"_a = 0,
          "For each vertex of a counter-clockwise planar mesh, its best move (index into moves, 0: stay) and "
          "how much it lowers the squared P1 error on its star, its value refitted; see "
          "geodesia.meshing.relocate.move_gains.");
}
