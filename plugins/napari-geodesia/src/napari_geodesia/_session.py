"""The tracing session: waypoints per trace, cached legs, undo and redo. No napari, no Qt.

A trace is an ordered list of waypoints (index coordinates of the image, numpy axis
order). Its centreline is the concatenation of the minimal paths between consecutive
waypoints, the *legs*. Legs are cached by their endpoints and the metric's key, so an edit
recomputes only the legs it changed (adding a waypoint at the end: one leg; moving a
middle one: two), and undo/redo recompute nothing.

The widget (:mod:`napari_geodesia._tracing_widget`) is a thin view over this model: it
turns Points-layer events into the edit methods here, runs :meth:`TracingSession.compute_leg`
in a worker thread for :meth:`TracingSession.pending_legs`, and draws :meth:`TracingSession.path`.
"""

from __future__ import annotations

import itertools
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable, Iterable
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

import geodesia as geo
from geodesia import snap_points
from geodesia.grid import WindowedMetric, trace_leg

__all__ = ["Leg", "TracingSession"]

_ROUND = 6  # decimals of the endpoint coordinates in the leg keys


@dataclass(frozen=True, eq=False)
class Leg:
    """A minimal path between two waypoints (index coordinates), from ``a`` to ``b``; on a
    windowed metric (a lazy vesselness) with its radii, read from the leg's window."""

    points: np.ndarray
    geodesic_length: float
    radii: np.ndarray | None = None


@dataclass(frozen=True)
class _State:
    """An immutable snapshot of the editable state (what undo restores)."""

    order: tuple[int, ...]
    waypoints: tuple[tuple[int, np.ndarray], ...]
    current: int | None
    next_id: int

    def as_dict(self) -> dict[int, np.ndarray]:
        return dict(self.waypoints)


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=np.float64, copy=True)
    a.setflags(write=False)
    return a


class TracingSession:
    """Several traces on one image, with their legs cached and an edit history.

    Parameters
    ----------
    metric : geodesia.IsotropicMetric or RiemannianMetric, optional
        The metric legs are traced on; it can be set later with :meth:`set_metric`.
    metric_key : hashable, optional
        Identifies the metric in the leg cache (e.g. layer and parameters); default
        ``id(metric)``.
    ndim : int, optional
        Number of axes of the image, when no metric is given yet.
    snap : float
        Move each new or moved waypoint to the cheapest grid point within this many grid
        cells (:func:`geodesia.snap_points`); 0 disables.
    roi : float, "auto" or None
        Crop of each leg's march, as :func:`geodesia.minimal_path`'s ``roi``.
    order : {1, 2}
        Fast-marching order.
    heuristic : float
        A* weight in [0, 1] for isotropic costs, as in :func:`geodesia.minimal_path`.
    max_legs : int
        Size of the leg cache (least recently used legs are dropped first).
    history : int
        Number of undo steps kept.

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> s = TracingSession(geodesia.IsotropicMetric(np.ones((20, 30))))
    >>> t = s.new_trace()
    >>> _ = s.add_waypoint([5, 2]); _ = s.add_waypoint([5, 25])
    >>> [s.compute_leg(a, b) is not None for a, b in s.pending_legs()]
    [True]
    >>> round(s.path(t).length, 6)
    23.0
    >>> s.undo(), s.path(t) is None
    (True, True)
    """

    def __init__(
        self,
        metric: geo.IsotropicMetric | geo.RiemannianMetric | WindowedMetric | None = None,
        *,
        metric_key: Hashable | None = None,
        ndim: int | None = None,
        snap: float = 0.0,
        roi: float | str | None = "auto",
        order: int = 2,
        heuristic: float = 0.0,
        max_legs: int = 4096,
        history: int = 200,
    ) -> None:
        if metric is None and ndim is None:
            raise ValueError("ndim: give a metric or the number of axes of the image")
        self.ndim = int(metric.ndim if metric is not None else ndim)  # type: ignore[union-attr]
        self.snap = float(snap)
        if not (np.isfinite(self.snap) and self.snap >= 0):
            raise ValueError(f"snap: expected a radius >= 0 grid cells, got {snap!r}")
        self.roi = roi
        self.order = int(order)
        self.heuristic = float(heuristic)
        self.max_legs = int(max_legs)
        self.history = int(history)
        self.metric: geo.IsotropicMetric | geo.RiemannianMetric | WindowedMetric | None = None
        self._leg_metric: geo.IsotropicMetric | geo.RiemannianMetric | WindowedMetric | None = None
        self.metric_key: Hashable | None = None
        self._legs: OrderedDict[Hashable, Leg] = OrderedDict()
        self._lock = threading.Lock()
        self._order: list[int] = []
        self._waypoints: dict[int, np.ndarray] = {}
        self.current: int | None = None
        self._next_id = 1
        self._undo: list[_State] = []
        self._redo: list[_State] = []
        self.legs_computed = 0  # legs traced so far (cache misses)
        if metric is not None:
            self.set_metric(metric, metric_key)

    # ---- metric ------------------------------------------------------------------------

    def set_metric(
        self, metric: geo.IsotropicMetric | geo.RiemannianMetric | WindowedMetric, key: Hashable | None = None
    ) -> None:
        """Trace on ``metric`` from now on; legs of other metrics stay cached under their key.

        Raises
        ------
        ValueError
            The metric's number of axes differs from the session's.
        """
        if metric.ndim != self.ndim:
            raise ValueError(f"metric: expected a {self.ndim}D metric, got {metric.ndim}D (shape {metric.shape})")
        self.metric = metric
        self.metric_key = id(metric) if key is None else key
        # legs march on one radius-free copy (its stencils built once): the radii are sampled
        # for a whole trace in path(), so a leg neither carries them nor warns about them;
        # a windowed metric (never held whole) gives each leg its window's radii instead
        self._leg_metric = metric if isinstance(metric, WindowedMetric) else metric.without_radius()

    @property
    def shape(self) -> tuple[int, ...] | None:
        """Grid shape of the metric, or None before one is set."""
        return None if self.metric is None else self.metric.shape

    # ---- traces and waypoints (undoable edits) -----------------------------------------

    @property
    def traces(self) -> list[int]:
        """Trace ids, oldest first."""
        return list(self._order)

    def waypoints(self, trace: int | None = None) -> np.ndarray:
        """Waypoints of a trace (default: the current one), shape (k, ndim), read-only."""
        t = self._trace(trace)
        return self._waypoints[t]

    def all_waypoints(self) -> tuple[np.ndarray, np.ndarray]:
        """Every waypoint, traces in order, and the trace id of each: ``(points, ids)``."""
        pts = [self._waypoints[t] for t in self._order]
        ids = [np.full(len(self._waypoints[t]), t) for t in self._order]
        if not pts:
            return np.zeros((0, self.ndim)), np.zeros(0, dtype=int)
        return np.concatenate(pts).reshape(-1, self.ndim), np.concatenate(ids).astype(int)

    def new_trace(self) -> int:
        """Start an empty trace and make it current; returns its id."""
        self._push()
        return self._create_trace()

    def _create_trace(self) -> int:
        t = self._next_id
        self._next_id += 1
        self._order.append(t)
        self._waypoints[t] = _frozen(np.zeros((0, self.ndim)))
        self.current = t
        return t

    def select(self, trace: int) -> None:
        """Make ``trace`` the current one (not an edit: not in the history)."""
        self.current = self._trace(trace)

    def finish(self) -> None:
        """Finish the current trace: the next waypoint starts a new one (not an edit)."""
        self.current = None

    def delete_trace(self, trace: int | None = None) -> None:
        """Remove a trace (default: the current one)."""
        t = self._trace(trace)
        self._push()
        self._order.remove(t)
        del self._waypoints[t]
        if self.current == t:
            self.current = self._order[-1] if self._order else None

    def add_waypoint(self, point: Iterable[float], *, trace: int | None = None, index: int | None = None) -> np.ndarray:
        """Add a waypoint (index coordinates) at the end of a trace, or before ``index``.

        A new trace is started when there is none. Returns the point stored (snapped).
        """
        p = self._prepare(point)
        before = self._snapshot()
        if trace is None and self.current is None:
            self._create_trace()  # starting the trace is part of this edit
        t = self._trace(trace)
        wp = self._waypoints[t]
        k = len(wp) if index is None else int(index)
        if not 0 <= k <= len(wp):
            self._restore(before)
            raise IndexError(f"index: expected 0..{len(wp)}, got {index}")
        self._push(before)
        self._waypoints[t] = _frozen(np.insert(wp, k, p, axis=0))
        self.current = t
        return p

    def remove_waypoint(self, index: int = -1, *, trace: int | None = None) -> None:
        """Remove a waypoint of a trace (default: the last one of the current trace)."""
        t = self._trace(trace)
        wp = self._waypoints[t]
        if not -len(wp) <= index < len(wp):
            raise IndexError(f"index: trace {t} has {len(wp)} waypoint(s), got {index}")
        self._push()
        self._waypoints[t] = _frozen(np.delete(wp, index, axis=0))

    def move_waypoint(self, index: int, point: Iterable[float], *, trace: int | None = None) -> np.ndarray:
        """Move a waypoint; returns the point stored (snapped)."""
        t = self._trace(trace)
        wp = self._waypoints[t]
        if not -len(wp) <= index < len(wp):
            raise IndexError(f"index: trace {t} has {len(wp)} waypoint(s), got {index}")
        p = self._prepare(point)
        self._push()
        new = np.array(wp)
        new[index] = p
        self._waypoints[t] = _frozen(new)
        return p

    # ---- history -----------------------------------------------------------------------

    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)

    def undo(self) -> bool:
        """Undo the last edit; False when there is nothing to undo."""
        if not self._undo:
            return False
        self._redo.append(self._snapshot())
        self._restore(self._undo.pop())
        return True

    def redo(self) -> bool:
        """Redo the last undone edit; False when there is nothing to redo."""
        if not self._redo:
            return False
        self._undo.append(self._snapshot())
        self._restore(self._redo.pop())
        return True

    # ---- legs and paths ----------------------------------------------------------------

    def leg_key(self, a: np.ndarray, b: np.ndarray) -> Hashable:
        """Cache key of the leg from a to b under the current metric and options."""
        ka = tuple(np.round(np.asarray(a, dtype=float), _ROUND).tolist())
        kb = tuple(np.round(np.asarray(b, dtype=float), _ROUND).tolist())
        return (self.metric_key, self.order, self.roi, self.heuristic, ka, kb)

    def cached_leg(self, a: np.ndarray, b: np.ndarray) -> Leg | None:
        """The cached leg, or None."""
        with self._lock:
            return self._legs.get(self.leg_key(a, b))

    def pending_legs(self, trace: int | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
        """Legs not yet traced, of one trace or (``trace=None``) of all; the current
        trace's come first (the user is looking at it)."""
        traces = [self._trace(trace)] if trace is not None else sorted(self._order, key=lambda t: t != self.current)
        out: list[tuple[np.ndarray, np.ndarray]] = []
        seen: set[Hashable] = set()
        for t in traces:
            wp = self._waypoints[t]
            for a, b in itertools.pairwise(wp):
                k = self.leg_key(a, b)
                if k not in seen and self.cached_leg(a, b) is None:
                    seen.add(k)
                    out.append((a, b))
        return out

    def leg_box_size(self, a: np.ndarray, b: np.ndarray) -> int:
        """Grid points the first march of a leg visits at most: its crop box (``roi``, as
        :func:`geodesia.minimal_path` draws it) or the whole grid. A cheap estimate of the
        leg's cost, to trace small legs at once and large ones in a worker.

        Examples
        --------
        >>> import numpy as np, geodesia
        >>> s = TracingSession(geodesia.IsotropicMetric(np.ones((100, 100))))
        >>> s.leg_box_size(np.array([50.0, 10.0]), np.array([50.0, 30.0]))
        1551
        """
        if self.metric is None:
            raise RuntimeError("no metric yet: set one with set_metric() before tracing")
        shape = np.asarray(self.metric.shape)
        # a windowed metric's first read of a box filters tiles with their halo: the worker's job
        if self.roi is None or isinstance(self.metric, WindowedMetric):
            return int(np.prod(shape))
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        margin = max(16.0, 0.5 * float(np.max(np.abs(a - b)))) if self.roi == "auto" else float(self.roi)
        lo = np.maximum(np.floor(np.minimum(a, b) - margin), 0)
        hi = np.minimum(np.ceil(np.maximum(a, b) + margin) + 1, shape)
        return int(np.prod(hi - lo))

    def compute_leg(self, a: np.ndarray, b: np.ndarray, progress: Callable[[float], None] | None = None) -> Leg:
        """The leg from a to b, from the cache or traced now (safe to call from a worker).

        ``progress`` is called during the march with the fraction done; an exception it
        raises stops the march and propagates (how Cancel stops a long leg).

        Raises
        ------
        RuntimeError
            No metric is set.
        ValueError
            From :func:`geodesia.grid.trace_leg`: a point in a wall, unreachable, or outside.
        """
        metric, key = self._leg_metric, self.leg_key(a, b)
        if metric is None:
            raise RuntimeError("no metric yet: set one with set_metric() before tracing")
        with self._lock:
            leg = self._legs.get(key)
            if leg is not None:
                self._legs.move_to_end(key)
                return leg
        path = trace_leg(
            metric, a, b, order=self.order, roi=self.roi, heuristic=self.heuristic,
            progress=progress if not self.heuristic else None,
        )
        radii = None if path.radii is None else _frozen(path.radii)
        leg = Leg(_frozen(path.points), float(path.geodesic_length), radii if isinstance(metric, WindowedMetric) else None)
        with self._lock:
            self._legs[key] = leg
            self.legs_computed += 1
            while len(self._legs) > self.max_legs:
                self._legs.popitem(last=False)
        return leg

    def path(self, trace: int | None = None, *, compute: bool = True) -> geo.Path | None:
        """The centreline of a trace as a :class:`geodesia.Path`.

        Parameters
        ----------
        trace : int, optional
            Default: the current trace.
        compute : bool
            Trace missing legs now (in the calling thread). With False, a trace with a
            missing leg gives None.

        Returns
        -------
        geodesia.Path or None
            None for fewer than two waypoints (or missing legs with ``compute=False``).
            ``radii`` come from the metric's radius map (vesselness), ``waypoints`` index
            the clicked points in ``points``.
        """
        t = self._trace(trace)
        wp = self._waypoints[t]
        if len(wp) < 2 or self.metric is None:
            return None
        legs = []
        for a, b in itertools.pairwise(wp):
            leg = self.compute_leg(a, b) if compute else self.cached_leg(a, b)
            if leg is None:
                return None
            legs.append(leg)
        pts = np.concatenate([leg.points if i == 0 else leg.points[1:] for i, leg in enumerate(legs)])
        way = np.r_[0, np.cumsum([len(leg.points) - 1 for leg in legs])]
        total = float(sum(leg.geodesic_length for leg in legs))
        if isinstance(self.metric, WindowedMetric):
            parts = [leg.radii if i == 0 else leg.radii[1:] for i, leg in enumerate(legs) if leg.radii is not None]
            radii = np.concatenate(parts) if len(parts) == len(legs) else None
        else:
            radius = self.metric.radius
            radii = None if radius is None else ndimage.map_coordinates(radius, pts.T, order=1, mode="nearest")
        return geo.Path(pts, self.metric.grid, total, radii, way.astype(np.int64))

    def paths(self, *, compute: bool = False) -> dict[int, geo.Path]:
        """The paths of every trace that has one (see :meth:`path`), by trace id."""
        out = {}
        for t in self._order:
            p = self.path(t, compute=compute)
            if p is not None:
                out[t] = p
        return out

    # ---- internals ---------------------------------------------------------------------

    def _trace(self, trace: int | None) -> int:
        t = self.current if trace is None else int(trace)
        if t is None:
            raise ValueError("trace: there is no trace yet; start one with new_trace()")
        if t not in self._waypoints:
            raise ValueError(f"trace: no trace {t} (traces: {self._order})")
        return t

    def _prepare(self, point: Iterable[float]) -> np.ndarray:
        p = np.asarray(point, dtype=np.float64).reshape(-1)
        if p.shape != (self.ndim,) or not np.all(np.isfinite(p)):
            raise ValueError(f"point: expected {self.ndim} finite index coordinates, got {np.asarray(point).tolist()}")
        shape = self.shape
        if shape is not None:
            if np.any(p < -0.5) or np.any(p > np.asarray(shape) - 0.5):
                raise ValueError(f"point: {np.round(p, 2).tolist()} lies outside the image (shape {shape})")
            p = np.clip(p, 0, np.asarray(shape) - 1)
            if self.snap > 0:
                p = snap_points(self.metric, p[None], self.snap)[0]
        return _frozen(p)

    def _snapshot(self) -> _State:
        return _State(tuple(self._order), tuple(self._waypoints.items()), self.current, self._next_id)

    def _restore(self, s: _State) -> None:
        self._order = list(s.order)
        self._waypoints = s.as_dict()
        self.current = s.current
        self._next_id = s.next_id

    def _push(self, state: _State | None = None) -> None:
        self._undo.append(self._snapshot() if state is None else state)
        del self._undo[: -self.history]
        self._redo.clear()
