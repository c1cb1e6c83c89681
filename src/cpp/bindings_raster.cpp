// nanobind bindings of the scanline rasteriser (raster.hpp) behind geodesia.meshing.raster:
// every argument checked here (shapes, dtypes, index ranges, finite vertices), the scans
// run with the GIL released.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "bindings_common.hpp"
#include "raster.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using geodesia::bind::CArray;
using geodesia::bind::require;

// The points (n, 2), finite, and faces (m, 3) indexing them, on an h x w grid.
geodesia::RasterGrid raster_grid(const CArray<const double>& points, const CArray<const int64_t>& faces, int64_t h,
                                 int64_t w) {
    require(points.ndim() == 2 && points.shape(1) == 2, "points must have shape (n, 2)");
    require(faces.ndim() == 2 && faces.shape(1) == 3, "faces must have shape (m, 3)");
    require(h >= 1 && w >= 1 && h < (int64_t(1) << 31) && w < (int64_t(1) << 31), "shape must be two sizes in [1, 2^31)");
    const size_t n = points.shape(0);
    for (size_t i = 0; i < 2 * n; ++i) require(std::isfinite(points.data()[i]), "points must be finite");
    for (size_t i = 0; i < 3 * faces.shape(0); ++i)
        require(faces.data()[i] >= 0 && static_cast<size_t>(faces.data()[i]) < n, "faces index out of range");
    return geodesia::RasterGrid{points.data(), faces.data(), h, w};
}

template <class T>
nb::ndarray<nb::numpy, T> to_numpy(std::vector<T>&& v, size_t rows, size_t cols) {
    auto* own = new std::vector<T>(std::move(v));
    nb::capsule owner(own, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    const size_t shape[2] = {rows, cols};
    return nb::ndarray<nb::numpy, T>(own->data(), cols ? 2 : 1, shape, owner);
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
        for (int64_t i = 0; i < h * w; ++i) {
            const int64_t t = owner[i];
            if (t < 0) continue;
            pix.push_back(i), tri.push_back(t);
            const double* a[3];
            geodesia::corners(g, t, a);
            double b[3];
            geodesia::barycentric(a[0], a[1], a[2], static_cast<double>(i / w), static_cast<double>(i % w), b);
            bary.insert(bary.end(), b, b + 3);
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

}  // namespace

void bind_raster(nb::module_& m) {
    m.def("raster_scan", &scan_pixels, "points"_a, "faces"_a, "h"_a, "w"_a,
          "Every (pixel, triangle) pair with the pixel in the closed triangle, with barycentric coordinates.");
    m.def("raster_cover", &rasterize, "points"_a, "faces"_a, "h"_a, "w"_a,
          "Each covered pixel once (held by the last triangle that holds it), its triangle and barycentric coordinates.");
    m.def("raster_errors", &triangle_errors, "points"_a, "faces"_a, "values"_a, "image"_a, "err"_a.noconvert(),
          "The squared error of the P1 function per triangle (in place).");
}
