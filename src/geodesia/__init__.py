"""geodesia: geodesic image, volume and surface segmentation.

The public surface is small: :func:`march` solves the eikonal equation on a grid or a
triangle mesh and returns a front; :func:`minimal_path` traces geodesics through points and
returns a :class:`Path`; metrics are built in :mod:`geodesia.metrics`, file formats live in
:mod:`geodesia.io`, geodesic sampling and remeshing in :mod:`geodesia.sampling`,
Laplacians, parameterization, deformation and geodesic flattening of triangle meshes in
:mod:`geodesia.surface`, MDS, SMACOF, Isomap and eigenmaps in :mod:`geodesia.embedding`. The
subpackages by domain are :mod:`geodesia.grid` and :mod:`geodesia.mesh`
(``docs/architecture.md`` draws the layers).

Every name loads on first use, so ``import geodesia`` is cheap.
"""

from importlib.metadata import PackageNotFoundError, version
from typing import TYPE_CHECKING

from ._lazy import attach

if TYPE_CHECKING:
    from . import cli, data, embedding, grid, io, mesh, meshing, metrics, sampling, shapes, surface, viz
    from ._result import State
    from .eikonal import march
    from .grid.backtracking import backtrack
    from .grid.domain import Grid
    from .grid.flow import geodesic_flow
    from .grid.front import Front
    from .grid.metric import IsotropicMetric
    from .grid.path import Path
    from .grid.riemannian import RiemannianMetric
    from .grid.snap import snap_points
    from .grid.trace import minimal_path
    from .mesh.compare import hausdorff_distance
    from .mesh.front import MeshFront
    from .mesh.metric import MeshMetric
    from .mesh.path import MeshPath
    from .mesh.trimesh import TriMesh
    from .sampling.delaunay import geodesic_delaunay
    from .sampling.fps import farthest_point_sampling
    from .sampling.lloyd import geodesic_lloyd
    from .sampling.remesh import geodesic_remesh
    from .sampling.sampling import Sampling

try:
    __version__ = version("geodesia")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0+unknown"

__getattr__, __dir__, _names = attach(
    __name__,
    {
        "Front": "grid.front",
        "Grid": "grid.domain",
        "IsotropicMetric": "grid.metric",
        "MeshFront": "mesh.front",
        "MeshMetric": "mesh.metric",
        "MeshPath": "mesh.path",
        "Path": "grid.path",
        "RiemannianMetric": "grid.riemannian",
        "Sampling": "sampling.sampling",
        "State": "_result",
        "TriMesh": "mesh.trimesh",
        "backtrack": "grid.backtracking",
        "cli": "",
        "data": "",
        "farthest_point_sampling": "sampling.fps",
        "geodesic_delaunay": "sampling.delaunay",
        "geodesic_flow": "grid.flow",
        "geodesic_lloyd": "sampling.lloyd",
        "geodesic_remesh": "sampling.remesh",
        "embedding": "",
        "grid": "",
        "hausdorff_distance": "mesh.compare",
        "io": "",
        "march": "eikonal",
        "mesh": "",
        "meshing": "",
        "metrics": "",
        "minimal_path": "grid.trace",
        "sampling": "",
        "shapes": "",
        "snap_points": "grid.snap",
        "surface": "",
        "viz": "",
    },
)
__all__ = [*_names, "__version__"]
