"""Grids: the domain, its metrics, fast marching, fronts, backtracking and minimal paths.

Layered bottom up: ``domain`` (:class:`Grid`, interpolation) < ``metric``, ``riemannian``
(the metric types) < ``path`` < ``backtracking`` < ``front`` < ``march``, ``astar``, ``flow`` <
``snap``, ``window`` (:class:`WindowedMetric`: metrics read box by box), ``trace``
(:func:`minimal_path`). Names load on first use.
"""

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from .astar import march_toward
    from .backtracking import backtrack
    from .domain import Grid
    from .flow import geodesic_flow
    from .front import Front
    from .march import march_grid
    from .metric import GridMetric, IsotropicMetric, as_grid_metric
    from .path import Path
    from .riemannian import RiemannianMetric, selling_decomposition
    from .snap import snap_points
    from .trace import leg_targets, minimal_path, trace_leg
    from .window import WindowedMetric

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "Front": "front",
        "Grid": "domain",
        "GridMetric": "metric",
        "IsotropicMetric": "metric",
        "Path": "path",
        "RiemannianMetric": "riemannian",
        "WindowedMetric": "window",
        "as_grid_metric": "metric",
        "backtrack": "backtracking",
        "geodesic_flow": "flow",
        "leg_targets": "trace",
        "march_grid": "march",
        "march_toward": "astar",
        "minimal_path": "trace",
        "selling_decomposition": "riemannian",
        "snap_points": "snap",
        "trace_leg": "trace",
    },
)
