"""Fast marching on a metric read box by box (:class:`~geodesia.grid.window.WindowedMetric`):
the front marches in a box around its seeds and targets, and the box grows while the front
reaches its sides, so only the part of the grid the front covers is ever computed.

Why a box's result is exact: fast marching accepts points in increasing order of distance,
each from already accepted neighbours. Run in a box, it makes the same computations as on the
whole grid for as long as every accepted point stays off the box's sides (the sides that are
not the grid's own); the first point it would take from outside has an accepted neighbour
inside, so it lies on a side, where the box's march also takes it. A march that stops (at its
targets or its ``max_distance``) with no side point accepted therefore equals the whole
grid's for every point it accepted; one that touched a side is marched again in a larger box.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .._solve import MarchOptions
from .._validate import as_int, as_points
from .front import Front
from .march import march_grid
from .metric import IsotropicMetric
from .window import WindowedMetric

__all__ = ["WINDOW_MARGIN", "march_windowed"]

#: Cells between the seeds' and targets' bounding box and the first box's sides.
WINDOW_MARGIN = 16


def _touched_sides(front: Front, lo: np.ndarray, hi: np.ndarray, shape: np.ndarray) -> list[tuple[int, int]]:
    """(axis, side) of the box's sides (0 low, 1 high; not the grid's own) with an accepted point."""
    reached = front.reached
    sides = []
    for axis in range(reached.ndim):
        for side, at_edge in ((0, lo[axis] == 0), (1, hi[axis] == shape[axis])):
            if at_edge:
                continue
            face = np.take(reached, 0 if side == 0 else -1, axis=axis)
            if face.any():
                sides.append((axis, side))
    return sides


def march_windowed(
    metric: WindowedMetric,
    seeds: object,
    options: MarchOptions,
    *,
    seed_values: object = None,
    targets: object = None,
    mask: object = None,
    margin: int = WINDOW_MARGIN,
) -> Front:
    """Fast marching on a windowed metric, to ``targets`` or up to ``options.max_distance``.

    Parameters
    ----------
    metric : WindowedMetric
        Its windows must be :class:`~geodesia.IsotropicMetric` (as the lazy vesselness').
    seeds, seed_values, targets
        As for :func:`geodesia.march`, in the whole grid's index coordinates (no boolean
        region of seeds: it would be the size of the grid).
    options : MarchOptions
        Fast marching only, with a finite ``max_distance`` or with ``targets``.
    mask : None
        Not taken (a mask would be the size of the grid): walls are ``inf`` costs.
    margin : int
        Cells around the seeds and targets in the first box; a side the front reaches moves
        out by the box's extent along that axis (at least ``margin``), until the front stops
        inside or the box is the grid.

    Returns
    -------
    Front
        On the last box: ``front.box`` is its ``(lo, hi)`` in the whole grid, the arrays and
        ``front.seeds`` are in the box's index coordinates (``index - lo``), and
        ``front.metric`` is the box's metric (its origin at ``lo``, so physical coordinates
        are the whole grid's). Equal to the whole grid's march wherever it accepted.

    Examples
    --------
    >>> from geodesia.grid.domain import Grid
    >>> class Ones(WindowedMetric):
    ...     grid = Grid((2000, 2000))
    ...     def window(self, lo, hi):
    ...         lo, hi = self.check_box(lo, hi)
    ...         return IsotropicMetric(np.ones(tuple(hi - lo)), origin=self.grid.to_physical([lo])[0])
    >>> front = march_windowed(Ones(), [[1000, 1000]], MarchOptions(max_distance=30.0))
    >>> front.box, front.shape           # a box of the 2000 x 2000 grid, grown once
    (((951, 951), (1050, 1050)), (99, 99))
    >>> d = front.distance[1000 - 951, 1025 - 951]   # exact for a point source: 25
    >>> bool(abs(d - 25.0) < 1e-9)
    True
    """
    if options.iterative:
        raise ValueError("method: a windowed metric is marched by fast marching only (the iterative scheme sweeps the whole grid)")
    if targets is None and not math.isfinite(options.max_distance):
        raise ValueError(
            "targets, max_distance: a windowed metric is marched to targets or up to a finite max_distance (without "
            "either the front covers the whole grid; march metric.window(lo, hi) for a box of it)"
        )
    if mask is not None:
        raise TypeError("mask: not taken with a windowed metric (it would be the size of the grid); walls are inf costs")
    if np.asarray(seeds).dtype == bool:
        raise TypeError("seeds: a boolean seed region is not taken with a windowed metric; give seed points")
    margin = as_int("margin", margin, low=1)
    shape = np.asarray(metric.shape)
    pts = as_points("seeds", seeds, metric.shape)
    tgt = None if targets is None else as_points("targets", targets, metric.shape)
    every = pts if tgt is None else np.vstack([pts, tgt])
    lo = np.maximum(np.floor(every.min(axis=0)).astype(np.int64) - margin, 0)
    hi = np.minimum(np.ceil(every.max(axis=0)).astype(np.int64) + 1 + margin, shape)
    while True:
        window = metric.window(lo, hi)
        if not isinstance(window, IsotropicMetric):
            raise TypeError(f"metric: its windows must be IsotropicMetric to march on, got {type(window).__name__}")
        local = None if tgt is None else tgt - lo
        front = march_grid(window, pts - lo, options, seed_values=seed_values, targets=local)
        sides = _touched_sides(front, lo, hi, shape)
        if not sides:
            return dataclasses.replace(front, box=(tuple(int(v) for v in lo), tuple(int(v) for v in hi)))
        extent = hi - lo
        lo, hi = lo.copy(), hi.copy()
        for axis, side in sides:
            step = max(margin, int(extent[axis]))
            if side == 0:
                lo[axis] = max(0, lo[axis] - step)
            else:
                hi[axis] = min(int(shape[axis]), hi[axis] + step)
