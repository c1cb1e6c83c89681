"""Snapping clicked points to the structure: the cheapest grid point within a radius."""

from __future__ import annotations

import math

import numpy as np

from .._validate import as_mask, as_points, as_positive
from .metric import GridMetric, IsotropicMetric, as_grid_metric
from .window import WindowedMetric

__all__ = ["snap_points"]


def snap_points(
    metric: np.ndarray | GridMetric | WindowedMetric, points: object, radius: float, *, mask: object = None
) -> np.ndarray:
    """Move each point to the lowest-cost grid point within ``radius`` grid cells (the
    nearest one among equals).

    A :class:`~geodesia.grid.window.WindowedMetric` is read on each ball's box only. For a
    tensor metric the cost of a point is ``sqrt(trace H) / ndim``. Points whose ball
    holds only walls are left where they are.

    Examples
    --------
    >>> import numpy as np
    >>> cost = np.ones((9, 9)); cost[4, 6] = 0.1
    >>> snap_points(cost, [[4, 4]], 2.5).tolist()
    [[4.0, 6.0]]
    """
    m = metric if isinstance(metric, WindowedMetric) else as_grid_metric(metric)
    pts = as_points("points", points, m.shape)
    r = as_positive("radius", radius, allow_zero=True)
    inside = as_mask(mask, m.shape)
    out = pts.copy()
    ri = min(math.floor(r), max(m.shape))  # a wider ball holds the whole grid
    for j, p in enumerate(pts):
        c = np.rint(p).astype(int)
        lo = np.maximum(c - ri, 0)
        hi = np.minimum(c + ri + 1, m.shape)
        box = tuple(slice(a, b) for a, b in zip(lo, hi, strict=True))
        sub = _box_cost(m, lo, hi)  # the ball's box only (not the whole grid)
        if inside is not None:
            sub = np.where(inside[box].astype(bool), sub, np.inf)
        grid = np.stack(np.meshgrid(*[np.arange(a, b) for a, b in zip(lo, hi, strict=True)], indexing="ij"), -1)
        d2 = np.sum((grid - p) ** 2, axis=-1)
        cand = np.where(d2 <= r * r + 1e-9, sub, np.inf)
        if np.isfinite(cand).any():  # the cheapest point; the nearest one among ties
            best = np.where(cand <= cand.min() * (1 + 1e-12), d2, np.inf)
            out[j] = grid[np.unravel_index(int(np.argmin(best)), best.shape)]
    return out


def _box_cost(m: GridMetric | WindowedMetric, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The cost on the box ``lo <= index < hi`` (tensors: ``sqrt(trace H) / ndim``)."""
    if isinstance(m, WindowedMetric):
        m, lo, hi = m.window(lo, hi), np.zeros_like(lo), hi - lo
    box = tuple(slice(int(a), int(b)) for a, b in zip(lo, hi, strict=True))
    if isinstance(m, IsotropicMetric):
        return m.cost[box]
    return np.sqrt(np.trace(m.tensors[box], axis1=-2, axis2=-1)) / m.ndim  # type: ignore[attr-defined]
