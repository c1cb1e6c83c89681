"""Surfaces: Laplacians, parameterization, deformation, barycentric coordinates and warping
on triangle meshes (Peyre's course "Parameterization and flattening").

Layered bottom up: ``operators`` (weights, Laplacians, areas) and ``factor`` (sparse
solvers held once, solved many) < ``intrinsic`` (intrinsic Delaunay Laplacian),
``smoothing``, ``boundary`` < ``measures`` (distortion) < ``mips`` (the flip-free descent) <
``parameterization`` <
``texture``; ``coordinates`` (mean value, harmonic) < ``warp``; ``deform`` (Laplacian,
detail-preserving, ARAP); ``isometric`` (geodesic distances embedded by
:mod:`geodesia.embedding`) < ``flattening`` (geodesic flattening), ``canonical`` (bending
invariants). Names load on first use.
"""

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from .boundary import disk_boundary, map_to_circle, map_to_square
    from .canonical import CanonicalForm, align_forms, canonical_form, form_distance, form_distances, surface_samples
    from .coordinates import HarmonicCoordinates, harmonic_coordinates, mean_value_coordinates, mean_value_coordinates_3d
    from .deform import Deformation, LaplacianDeformer
    from .factor import DirichletSolver, SparseSolver, solve_dirichlet
    from .flattening import Flattening, flatten
    from .intrinsic import IntrinsicTriangulation, intrinsic_delaunay, intrinsic_delaunay_laplacian
    from .isometric import geodesic_embedding
    from .measures import Distortion, distortion
    from .operators import adjacency_weights, averaging_operator, dirichlet_energy, laplacian, mass_matrix, vertex_areas
    from .parameterization import Parameterization, parameterize
    from .smoothing import smooth_function, smooth_mesh
    from .texture import checkerboard, geometry_image
    from .warp import warp_image, warp_mesh, warp_points

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "CanonicalForm": "canonical",
        "Deformation": "deform",
        "DirichletSolver": "factor",
        "Distortion": "measures",
        "Flattening": "flattening",
        "HarmonicCoordinates": "coordinates",
        "IntrinsicTriangulation": "intrinsic",
        "LaplacianDeformer": "deform",
        "Parameterization": "parameterization",
        "SparseSolver": "factor",
        "adjacency_weights": "operators",
        "align_forms": "canonical",
        "averaging_operator": "operators",
        "canonical_form": "canonical",
        "checkerboard": "texture",
        "dirichlet_energy": "operators",
        "disk_boundary": "boundary",
        "distortion": "measures",
        "flatten": "flattening",
        "form_distance": "canonical",
        "form_distances": "canonical",
        "geodesic_embedding": "isometric",
        "geometry_image": "texture",
        "harmonic_coordinates": "coordinates",
        "intrinsic_delaunay": "intrinsic",
        "intrinsic_delaunay_laplacian": "intrinsic",
        "laplacian": "operators",
        "map_to_circle": "boundary",
        "map_to_square": "boundary",
        "mass_matrix": "operators",
        "mean_value_coordinates": "coordinates",
        "mean_value_coordinates_3d": "coordinates",
        "parameterize": "parameterization",
        "smooth_function": "smoothing",
        "smooth_mesh": "smoothing",
        "solve_dirichlet": "factor",
        "surface_samples": "canonical",
        "vertex_areas": "operators",
        "warp_image": "warp",
        "warp_mesh": "warp",
        "warp_points": "warp",
    },
)
