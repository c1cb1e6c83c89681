"""Triangle meshes: the domain, its metrics, fast marching, fronts, paths and comparisons.

Layered bottom up: ``trimesh`` (:class:`TriMesh`) < ``metric`` (:class:`MeshMetric`) <
``path`` < ``trace`` < ``front`` < ``march``; ``compare`` (Hausdorff distance) needs only
``trimesh``. Names load on first use.
"""

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from .compare import hausdorff_distance
    from .front import MeshFront
    from .march import march_bounded, march_mesh
    from .metric import MeshMetric, as_mesh_metric
    from .path import MeshPath, as_surface_points
    from .trace import trace_mesh_path
    from .trimesh import TriMesh

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "MeshFront": "front",
        "MeshMetric": "metric",
        "MeshPath": "path",
        "TriMesh": "trimesh",
        "as_mesh_metric": "metric",
        "as_surface_points": "path",
        "hausdorff_distance": "compare",
        "march_bounded": "march",
        "march_mesh": "march",
        "trace_mesh_path": "trace",
    },
)
