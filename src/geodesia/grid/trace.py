"""Minimal paths through points: legs of marches stopped at the next point, backtracked.

:func:`minimal_path` strings legs together: each leg is a march from the next point,
stopped as soon as the previous point is reached, optionally cropped to a box around the
two points (grown and redone if the path touches the box), then a backtrack
(:func:`geodesia.backtrack`). :func:`trace_leg` is one leg. Speed-ups for point-to-point
work are measured in ``benchmarks/RESULTS_astar.md``.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable

import numpy as np

from .._solve import MarchOptions
from .._validate import as_mask, as_points, as_positive, as_spacing
from .astar import march_toward
from .backtracking import backtrack, check_step, radii_at
from .march import march_grid
from .metric import GridMetric, IsotropicMetric, as_grid_metric
from .path import Path
from .riemannian import RiemannianMetric
from .snap import snap_points
from .window import WindowedMetric

__all__ = ["CLAMPED_SHARE", "WINDOW_MARGIN", "leg_targets", "minimal_path", "trace_leg"]

#: The share of a path's points at the metric's radius limit from which tracing warns.
CLAMPED_SHARE = 0.05

#: The first margin (grid cells) of a leg's window on a windowed metric with ``roi=None``;
#: it doubles while the path touches the window's sides.
WINDOW_MARGIN = 16.0


def minimal_path(
    metric: np.ndarray | GridMetric | WindowedMetric,
    points: object,
    *,
    spacing: object = None,
    physical: bool = False,
    order: int = 2,
    mask: object = None,
    roi: float | str | None = None,
    snap: float = 0.0,
    step: float = 0.25,
    heuristic: float = 0.0,
    progress: Callable[[float], None] | None = None,
) -> Path:
    """The minimal path through ``points`` (start, waypoints, end) for a metric.

    Each leg from ``points[i]`` to ``points[i + 1]`` is a march seeded at ``points[i + 1]``
    that stops as soon as ``points[i]`` is reached, then a backtrack from ``points[i]``.

    Parameters
    ----------
    metric : array_like, IsotropicMetric, RiemannianMetric or WindowedMetric
        Cost array (with ``spacing``) or metric object, e.g. from
        :func:`geodesia.metrics.vesselness`; a :class:`~geodesia.grid.window.WindowedMetric`
        (``vesselness(..., lazy=True)``) is computed only on the legs' boxes (``roi``).
    points : array_like, shape (k, ndim), k >= 2
        Start, waypoints and end; index coordinates unless ``physical``.
    spacing : optional
        Physical spacing when ``metric`` is a plain array.
    physical : bool
        ``points`` are physical coordinates (origin and spacing of the metric's grid).
    order : {1, 2}
        Order of the marches.
    mask : array_like of bool, optional
        True where paths may go.
    roi : float, "auto" or None
        Crop each leg's march to the bounding box of its two points grown by this many
        grid cells (``"auto"``: half the box's largest side, at least 16). If the path
        touches the crop where it is not the grid's border (the box constrained it), the
        margin doubles and the leg is redone. A better path that leaves the box and comes
        back far from it is not detected: use ``roi`` where the structure joins the points
        without long detours (vessel segments between clicks). ``None``: whole grid
        (a windowed metric: a margin of :data:`WINDOW_MARGIN` cells, grown as above).
    snap : float
        Move each point to the lowest-cost grid point within this radius (grid cells)
        first; 0 disables. See :func:`snap_points`.
    step : float
        Backtracking step in grid cells.
    heuristic : float
        Goal-directed marching for isotropic costs (A*, as in Peyre's Toolbox Fast
        Marching): points are accepted in increasing ``u + heuristic * W_min * |x - end|``,
        so the front grows toward the leg's end. 0 (default) is the exact fast marching;
        values up to 1 visit fewer points at the price of distances that are only upper
        bounds away from the optimal path (``benchmarks/RESULTS_astar.md`` measures time,
        visited points and path deviation).
    progress : callable, optional
        Called with the fraction of legs done, also during each leg's march (about ten
        times a second); if it raises, the march stops promptly and the exception
        propagates, which cancels the trace. Not with ``heuristic``.

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        Fewer than two points, points outside the grid or in walls, or a point that
        cannot be reached from the next one (another connected component).

    Warns
    -----
    UserWarning
        When :data:`CLAMPED_SHARE` (5 %) of the path's points or more sit at the metric's
        :attr:`~geodesia.IsotropicMetric.radius_limit` (vesselness: the largest scale), where
        :attr:`Path.radii` clamp: the vessel is wider than the scales can tell. The message
        gives the share.

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> cost = np.ones((50, 50)); cost[10:40, 25] = np.inf     # a wall
    >>> p = geodesia.minimal_path(cost, [[25, 5], [25, 45]])
    >>> bool(p.points[:, 0].min() < 10.5 or p.points[:, 0].max() > 38.5)   # around it
    True
    """
    m = _trace_metric(metric, spacing)
    if physical:
        pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
        if pts.ndim != 2 or pts.shape[1] != m.ndim:
            raise ValueError(f"points: expected shape (k, {m.ndim}), got {pts.shape}")
        points = m.grid.to_index(pts)
    pts = as_points("points", points, m.shape)
    mask = _as_bool_mask(mask, m.shape)
    if len(pts) < 2:
        raise ValueError(f"points: a path needs at least 2 points, got {len(pts)}")
    step = check_step(step)
    heuristic = _check_heuristic(heuristic, m)
    if progress is not None and not callable(progress):
        raise TypeError(f"progress: expected a callable taking the fraction done, got {type(progress).__name__}")
    snap = as_positive("snap", snap, allow_zero=True)  # a radius in grid cells
    if snap:
        pts = snap_points(m, pts, snap, mask=mask)
    pieces: list[np.ndarray] = []
    radii: list[np.ndarray | None] = []
    way = [0]
    total = 0.0
    nd = 0
    n_legs = len(pts) - 1
    for i in range(n_legs):
        report = None if progress is None else (lambda f, i=i: progress((i + min(max(f, 0.0), 1.0)) / n_legs))
        leg = _trace_leg(m, pts[i], pts[i + 1], i, order=order, mask=mask, roi=roi, step=step, heuristic=heuristic,
                         progress=report)  # fmt: skip
        pieces.append(leg.points if i == 0 else leg.points[1:])
        radii.append(None if leg.radii is None else leg.radii if i == 0 else leg.radii[1:])
        way.append(way[-1] + len(leg) - 1)
        total += leg.geodesic_length
        nd += leg.discrete_steps
    out = np.concatenate(pieces)
    r = None if any(x is None for x in radii) else np.concatenate(radii)  # type: ignore[arg-type]
    return Path(out, m.grid, total, _checked_radii(r, m.radius_limit), np.asarray(way, dtype=np.int64), nd)


def trace_leg(
    metric: np.ndarray | GridMetric | WindowedMetric,
    start: object,
    end: object,
    *,
    order: int = 2,
    mask: object = None,
    roi: float | str | None = None,
    step: float = 0.25,
    heuristic: float = 0.0,
    progress: Callable[[float], None] | None = None,
) -> Path:
    """One leg of a minimal path: from ``start`` to ``end`` (index coordinates).

    The march is seeded at ``end`` and stops once the cells around ``start`` are final
    (:func:`leg_targets`), then the path is backtracked from ``start``; the arguments are
    those of :func:`minimal_path`. Its ``waypoints`` are the two ends.

    Examples
    --------
    >>> import numpy as np
    >>> leg = trace_leg(np.ones((10, 10)), [1, 1], [1, 8])
    >>> leg.points[0].tolist(), leg.points[-1].tolist(), round(leg.geodesic_length, 6)
    ([1.0, 1.0], [1.0, 8.0], 7.0)
    """
    m = _trace_metric(metric, None)
    a = as_points("start", start, m.shape)[0]
    b = as_points("end", end, m.shape)[0]
    mask = _as_bool_mask(mask, m.shape)
    if progress is not None and not callable(progress):
        raise TypeError(f"progress: expected a callable taking the fraction done, got {type(progress).__name__}")
    leg = _trace_leg(m, a, b, 0, order=order, mask=mask, roi=roi, step=check_step(step),
                     heuristic=_check_heuristic(heuristic, m), progress=progress)  # fmt: skip
    return Path(leg.points, m.grid, leg.geodesic_length, _checked_radii(leg.radii, m.radius_limit), leg.waypoints,
                leg.discrete_steps)  # fmt: skip


def _trace_metric(metric: object, spacing: object) -> GridMetric | WindowedMetric:
    """``metric`` as a grid metric (:func:`as_grid_metric`), or a windowed one as it is."""
    if not isinstance(metric, WindowedMetric):
        return as_grid_metric(metric, spacing)
    if spacing is not None and as_spacing(spacing, metric.ndim) != metric.spacing:
        raise ValueError(f"spacing: {spacing!r} conflicts with the metric's spacing {metric.spacing}; pass one or the other")
    return metric


def _checked_radii(radii: np.ndarray | None, limit: float | None) -> np.ndarray | None:
    """A path's radii, with a warning when at least CLAMPED_SHARE of the points are at the
    radius map's limit (:attr:`~geodesia.IsotropicMetric.radius_limit`), where a wider vessel
    reads as the limit."""
    if radii is None or limit is None or not len(radii):
        return radii
    at = int(np.count_nonzero(radii >= limit * (1 - 1e-6)))
    if at >= CLAMPED_SHARE * len(radii):
        warnings.warn(
            f"radii: {at / len(radii):.0%} of the path ({at} of {len(radii)} points) is at the largest scale, where the "
            f"radius reads {limit:.4g} (RADIUS_FACTOR * max(sigmas)) however wide the vessel is; add larger sigmas",
            UserWarning, stacklevel=3,
        )  # fmt: skip
    return radii


def _as_bool_mask(mask: object, shape: tuple[int, ...]) -> np.ndarray | None:
    """The mask checked against the metric's shape (a crop of another shape is an error)."""
    arr = as_mask(mask, shape)
    return None if arr is None else arr.view(bool)


def _check_heuristic(heuristic: object, m: GridMetric) -> float:
    try:
        w = float(heuristic)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise TypeError(f"heuristic: expected a number in [0, 1], got {type(heuristic).__name__}") from None
    if not (0 <= w <= 1):
        raise ValueError(f"heuristic: expected a weight in [0, 1], got {heuristic!r}")
    if w > 0 and not isinstance(m, IsotropicMetric | WindowedMetric):  # a window's kind: march_toward checks
        raise ValueError("heuristic: goal-directed marching is available for isotropic costs only")
    return w


def _trace_leg(
    m: GridMetric | WindowedMetric, a: np.ndarray, b: np.ndarray, i: int, *, order, mask, roi, step, heuristic, progress
) -> Path:
    """Leg ``i`` from a to b (index coordinates of m), with the radii along it."""
    shape = np.asarray(m.shape)
    if roi is None:
        margin = WINDOW_MARGIN if isinstance(m, WindowedMetric) else None
    elif roi == "auto":
        margin = max(16.0, 0.5 * float(np.max(np.abs(a - b))))
    else:
        try:
            margin = float(roi)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise TypeError(f"roi: expected a number, 'auto' or None, got {roi!r}") from None
        if not (math.isfinite(margin) and margin >= 0):
            raise ValueError(f"roi: expected a margin >= 0 grid cells, got {roi!r}")
        margin = min(margin, float(np.max(shape)))  # wider crops the whole grid
    while True:
        if margin is None:
            lo, hi = np.zeros(len(shape), dtype=int), shape.copy()
        else:
            lo = np.maximum(np.floor(np.minimum(a, b) - margin).astype(int), 0)
            hi = np.minimum(np.ceil(np.maximum(a, b) + margin).astype(int) + 1, shape)
        full = bool(np.all(lo == 0) and np.all(hi == shape))
        sl = tuple(slice(int(x), int(y)) for x, y in zip(lo, hi, strict=True))
        sub = _crop(m, sl, lo, full)
        submask = None if mask is None else np.asarray(mask)[sl]
        # stop once the cells around the start are final, so the descent starts on
        # accepted values only
        around = leg_targets(a - lo, hi - lo)
        try:
            if heuristic > 0:
                front = march_toward(sub, b - lo, a - lo, targets=around, order=order, mask=submask, weight=heuristic)
            else:
                options = MarchOptions(order=order, progress=progress)
                front = march_grid(sub, [b - lo], options, targets=around, mask=submask)
        except ValueError as exc:
            if "wall" not in str(exc):
                raise
            raise ValueError(f"points: point {i + 1} {b.tolist()} lies in a wall (infinite cost or outside the mask)") from None
        if not math.isfinite(float(front.distance_at([a - lo])[0])):
            if full:
                raise ValueError(
                    f"points: point {i} {a.tolist()} cannot be reached from point {i + 1} {b.tolist()} "
                    "(a wall or the mask separates them, or one of them is in a wall)"
                )
            margin = _grow(margin)
            continue
        path = backtrack(front, a - lo, step=step)
        pts = path.points + lo
        if full or not _touches_crop(path.points, lo, hi, shape):
            pts[0], pts[-1] = a, b
            radii = radii_at(sub.radius, pts - lo)
            return Path(pts, m.grid, path.geodesic_length, radii, np.array([0, len(pts) - 1]), path.discrete_steps)
        margin = _grow(margin)


def leg_targets(point: np.ndarray, shape: object) -> np.ndarray:
    """Grid points within one cell of the cell holding ``point``: the targets of a leg's
    march, so that the descent from ``point`` starts on final values only.

    Examples
    --------
    >>> leg_targets(np.array([0.5, 3.0]), (10, 4)).shape   # rows 0-2, columns 2-3
    (6, 2)
    """
    p = np.asarray(point, dtype=np.float64)
    shape = np.asarray(shape)
    lo = np.maximum(np.floor(p).astype(int) - 1, 0)
    hi = np.minimum(np.floor(p).astype(int) + 3, shape)
    axes = [np.arange(x, y) for x, y in zip(lo, hi, strict=True)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, len(p)).astype(np.float64)


def _grow(margin: float | None) -> float:
    return 2.0 * max(float(margin or 0.0), 8.0)


def _touches_crop(p: np.ndarray, lo: np.ndarray, hi: np.ndarray, shape: np.ndarray) -> bool:
    """Whether a path (crop coordinates) comes within a cell of a crop side that is not the
    grid's border."""
    n = hi - lo
    low = (p < 1.0) & (lo > 0)
    high = (p > n - 2.0) & (hi < shape)
    return bool(np.any(low | high))


def _crop(m: GridMetric | WindowedMetric, sl: tuple[slice, ...], lo: np.ndarray, full: bool) -> GridMetric:
    """The metric on the box ``sl`` (from ``lo``): a window of a windowed metric, else a view."""
    if isinstance(m, WindowedMetric):
        return m.window(lo, [s.stop for s in sl])
    if full:
        return m
    origin = m.grid.to_physical(lo[None].astype(float))[0]
    if isinstance(m, IsotropicMetric):
        out: GridMetric = IsotropicMetric(m.cost[sl], m.spacing, origin)
    else:
        out = RiemannianMetric(m.tensors[sl], m.spacing, origin, edges=m.edges)
    if m.radius is not None:
        out = out.with_radius(m.radius[sl], limit=m.radius_limit)
    return out
