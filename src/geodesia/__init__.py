"""geodesia: geodesic image, volume and surface segmentation.

The public surface is small: :func:`march` solves the eikonal equation on a grid or a
triangle mesh and returns a front; :func:`minimal_path` traces geodesics through points and
returns a :class:`Path`; metrics live in :mod:`geodesia.metrics`, file formats in
:mod:`geodesia.io`, geodesic sampling and remeshing in :mod:`geodesia.sampling`.
"""

from importlib.metadata import PackageNotFoundError, version

from . import io, metrics
from .domains import Grid, TriMesh
from .eikonal import march
from .flow import geodesic_flow
from .front import Front, State
from .mesh_march import MeshFront, MeshMetric
from .mesh_paths import MeshPath
from .metrics import IsotropicMetric, RiemannianMetric
from .paths import Path, backtrack, minimal_path
from .sampling import (
    Sampling,
    farthest_point_sampling,
    geodesic_delaunay,
    geodesic_lloyd,
    geodesic_remesh,
    hausdorff_distance,
)

try:
    __version__ = version("geodesia")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0+unknown"

__all__ = [
    "Front",
    "Grid",
    "IsotropicMetric",
    "MeshFront",
    "MeshMetric",
    "MeshPath",
    "Path",
    "RiemannianMetric",
    "Sampling",
    "State",
    "TriMesh",
    "__version__",
    "backtrack",
    "farthest_point_sampling",
    "geodesic_delaunay",
    "geodesic_flow",
    "geodesic_lloyd",
    "geodesic_remesh",
    "hausdorff_distance",
    "io",
    "march",
    "metrics",
    "minimal_path",
]
