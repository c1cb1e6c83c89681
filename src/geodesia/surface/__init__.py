"""Surfaces: Laplacians, parameterization, deformation, barycentric coordinates and warping
on triangle meshes (Peyre's course "Parameterization and flattening").

Layered bottom up: ``operators`` (weights, Laplacians, areas) and ``factor`` (sparse
solvers held once, solved many) < ``intrinsic`` (intrinsic Delaunay Laplacian),
``smoothing``, ``boundary`` < ``measures`` (distortion) < ``mips`` (the flip-free descent) <
``parameterization`` <
``texture``; ``coordinates`` (mean value, harmonic) < ``warp``; ``deform`` (Laplacian,
detail-preserving, ARAP). Names load on first use.
"""

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from .boundary import disk_boundary, map_to_circle, map_to_square
    from .coordinates import HarmonicCoordinates, harmonic_coordinates, mean_value_coordinates, mean_value_coordinates_3d
    from .deform import Deformation, LaplacianDeformer
    from .factor import DirichletSolver, SparseSolver, solve_dirichlet
    from .intrinsic import IntrinsicTriangulation, intrinsic_delaunay, intrinsic_delaunay_laplacian
    from .measures import Distortion, distortion
    from .operators import adjacency_weights, averaging_operator, dirichlet_energy, laplacian, mass_matrix, vertex_areas
    from .parameterization import Parameterization, parameterize
    from .smoothing import smooth_function, smooth_mesh
    from .texture import checkerboard, geometry_image
    from .warp import warp_image, warp_mesh, warp_points

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "Deformation": "deform",
        "DirichletSolver": "factor",
        "Distortion": "measures",
        "HarmonicCoordinates": "coordinates",
        "IntrinsicTriangulation": "intrinsic",
        "LaplacianDeformer": "deform",
        "Parameterization": "parameterization",
        "SparseSolver": "factor",
        "adjacency_weights": "operators",
        "averaging_operator": "operators",
        "checkerboard": "texture",
        "dirichlet_energy": "operators",
        "disk_boundary": "boundary",
        "distortion": "measures",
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
        "vertex_areas": "operators",
        "warp_image": "warp",
        "warp_mesh": "warp",
        "warp_points": "warp",
    },
)
