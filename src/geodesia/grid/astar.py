"""Goal-directed fast marching for isotropic costs (A*, as in Peyre's Toolbox Fast
Marching): points are accepted in increasing ``u + weight * W_min * |x - goal|``, so the
front grows toward the goal and stops once the targets are final (C++ core, ``astar.hpp``).
"""

from __future__ import annotations

import numpy as np

from .. import _core
from .._validate import as_mask, as_points
from .front import Front
from .metric import IsotropicMetric

__all__ = ["march_toward"]


def march_toward(
    metric: IsotropicMetric,
    seed: object,
    goal: object,
    *,
    targets: object,
    order: int = 2,
    mask: object = None,
    weight: float = 1.0,
) -> Front:
    """A march from ``seed`` that heads for ``goal`` and stops once ``targets`` are final.

    Parameters
    ----------
    metric : IsotropicMetric
    seed, goal : array_like, shape (ndim,)
        Index coordinates.
    targets : array_like of int, shape (m, ndim)
        Grid points that must be accepted (the cell around the goal, typically).
    order : {1, 2}
    mask : array_like of bool, optional
        True where the front may travel.
    weight : float in [0, 1]
        Weight of the heuristic: 0 is plain fast marching (without factoring); up to 1,
        fewer points are visited, and distances away from the optimal path are only upper
        bounds.

    Returns
    -------
    Front
        With ``method="astar"``.

    Examples
    --------
    >>> import numpy as np
    >>> m = IsotropicMetric(np.ones((50, 50)))
    >>> f = march_toward(m, [5, 5], [40, 40], targets=[[40, 40]])
    >>> f.accepted < 50 * 50, f.stop, bool(f.distance[40, 40] >= np.hypot(35, 35))
    (True, 'targets', True)
    """
    if not isinstance(metric, IsotropicMetric):
        raise TypeError(f"metric: expected an IsotropicMetric, got {type(metric).__name__}")
    if order not in (1, 2) or isinstance(order, bool):
        raise ValueError(f"order: expected 1 or 2, got {order!r}")
    shape = metric.shape
    seeds = as_points("seed", seed, shape)
    goal_pt = as_points("goal", goal, shape)[0]
    tgt = np.rint(as_points("targets", targets, shape)).astype(np.int64)
    idx = np.ravel_multi_index(tuple(tgt.T), shape)
    distance = np.empty(shape)
    state = np.empty(shape, dtype=np.uint8)
    info = _core.march_astar(
        cost=metric.cost, spacing=np.asarray(metric.spacing, dtype=np.float64), mask=as_mask(mask, shape),
        seeds=seeds, seed_values=np.zeros(len(seeds)), goal=np.ascontiguousarray(goal_pt),
        targets=np.ascontiguousarray(idx, dtype=np.int64), weight=float(weight), order=int(order), distance=distance,
        state=state,
    )
    return Front(
        distance=distance, labels=None, state=state, metric=metric, seeds=seeds.copy(),
        seed_values=np.zeros(len(seeds)), order=int(order), method="astar", stop=info["stop"],
        accepted=int(info["accepted"]),
    )
