"""Geodesic backtracking on a solved grid front: from a point down to its seed.

The descent (C++ core, ``backtrack.hpp``) integrates ``x' = -V(x)`` for the geodesic flow
``V = D grad u`` (``D = I / W^2`` for a cost, the dual ``H^-1`` for tensors), which the core
computes itself on the scheme's stencils and interpolates between grid points
(:func:`geodesia.geodesic_flow` gives the same field at grid points, for plotting). Steps
are sub-voxel midpoint steps kept only when they lower the distance, with a discrete
fallback, and the path ends exactly at the seed it reaches.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from .._result import FrontBase
from .._validate import as_points
from .domain import interpolate
from .metric import GridMetric, IsotropicMetric
from .path import Path
from .riemannian import RiemannianMetric

__all__ = ["MIN_STEP", "backtrack", "check_step", "radii_at", "tensor_unit"]


def backtrack(front: FrontBase, point: object, *, step: float = 0.25) -> Path:
    """The minimal path from ``point`` down to the seed of ``front`` it descends to.

    Parameters
    ----------
    front : Front
        A solved front (isotropic or Riemannian metric).
    point : array_like, shape (ndim,)
        Start, in index coordinates; its distance must be finite.
    step : float
        Integration step in index units, in [1e-3, 1] (:data:`MIN_STEP`).

    Returns
    -------
    Path
        From ``point`` to the seed (exactly), ``geodesic_length`` the distance at
        ``point`` minus the seed's value.

    Raises
    ------
    ValueError
        ``point`` is not reached, or the descent meets a local minimum of the distance
        away from every seed (a map that is not a converged solution): a path always ends
        at a seed.

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> f = geodesia.march(np.ones((40, 40)), [[20.0, 20.0]])
    >>> p = backtrack(f, [20.0, 35.5])
    >>> p.points[-1].tolist(), round(p.length, 6)
    ([20.0, 20.0], 15.5)
    """
    if not isinstance(front, FrontBase) or not isinstance(front.metric, GridMetric):
        raise TypeError(f"front: expected a Front (a march on a grid), got {type(front).__name__}")
    step = check_step(step)
    shape = front.distance.shape
    start = as_points("point", point, shape)
    if len(start) != 1:
        raise ValueError(f"point: expected one point, got {len(start)}")
    start = start[0]
    u0 = float(interpolate(front.distance, start[None])[0])
    if not math.isfinite(u0):
        raise ValueError(f"point: {start.tolist()} was not reached by the front (distance inf)")
    m = front.metric
    seeds = front.seeds if len(front.seeds) <= 4096 else np.empty((0, front.distance.ndim))
    pts, seed, nd = _core.backtrack(
        distance=front.distance,
        state=front.state,
        cost=m.cost if isinstance(m, IsotropicMetric) else None,
        tensors=m.tensors / tensor_unit(m.tensors) ** 2 if isinstance(m, RiemannianMetric) else None,
        spacing=np.asarray(m.spacing, dtype=np.float64),
        seeds=np.ascontiguousarray(seeds, dtype=np.float64),
        start=np.ascontiguousarray(start, dtype=np.float64),
        step=step,
        max_steps=int(20 * sum(shape) / step) + 1000,
    )
    if seed < 0:
        pts, seed = _end_at_seed(front, pts)
    end_value = float(front.seed_values[seed])
    return Path(
        points=pts,
        grid=m.grid,
        geodesic_length=u0 - end_value,
        radii=radii_at(m.radius, pts),
        waypoints=np.array([0, len(pts) - 1]),
        discrete_steps=int(nd),
    )


def _end_at_seed(front: FrontBase, pts: np.ndarray) -> tuple[np.ndarray, int]:
    """A descent that stopped short of the seeds the core was given: with more than 4096
    seeds (left to this check) it ends at the nearest seed within 2 cells; otherwise the
    distance map has no descent there, an error."""
    end = pts[-1]
    if len(front.seeds) > 4096:
        from scipy.spatial import cKDTree

        dist, seed = cKDTree(front.seeds).query(end)
        if dist <= 2.0:
            return (pts if dist == 0 else np.vstack([pts, front.seeds[seed]])), int(seed)
    near = float(np.min(np.linalg.norm(front.seeds - end, axis=1)))
    raise ValueError(
        f"front: the descent from {pts[0].tolist()} stopped at {np.round(end, 3).tolist()}, a local minimum of the "
        f"distance {near:.3g} cells from the nearest seed, so no path to a seed was found (a distance map that is "
        "not a converged solution: an iterative solve stopped by max_sweeps, or edited distances)"
    )


def tensor_unit(tensors: np.ndarray) -> float:
    """1.0, or ``2**k`` when the tensors' entries lie beyond ``2**+-200``: the core then
    works on ``tensors / 4**k`` (its schemes square distances and invert tensors, which
    overflow or underflow there) and distances in units of ``2**k``, exactly, as the
    isotropic solver scales its cost.

    Examples
    --------
    >>> import numpy as np
    >>> tensor_unit(np.eye(2)[None, None]), tensor_unit(1e300 * np.eye(2)[None, None]) == 2.0**498
    (1.0, True)
    """
    big = float(np.max(np.abs(tensors)))
    if 2.0**-200 <= big <= 2.0**200:
        return 1.0
    return 2.0 ** round(math.log2(big) / 2)


#: The smallest backtracking step (grid cells): a path has about its length / step points
#: (step=1e-9 ran for a minute, then out of memory).
MIN_STEP = 1e-3


def check_step(step: object) -> float:
    """The backtracking step in grid cells, checked: a number in [MIN_STEP, 1]."""
    try:
        s = float(step)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise TypeError(f"step: expected a number, got {type(step).__name__}") from None
    if not (MIN_STEP <= s <= 1):
        raise ValueError(f"step: expected a value in [{MIN_STEP:g}, 1] grid cells, got {step!r}")
    return s


def radii_at(radius: np.ndarray | None, pts: np.ndarray) -> np.ndarray | None:
    """A radius map sampled at index points (multilinear), or None without a map."""
    return None if radius is None else interpolate(radius, pts)
