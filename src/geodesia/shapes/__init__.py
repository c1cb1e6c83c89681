"""Shape recognition with geodesic statistics (Peyre's course, "Shape recognition with
geodesic statistics"): inside a 2-D shape, the distribution of geodesic distances from each
point is invariant to bending; histograms of these statistics describe the shape and
retrieval compares them.

Layered bottom up: ``masks`` (checked masks, scale normalisation, the traced contour) <
``texture`` (a weighted metric from a textured shape's image) < ``geodesics`` (fast
marching from contour samples inside the mask, per-pixel statistics) < ``compare`` (L1,
chi-square, 1-D Wasserstein) < ``descriptors`` (contour histograms, distributions) <
``matching`` (the contour matching: DP or cyclic alignment) < ``retrieval`` (combined distance, distance matrices on all cores, bull's-eye, top-k,
precision/recall) and ``rerank`` (kNN-graph diffusion), ``plots``; ``meshes`` (the same
statistics on triangle meshes). Names load on first use.
"""

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from .compare import chi_square, l1, wasserstein_1d, wasserstein_histograms
    from .descriptors import (
        HISTOGRAM_RANGES,
        QUANTILE_LEVELS,
        ShapeDescriptor,
        angle_histograms,
        contour_histograms,
        describe,
        source_histograms,
    )
    from .geodesics import ShapeGeodesics, point_statistics, shape_geodesics
    from .masks import NormalizedShape, as_shape_mask, boundary_samples, largest_piece, normalize_mask, trace_boundary
    from .matching import MATCHINGS, contour_distances
    from .meshes import MeshDescriptor, describe_mesh, mesh_descriptor_distance
    from .plots import plot_precision_recall
    from .rerank import rerank
    from .retrieval import (
        DescriptorWeights,
        bullseye_score,
        descriptor_distances,
        distance_matrix,
        precision_recall,
        top_k_counts,
    )
    from .texture import texture_cost

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "DescriptorWeights": "retrieval",
        "HISTOGRAM_RANGES": "descriptors",
        "MATCHINGS": "matching",
        "MeshDescriptor": "meshes",
        "NormalizedShape": "masks",
        "QUANTILE_LEVELS": "descriptors",
        "ShapeDescriptor": "descriptors",
        "ShapeGeodesics": "geodesics",
        "angle_histograms": "descriptors",
        "as_shape_mask": "masks",
        "boundary_samples": "masks",
        "bullseye_score": "retrieval",
        "chi_square": "compare",
        "contour_distances": "matching",
        "contour_histograms": "descriptors",
        "describe": "descriptors",
        "describe_mesh": "meshes",
        "descriptor_distances": "retrieval",
        "distance_matrix": "retrieval",
        "l1": "compare",
        "largest_piece": "masks",
        "mesh_descriptor_distance": "meshes",
        "normalize_mask": "masks",
        "plot_precision_recall": "plots",
        "point_statistics": "geodesics",
        "precision_recall": "retrieval",
        "rerank": "rerank",
        "shape_geodesics": "geodesics",
        "source_histograms": "descriptors",
        "texture_cost": "texture",
        "top_k_counts": "retrieval",
        "trace_boundary": "masks",
        "wasserstein_1d": "compare",
        "wasserstein_histograms": "compare",
    },
)
