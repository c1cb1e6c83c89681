"""geodesia: geodesic image and volume segmentation.

The public surface is small: :func:`march` solves the eikonal equation on a grid and
returns a :class:`Front`; metrics live in :mod:`geodesia.metrics`.
"""

from importlib.metadata import PackageNotFoundError, version

from . import metrics
from .domains import Grid, TriMesh
from .eikonal import march
from .flow import geodesic_flow
from .front import Front, State
from .mesh_march import MeshFront, MeshMetric
from .mesh_paths import MeshPath
from .metrics import IsotropicMetric, RiemannianMetric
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
    "Front", "Grid", "IsotropicMetric", "MeshFront", "MeshMetric", "MeshPath", "RiemannianMetric", "Sampling", "State",
    "TriMesh", "__version__", "farthest_point_sampling", "geodesic_delaunay", "geodesic_flow", "geodesic_lloyd", "geodesic_remesh",
    "hausdorff_distance", "march", "metrics",
]
