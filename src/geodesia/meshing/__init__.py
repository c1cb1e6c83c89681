"""Geodesic meshing of images and surfaces: sizing fields, anisotropic farthest-point meshes, P1 and P0
approximation, and an image codec on the meshes, measured against JPEG2000.

Layered bottom up: ``metrics`` (sizing fields), ``raster`` (rasterisation, L2 fits),
``rangecoder``, ``cartoon`` < ``flips`` (data-dependent triangulations), ``relocate``
(vertex relocation), ``imagemesh`` (:class:`ImageMesh`), ``streams`` (the codec's symbol
streams) < ``triangulate``
(:func:`mesh_image`), ``domain`` (:func:`mesh_domain`: shapes), ``surface``
(:func:`remesh_surface`: curvature-adapted surfaces) < ``codec`` (:func:`compress`, :func:`decompress`) < ``compare``
(:func:`compare_jpeg2000`). Names load on first use.
"""

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from .cartoon import cartoon_image
    from .codec import compress, decompress
    from .compare import RateDistortion, compare_jpeg2000, jpeg2000_roundtrip, ssim
    from .domain import DomainMesh, mesh_domain, triangle_quality, triangle_reference
    from .flips import l2_flips, tv_flips
    from .imagemesh import ImageMesh, psnr
    from .metrics import blend_metrics, edge_metric, gradation, hessian_metric, image_metric, metric_complexity, scale_to_budget
    from .raster import fit_p0, fit_p1, rasterize, render_p1
    from .relocate import relocate_vertices
    from .surface import curvature_metric, curvature_tensors, remesh_surface
    from .triangulate import image_samples, mesh_image

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "DomainMesh": "domain",
        "ImageMesh": "imagemesh",
        "RateDistortion": "compare",
        "blend_metrics": "metrics",
        "cartoon_image": "cartoon",
        "compare_jpeg2000": "compare",
        "compress": "codec",
        "curvature_metric": "surface",
        "curvature_tensors": "surface",
        "decompress": "codec",
        "edge_metric": "metrics",
        "fit_p0": "raster",
        "fit_p1": "raster",
        "gradation": "metrics",
        "hessian_metric": "metrics",
        "image_metric": "metrics",
        "image_samples": "triangulate",
        "jpeg2000_roundtrip": "compare",
        "l2_flips": "flips",
        "mesh_domain": "domain",
        "mesh_image": "triangulate",
        "metric_complexity": "metrics",
        "psnr": "imagemesh",
        "rasterize": "raster",
        "relocate_vertices": "relocate",
        "remesh_surface": "surface",
        "render_p1": "raster",
        "scale_to_budget": "metrics",
        "ssim": "compare",
        "triangle_quality": "domain",
        "triangle_reference": "domain",
        "tv_flips": "flips",
    },
)
