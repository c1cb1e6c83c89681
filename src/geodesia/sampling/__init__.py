"""Geodesic sampling on grids and meshes: farthest points, Lloyd relaxation, geodesic
Delaunay triangles and remeshing.

Farthest-point sampling (Peyre and Cohen 2006) adds, one at a time, the point farthest
from the samples so far, in the geodesic distance of a metric; the labels of its distance
map are the geodesic Voronoi cells, whose meeting points give the Delaunay triangles.
Layered bottom up: ``sampling`` (:class:`Sampling`) < ``fps``, ``lloyd``, ``delaunay`` <
``remesh``. Names load on first use.
"""

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from .delaunay import geodesic_delaunay
    from .fps import farthest_point_sampling
    from .lloyd import geodesic_lloyd
    from .remesh import geodesic_remesh
    from .sampling import Sampling

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "Sampling": "sampling",
        "farthest_point_sampling": "fps",
        "geodesic_delaunay": "delaunay",
        "geodesic_lloyd": "lloyd",
        "geodesic_remesh": "remesh",
    },
)
