// nanobind bindings of the scanline rasteriser (raster.hpp) behind geodesia.meshing.raster:
// every argument checked here (shapes, dtypes, index ranges, finite vertices), the scans
// run with the GIL released.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bindings_coder.hpp"
#include "bindings_common.hpp"
#include "flips.hpp"
#include "raster.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using geodesia::bind::CArray;
using geodesia::bind::require;
using geodesia::bind::to_numpy;

// The points (n, 2), finite, and faces (m, 3) indexing them, on an h x w grid.
geodesia::RasterGrid raster_grid(const CArray<const double>& points, const CArray<const int64_t>& faces, int64_t h,
                                 int64_t w) {
    require(points.ndim() == 2 && points.shape(1) == 2, "points must have shape (n, 2)");
    require(faces.ndim() == 2 && faces.shape(1) == 3, "faces must have shape (m, 3)");
    require(h >= 1 && w >= 1 && h < (int64_t(1) << 31) && w < (int64_t(1) << 31), "shape must be two sizes in [1, 2^31)");
    const size_t n = points.shape(0);
    bool finite = true, inside = true;  // (one require each: a message is a std::string)
    for (size_t i = 0; i < 2 * n; ++i) finite &= std::isfinite(points.data()[i]);
    for (size_t i = 0; i < 3 * faces.shape(0); ++i) inside &= faces.data()[i] >= 0 && static_cast<size_t>(faces.data()[i]) < n;
    require(finite, "points must be finite");
    require(inside, "faces index out of range");
    return geodesia::RasterGrid{points.data(), faces.data(), h, w};
}

// (pixels, triangles, barycentric (k, 3)) of every pixel of every triangle, in order.
nb::tuple scan_pixels(CArray<const double> points, CArray<const int64_t> faces, int64_t h, int64_t w) {
    const geodesia::RasterGrid g = raster_grid(points, faces, h, w);
    std::vector<int64_t> pix, tri;
    std::vector<double> bary;
    {
        nb::gil_scoped_release release;
        geodesia::scan_pixels(g, static_cast<int64_t>(faces.shape(0)), pix, tri, bary);
    }
    const size_t k = pix.size();
    return nb::make_tuple(to_numpy(std::move(pix), k, 0), to_numpy(std::move(tri), k, 0),
                          to_numpy(std::move(bary), k, 3));
}

// (pixels, their triangle, barycentric (k, 3)): each covered pixel once, by flat index,
// held by the last triangle (by index) that holds it.
nb::tuple rasterize(CArray<const double> points, CArray<const int64_t> faces, int64_t h, int64_t w) {
    const geodesia::RasterGrid g = raster_grid(points, faces, h, w);
    std::vector<int64_t> owner(static_cast<size_t>(h * w)), pix, tri;
    std::vector<double> bary;
    {
        nb::gil_scoped_release release;
        geodesia::pixel_owners(g, static_cast<int64_t>(faces.shape(0)), owner.data());
        const size_t k = static_cast<size_t>(std::count_if(owner.begin(), owner.end(), [](int64_t t) { return t >= 0; }));
        pix.resize(k), tri.resize(k), bary.resize(3 * k);
        size_t q = 0;
        for (int64_t i = 0; i < h * w; ++i) {
            const int64_t t = owner[i];
            if (t < 0) continue;
            pix[q] = i, tri[q] = t;
            const double* a[3];
            geodesia::corners(g, t, a);
            geodesia::barycentric(a[0], a[1], a[2], static_cast<double>(i / w), static_cast<double>(i % w), &bary[3 * q]);
            ++q;
        }
    }
    const size_t k = pix.size();
    return nb::make_tuple(to_numpy(std::move(pix), k, 0), to_numpy(std::move(tri), k, 0),
                          to_numpy(std::move(bary), k, 3));
}

// The squared error of the P1 function of values against image (h, w) per triangle, into err.
void triangle_errors(CArray<const double> points, CArray<const int64_t> faces, CArray<const double> values,
                     CArray<const double> image, CArray<double> err) {
    require(image.ndim() == 2, "image must be 2-D");
    const geodesia::RasterGrid g = raster_grid(points, faces, static_cast<int64_t>(image.shape(0)),
                                               static_cast<int64_t>(image.shape(1)));
    require(values.ndim() == 1 && values.shape(0) == points.shape(0), "values must have one value per point");
    require(err.ndim() == 1 && err.shape(0) == faces.shape(0), "err must have one value per face");
    nb::gil_scoped_release release;
    geodesia::triangle_errors(g, static_cast<int64_t>(faces.shape(0)), values.data(), image.data(), err.data());
}

// A raster's pixels (k,), their triangles (k,) and weights (k, 3), checked against faces
// (m, 3) indexing nv vertices on a grid of size pixels.
void check_raster(const CArray<const int64_t>& pixel, const CArray<const int64_t>& face, const CArray<const double>& weights,
                  const CArray<const int64_t>& faces, int64_t nv, size_t size) {
    require(pixel.ndim() == 1 && face.ndim() == 1 && face.shape(0) == pixel.shape(0), "pixel and face must be (k,)");
    require(weights.ndim() == 2 && weights.shape(0) == pixel.shape(0) && weights.shape(1) == 3, "weights must be (k, 3)");
    require(faces.ndim() == 2 && faces.shape(1) == 3, "faces must have shape (m, 3)");
    require(nv >= 0 && nv < (int64_t(1) << 31), "n_vertices must be in [0, 2^31)");
    bool ok = true;  // (one require each: a message is a std::string)
    for (size_t i = 0; i < 3 * faces.shape(0); ++i) ok &= faces.data()[i] >= 0 && faces.data()[i] < nv;
    require(ok, "faces index out of range");
    const int64_t m = static_cast<int64_t>(faces.shape(0));
    bool pix_ok = true, face_ok = true;
    for (size_t q = 0; q < pixel.shape(0); ++q) {
        pix_ok &= pixel.data()[q] >= 0 && static_cast<size_t>(pixel.data()[q]) < size;
        face_ok &= face.data()[q] >= 0 && face.data()[q] < m;
    }
    require(pix_ok, "pixel index out of range");
    require(face_ok, "face index out of range");
}

// (indptr, indices, data, rhs): A^T A (CSR) and A^T f of the P1 fit on a raster.
nb::tuple normal_equations(CArray<const int64_t> pixel, CArray<const int64_t> face, CArray<const double> weights,
                           CArray<const int64_t> faces, int64_t n_vertices, CArray<const double> image) {
    check_raster(pixel, face, weights, faces, n_vertices, image.size());
    geodesia::NormalEquations ne;
    {
        nb::gil_scoped_release release;
        ne = geodesia::p1_normal_equations(pixel.data(), face.data(), weights.data(), static_cast<int64_t>(pixel.shape(0)),
                                           faces.data(), static_cast<int64_t>(faces.shape(0)), n_vertices, image.data());
    }
    const size_t nnz = ne.data.size(), rows = ne.indptr.size(), nv = ne.rhs.size();
    return nb::make_tuple(to_numpy(std::move(ne.indptr), rows, 0), to_numpy(std::move(ne.indices), nnz, 0),
                          to_numpy(std::move(ne.data), nnz, 0), to_numpy(std::move(ne.rhs), nv, 0));
}

// The P1 values at a raster's pixels, into out (k,).
void render(CArray<const int64_t> pixel, CArray<const int64_t> face, CArray<const double> weights,
            CArray<const int64_t> faces, CArray<const double> values, CArray<double> out) {
    require(values.ndim() == 1, "values must be (n_vertices,)");
    require(out.ndim() == 1 && out.shape(0) == pixel.shape(0), "out must have one value per pixel");
    check_raster(pixel, face, weights, faces, static_cast<int64_t>(values.shape(0)), size_t(-1));
    nb::gil_scoped_release release;
    geodesia::p1_render(face.data(), weights.data(), static_cast<int64_t>(pixel.shape(0)), faces.data(), values.data(),
                        out.data());
}

// Rounds of TV (image: none) or L2 flips of counter-clockwise faces; returns the new faces.
nb::ndarray<nb::numpy, int64_t> flips(CArray<const double> points, CArray<const int64_t> faces, CArray<const double> values,
                                      std::optional<CArray<const double>> image, int max_rounds, double tol) {
    int64_t h = 1, w = 1;
    if (image) {
        require(image->ndim() == 2 && image->shape(0) >= 1 && image->shape(1) >= 1, "image must be 2-D");
        h = static_cast<int64_t>(image->shape(0)), w = static_cast<int64_t>(image->shape(1));
    }
    const geodesia::RasterGrid g = raster_grid(points, faces, h, w);
    require(values.ndim() == 1 && values.shape(0) == points.shape(0), "values must have one value per point");
    require(max_rounds >= 0, "max_rounds must be >= 0");
    require(!std::isnan(tol), "tol must be a number");
    const int64_t m = static_cast<int64_t>(faces.shape(0)), nv = static_cast<int64_t>(points.shape(0));
    std::vector<int64_t> f(faces.data(), faces.data() + 3 * m);
    {
        nb::gil_scoped_release release;
        if (image) geodesia::l2_flips(g.points, nv, f.data(), m, values.data(), image->data(), h, w, max_rounds, tol);
        else geodesia::tv_flips(g.points, nv, f.data(), m, values.data(), max_rounds, tol);
    }
    return to_numpy(std::move(f), static_cast<size_t>(m), 3);
}

}  // namespace

void bind_raster(nb::module_& m) {
    m.def("raster_scan", &scan_pixels, "points"_a, "faces"_a, "h"_a, "w"_a,
          "Every (pixel, triangle) pair with the pixel in the closed triangle, with barycentric coordinates.");
    m.def("raster_cover", &rasterize, "points"_a, "faces"_a, "h"_a, "w"_a,
          "Each covered pixel once (held by the last triangle that holds it), its triangle and barycentric coordinates.");
    m.def("raster_normal_equations", &normal_equations, "pixel"_a, "face"_a, "weights"_a, "faces"_a, "n_vertices"_a,
          "image"_a, "The normal equations of the P1 fit on a raster: (indptr, indices, data) of A^T A (CSR), A^T f.");
    m.def("raster_render", &render, "pixel"_a, "face"_a, "weights"_a, "faces"_a, "values"_a, "out"_a.noconvert(),
          "The P1 values of a raster's pixels (in place).");
    m.def("mesh_flips", &flips, "points"_a, "faces"_a, "values"_a, "image"_a.none(), "max_rounds"_a, "tol"_a,
          "Rounds of edge flips lowering the total variation (image None) or the L2 error of the P1 function.");
    m.def("raster_errors", &triangle_errors, "points"_a, "faces"_a, "values"_a, "image"_a, "err"_a.noconvert(),
          "The squared error of the P1 function per triangle (in place).");
}
