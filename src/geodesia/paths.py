"""Minimal paths: geodesic backtracking on a solved front, and paths through waypoints.

A path descends the distance map along the upwind geodesic flow ``V = D grad u`` (see
:func:`geodesia.geodesic_flow`; for an anisotropic metric this is not ``-grad u``), with
sub-voxel midpoint steps, a discrete fallback wherever the flow vanishes or a step would
not lower the distance, and an exact end at the seed (C++ core, ``backtrack.hpp``).
:func:`minimal_path` strings legs together: each leg is a march from the next point,
stopped as soon as the previous point is reached, optionally cropped to a box around the
two points (grown and redone if the path touches the box).
Speed-ups for point-to-point work are measured in ``benchmarks/RESULTS_astar.md``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._validate import as_mask, as_points, cell_corners
from .domains import Grid
from .eikonal import _as_metric, march
from .front import Front
from .metrics import IsotropicMetric, RiemannianMetric

__all__ = ["Path", "backtrack", "minimal_path", "snap_points"]

Metric = IsotropicMetric | RiemannianMetric


@dataclass(frozen=True, eq=False)
class Path:
    """A polyline through a grid, in index coordinates, with its geometry.

    Attributes
    ----------
    points : ndarray, shape (n, ndim)
        Vertices in index coordinates (numpy axis order), from the first point given to
        the last.
    grid : Grid
        Shape, spacing and origin that turn index coordinates into physical ones.
    geodesic_length : float
        Length in the metric (travel time), from the distance maps of the legs.
    radii : ndarray, shape (n,) or None
        Radius per vertex in physical units, sampled from the metric's radius map (e.g.
        the best vesselness scale); ``None`` when the metric has none.
    waypoints : ndarray of int, shape (k,)
        Index in ``points`` of each point the path was asked to pass through.
    discrete_steps : int
        Steps taken by the discrete fallback (0 on a smooth distance map).

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> p = geodesia.minimal_path(np.ones((20, 30)), [[5, 2], [5, 25]], spacing=0.5)
    >>> round(p.length, 6), p.points[0].tolist(), p.points[-1].tolist()
    (11.5, [5.0, 2.0], [5.0, 25.0])
    """

    points: np.ndarray
    grid: Grid
    geodesic_length: float
    radii: np.ndarray | None = None
    waypoints: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    discrete_steps: int = 0

    def __len__(self) -> int:
        return len(self.points)

    @property
    def physical_points(self) -> np.ndarray:
        """Vertices in physical coordinates (numpy axis order), shape (n, ndim)."""
        return self.grid.to_physical(self.points)

    @property
    def segment_lengths(self) -> np.ndarray:
        """Physical length of each of the n - 1 segments."""
        return np.linalg.norm(np.diff(self.physical_points, axis=0), axis=1)

    @property
    def length(self) -> float:
        """Euclidean length of the polyline in physical units."""
        return float(self.segment_lengths.sum())

    def resample(self, step: float) -> Path:
        """The same curve with vertices every ``step`` physical units (ends kept).

        Examples
        --------
        >>> import numpy as np
        >>> p = Path(np.array([[0.0, 0.0], [0.0, 10.0]]), Grid((1, 11)), 10.0)
        >>> len(p.resample(2.5))
        5
        """
        step = float(step)
        if not (math.isfinite(step) and step > 0):
            raise ValueError(f"step: expected a finite number > 0, got {step}")
        s = np.concatenate([[0.0], np.cumsum(self.segment_lengths)])
        if s[-1] == 0:
            return self
        n = max(math.ceil(s[-1] / step - 1e-9), 1)
        t = np.linspace(0.0, s[-1], n + 1)
        pts = np.stack([np.interp(t, s, self.points[:, k]) for k in range(self.points.shape[1])], axis=1)
        radii = None if self.radii is None else np.interp(t, s, self.radii)
        way = np.searchsorted(t, s[self.waypoints] - 1e-9) if len(self.waypoints) else self.waypoints
        return Path(pts, self.grid, self.geodesic_length, radii, np.minimum(way, n), self.discrete_steps)


def backtrack(front: Front, point: object, *, step: float = 0.25) -> Path:
    """The minimal path from ``point`` down to the seed of ``front`` it descends to.

    Parameters
    ----------
    front : Front
        A solved front (isotropic or Riemannian metric).
    point : array_like, shape (ndim,)
        Start, in index coordinates; its distance must be finite.
    step : float
        Integration step in index units, in (0, 1].

    Returns
    -------
    Path
        From ``point`` to the seed (exactly), ``geodesic_length`` the distance at
        ``point`` minus the seed's value.

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> f = geodesia.march(np.ones((40, 40)), [[20.0, 20.0]])
    >>> p = backtrack(f, [20.0, 35.5])
    >>> p.points[-1].tolist(), round(p.length, 6)
    ([20.0, 20.0], 15.5)
    """
    if not isinstance(front, Front):
        raise TypeError(f"front: expected a Front, got {type(front).__name__}")
    step = _check_step(step)
    start = as_points("point", point, front.shape)
    if len(start) != 1:
        raise ValueError(f"point: expected one point, got {len(start)}")
    start = start[0]
    u0 = float(front.distance_at(start[None])[0])
    if not math.isfinite(u0):
        raise ValueError(f"point: {start.tolist()} was not reached by the front (distance inf)")
    m = front.metric
    seeds = front.seeds if len(front.seeds) <= 4096 else np.empty((0, front.distance.ndim))
    pts, seed, nd = _core.backtrack(
        front.distance,
        front.state,
        m.cost if isinstance(m, IsotropicMetric) else None,
        m.tensors if isinstance(m, RiemannianMetric) else None,
        np.asarray(m.spacing, dtype=np.float64),
        np.ascontiguousarray(seeds, dtype=np.float64),
        np.ascontiguousarray(start, dtype=np.float64),
        step,
        int(20 * sum(front.shape) / step) + 1000,
    )
    end_value = float(front.seed_values[seed]) if seed >= 0 else float(front.distance_at(pts[-1:])[0])
    return Path(
        points=pts,
        grid=m.grid,
        geodesic_length=u0 - end_value,
        radii=_sample(m.radius, pts),
        waypoints=np.array([0, len(pts) - 1]),
        discrete_steps=int(nd),
    )


def minimal_path(
    metric: np.ndarray | Metric,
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
    metric : array_like, IsotropicMetric or RiemannianMetric
        Cost array (with ``spacing``) or metric object, e.g. from
        :func:`geodesia.metrics.vesselness`.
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
        without long detours (vessel segments between clicks). ``None``: whole grid.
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

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> cost = np.ones((50, 50)); cost[10:40, 25] = np.inf     # a wall
    >>> p = geodesia.minimal_path(cost, [[25, 5], [25, 45]])
    >>> bool(p.points[:, 0].min() < 10.5 or p.points[:, 0].max() > 38.5)   # around it
    True
    """
    m = _as_metric(metric, spacing)
    if physical:
        pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
        if pts.ndim != 2 or pts.shape[1] != m.ndim:
            raise ValueError(f"points: expected shape (k, {m.ndim}), got {pts.shape}")
        points = m.grid.to_index(pts)
    pts = as_points("points", points, m.shape)
    if len(pts) < 2:
        raise ValueError(f"points: a path needs at least 2 points, got {len(pts)}")
    step = _check_step(step)
    heuristic = _check_heuristic(heuristic, m)
    if progress is not None and not callable(progress):
        raise TypeError(f"progress: expected a callable taking the fraction done, got {type(progress).__name__}")
    if snap:
        pts = snap_points(m, pts, snap, mask=mask)
    pieces: list[np.ndarray] = []
    way = [0]
    total = 0.0
    nd = 0
    n_legs = len(pts) - 1
    for i in range(n_legs):
        report = None if progress is None else (lambda f, i=i: progress((i + min(max(f, 0.0), 1.0)) / n_legs))
        leg, length, steps = _leg(m, pts[i], pts[i + 1], i, order=order, mask=mask, roi=roi, step=step, heuristic=heuristic, progress=report)
        pieces.append(leg if i == 0 else leg[1:])
        way.append(way[-1] + len(leg) - 1)
        total += length
        nd += steps
    out = np.concatenate(pieces)
    return Path(out, m.grid, total, _sample(m.radius, out), np.asarray(way, dtype=np.int64), nd)


def snap_points(metric: np.ndarray | Metric, points: object, radius: float, *, mask: object = None) -> np.ndarray:
    """Move each point to the lowest-cost grid point within ``radius`` grid cells (the
    nearest one among equals).

    For a tensor metric the cost of a point is ``sqrt(trace H) / ndim``. Points whose ball
    holds only walls are left where they are.

    Examples
    --------
    >>> import numpy as np
    >>> cost = np.ones((9, 9)); cost[4, 6] = 0.1
    >>> snap_points(cost, [[4, 4]], 2.5).tolist()
    [[4.0, 6.0]]
    """
    m = _as_metric(metric, None)
    pts = as_points("points", points, m.shape)
    r = float(radius)
    if not (math.isfinite(r) and r >= 0):
        raise ValueError(f"radius: expected a finite number >= 0, got {radius!r}")
    inside = as_mask(mask, m.shape)
    out = pts.copy()
    ri = math.floor(r)
    for j, p in enumerate(pts):
        c = np.rint(p).astype(int)
        lo = np.maximum(c - ri, 0)
        hi = np.minimum(c + ri + 1, m.shape)
        box = tuple(slice(a, b) for a, b in zip(lo, hi, strict=True))
        # the cost of the ball's box only (not of the whole grid)
        sub = m.cost[box] if isinstance(m, IsotropicMetric) else np.sqrt(np.trace(m.tensors[box], axis1=-2, axis2=-1)) / m.ndim
        if inside is not None:
            sub = np.where(inside[box].astype(bool), sub, np.inf)
        grid = np.stack(np.meshgrid(*[np.arange(a, b) for a, b in zip(lo, hi, strict=True)], indexing="ij"), -1)
        d2 = np.sum((grid - p) ** 2, axis=-1)
        cand = np.where(d2 <= r * r + 1e-9, sub, np.inf)
        if np.isfinite(cand).any():  # the cheapest point; the nearest one among ties
            best = np.where(cand <= cand.min() * (1 + 1e-12), d2, np.inf)
            out[j] = grid[np.unravel_index(int(np.argmin(best)), best.shape)]
    return out


# ---- legs -----------------------------------------------------------------------------


def _check_step(step: object) -> float:
    try:
        s = float(step)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise TypeError(f"step: expected a number, got {type(step).__name__}") from None
    if not (0 < s <= 1):
        raise ValueError(f"step: expected a value in (0, 1] grid cells, got {step!r}")
    return s


def _check_heuristic(heuristic: object, m: Metric) -> float:
    try:
        w = float(heuristic)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise TypeError(f"heuristic: expected a number in [0, 1], got {type(heuristic).__name__}") from None
    if not (0 <= w <= 1):
        raise ValueError(f"heuristic: expected a weight in [0, 1], got {heuristic!r}")
    if w > 0 and not isinstance(m, IsotropicMetric):
        raise ValueError("heuristic: goal-directed marching is available for isotropic costs only")
    return w


def _astar_front(m: IsotropicMetric, seed: np.ndarray, goal: np.ndarray, targets: np.ndarray, order: int, mask, weight: float) -> Front:
    """Goal-directed march (C++ astar.hpp) from ``seed`` until ``targets`` are accepted."""
    shape = m.shape
    idx = np.ravel_multi_index(tuple(np.asarray(targets, dtype=np.int64).T), shape)
    mask8 = as_mask(mask, shape)
    dist, state, accepted, _ = _core.march_astar(
        m.cost,
        np.asarray(m.spacing, dtype=np.float64),
        mask8,
        np.ascontiguousarray(seed[None], dtype=np.float64),
        np.zeros(1),
        np.ascontiguousarray(goal, dtype=np.float64),
        np.ascontiguousarray(idx, dtype=np.int64),
        weight,
        int(order),
    )
    return Front(dist, None, state, m, seed[None].copy(), np.zeros(1), int(order), "astar", "targets", int(accepted))


def _leg(m: Metric, a: np.ndarray, b: np.ndarray, i: int, *, order, mask, roi, step, heuristic=0.0, progress=None) -> tuple[np.ndarray, float, int]:
    """Path from a to b (index coordinates of m), its geodesic length and discrete steps."""
    shape = np.asarray(m.shape)
    if roi is None:
        margin = None
    elif roi == "auto":
        margin = max(16.0, 0.5 * float(np.max(np.abs(a - b))))
    else:
        try:
            margin = float(roi)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise TypeError(f"roi: expected a number, 'auto' or None, got {roi!r}") from None
        if not (math.isfinite(margin) and margin >= 0):
            raise ValueError(f"roi: expected a margin >= 0 grid cells, got {roi!r}")
    while True:
        if margin is None:
            lo, hi = np.zeros(len(shape), dtype=int), shape.copy()
        else:
            lo = np.maximum(np.floor(np.minimum(a, b) - margin).astype(int), 0)
            hi = np.minimum(np.ceil(np.maximum(a, b) + margin).astype(int) + 1, shape)
        full = bool(np.all(lo == 0) and np.all(hi == shape))
        sl = tuple(slice(int(x), int(y)) for x, y in zip(lo, hi, strict=True))
        sub = m if full else _crop(m, sl, lo)
        submask = None if mask is None else np.asarray(mask)[sl]
        # stop once the cells around the start are final, so the descent starts on
        # accepted values only
        around = _around(a - lo, hi - lo)
        try:
            if heuristic > 0:
                front = _astar_front(sub, b - lo, a - lo, around, order, submask, heuristic)
            else:
                front = march(sub, [b - lo], targets=around, order=order, mask=submask, progress=progress)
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
            return pts, path.geodesic_length, path.discrete_steps
        margin = _grow(margin)


def _around(p: np.ndarray, shape: np.ndarray) -> np.ndarray:
    """Grid points within one cell of the cell holding p (the targets of a leg)."""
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


def _crop(m: Metric, sl: tuple[slice, ...], lo: np.ndarray) -> Metric:
    origin = m.grid.to_physical(lo[None].astype(float))[0]
    if isinstance(m, IsotropicMetric):
        out: Metric = IsotropicMetric(m.cost[sl], m.spacing, origin)
    else:
        out = RiemannianMetric(m.tensors[sl], m.spacing, origin, edges=m.edges)
    if m.radius is not None:
        out = out.with_radius(m.radius[sl])
    return out


def _sample(radius: np.ndarray | None, pts: np.ndarray) -> np.ndarray | None:
    """Multilinear interpolation of a radius map at index points."""
    if radius is None:
        return None
    corners, weights = cell_corners(pts, radius.shape)
    return np.sum(radius[tuple(np.moveaxis(corners, -1, 0))] * weights, axis=1)
