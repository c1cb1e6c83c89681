"""Eikonal solvers on grids: fast marching and the iterative (Gauss-Seidel) scheme."""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures import TimeoutError as FuturesTimeout
from typing import Literal

import numpy as np

from . import _core
from ._validate import as_cost, as_mask, as_points, as_spacing, as_values, cell_corners
from .front import Front, State
from .mesh_march import MeshMetric, march_mesh
from .metrics import IsotropicMetric, RiemannianMetric
from .trimesh import TriMesh

__all__ = ["march"]

_METHODS = ("fast_marching", "iterative")
_THREAD_MIN_SIZE = 1 << 20  # grids this large run in a worker thread (Ctrl-C, progress)


def _print_progress(value: float, method: str) -> None:
    text = f"{100 * value:5.1f} %" if method == "fast_marching" else f"{int(value)} sweeps"
    print(f"\rgeodesia.march: {text}", end="", file=sys.stderr, flush=True)


def _run(progress: object, method: str, solve: Callable, *args: object, big: bool) -> tuple:
    """Run a core solve; in a worker thread when it is big or reports progress.

    The waiting thread wakes up ten times a second to report progress and to turn Ctrl-C,
    or an exception raised by the progress callable, into a cancellation that the core
    honours within a few milliseconds; the exception then propagates.
    """
    if progress is not None and progress is not False and progress is not True and not callable(progress):
        raise TypeError(f"progress: expected a bool or a callable, got {type(progress).__name__}")
    if not big and not progress:
        return solve(*args)
    handle = _core.Progress()
    report = (lambda v: _print_progress(v, method)) if progress is True else (progress or None)
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="geodesia-march") as pool:
        future = pool.submit(solve, *args, handle)
        try:
            while True:
                try:
                    result = future.result(timeout=0.1)
                    break
                except FuturesTimeout:
                    if report:
                        total = handle.total
                        report(handle.done / total if total else float(handle.done))
        except BaseException:  # Ctrl-C, or the progress callable raised: stop the core first
            handle.cancel()
            try:
                future.result()
            except _core.Cancelled:
                pass
            raise
    if report:
        report(1.0 if method == "fast_marching" else float(result[2]["sweeps"]))
        if progress is True:
            print(file=sys.stderr)
    return result


def _as_metric(metric: object, spacing: object) -> IsotropicMetric | RiemannianMetric:
    if isinstance(metric, IsotropicMetric | RiemannianMetric):
        if spacing is not None and as_spacing(spacing, metric.ndim) != metric.spacing:
            raise ValueError(
                f"spacing: {spacing!r} conflicts with the metric's spacing {metric.spacing}; "
                "pass one or the other"
            )
        return metric
    if metric is None or isinstance(metric, str | bytes | dict):
        raise TypeError(f"metric: expected a cost array or an IsotropicMetric, got {type(metric).__name__}")
    return IsotropicMetric(as_cost(metric), spacing)


def _seeds(seeds: object, seed_values: object, shape: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    try:
        arr = np.asarray(seeds)
    except Exception as exc:  # ragged lists and the like
        raise TypeError(f"seeds: cannot be converted to an array ({exc})") from None
    if arr.dtype == bool:  # a region: every True point is a seed
        if arr.shape != shape:
            raise ValueError(f"seeds: a boolean seed mask must have the grid shape {shape}, got {arr.shape}")
        pts = np.argwhere(arr).astype(np.float64)
        if len(pts) == 0:
            raise ValueError("seeds: the boolean seed mask selects no point")
        if seed_values is not None and np.shape(seed_values) == shape:
            seed_values = np.asarray(seed_values, dtype=np.float64)[arr]
    else:
        pts = as_points("seeds", arr, shape)
    if len(pts) >= 2**31 - 1:
        raise ValueError(f"seeds: at most 2**31 - 2 seeds are supported, got {len(pts)}")
    values = as_values("seed_values", 0.0 if seed_values is None else seed_values, len(pts))
    return np.ascontiguousarray(pts), values


def _check_stopping(max_distance: object, tol: object, max_sweeps: object) -> float:
    """Validate the stopping arguments; returns max_distance as a float."""
    if isinstance(max_distance, str | bytes | bool) or not np.isscalar(max_distance):
        raise TypeError(f"max_distance: expected a number, got {type(max_distance).__name__}")
    try:
        value = float(max_distance)
    except (TypeError, ValueError):
        raise TypeError(f"max_distance: expected a number, got {type(max_distance).__name__}") from None
    if math.isnan(value) or value < 0:
        raise ValueError(f"max_distance: expected a number >= 0, got {value}")
    if not (isinstance(tol, int | float) and tol >= 0):
        raise ValueError(f"tol: expected a number >= 0, got {tol!r}")
    if isinstance(max_sweeps, bool) or not isinstance(max_sweeps, int | np.integer) or max_sweeps < 1:
        raise ValueError(f"max_sweeps: expected an integer >= 1, got {max_sweeps!r}")
    return value


def _isolated_point_sources(pts: np.ndarray, values: np.ndarray) -> bool:
    """True when the seeds look like point sources: equal values, >= 4 cells apart.

    More than 50,000 seeds are taken for a region (and spare the neighbour search).
    """
    if np.any(values != values[0]) or len(pts) > 50_000:
        return False
    if len(pts) == 1:
        return True
    if len(pts) <= 256:  # pairwise, sparing the import of scipy.spatial (~0.15 s)
        d2 = np.sum((pts[:, None, :] - pts[None, :, :]) ** 2, axis=-1)
        np.fill_diagonal(d2, np.inf)
        return bool(d2.min() >= 16.0)
    from scipy.spatial import cKDTree

    nearest, _ = cKDTree(pts).query(pts, k=2)
    return bool(nearest[:, 1].min() >= 4.0)


def _target_indices(targets: object, shape: tuple[int, ...]) -> np.ndarray:
    """Flat indices of the grid points around each target (its cell's corners)."""
    if targets is None:
        return np.empty(0, dtype=np.int64)
    corners, weights = cell_corners(as_points("targets", targets, shape), shape)
    idx = np.ravel_multi_index(tuple(corners[weights > 0].T), shape)
    return np.ascontiguousarray(np.unique(idx), dtype=np.int64)


def march(
    metric: np.ndarray | IsotropicMetric | RiemannianMetric | TriMesh | MeshMetric,
    seeds: object,
    *,
    spacing: object = None,
    order: int | None = None,
    seed_values: object = None,
    labels: bool = False,
    targets: object = None,
    max_distance: float = math.inf,
    mask: object = None,
    factoring: bool | None = None,
    method: Literal["fast_marching", "iterative"] = "fast_marching",
    tol: float = 1e-12,
    max_sweeps: int = 1_000,
    bucket_width: float | None = None,
    progress: bool | Callable[[float], None] | None = None,
) -> Front:
    """Geodesic distance from seeds: solve ``|grad u| = W`` on a 1-, 2- or 3-D grid.

    Parameters
    ----------
    metric : array_like, IsotropicMetric or RiemannianMetric
        Cost ``W > 0`` per grid point (travel time per unit length; speed is ``1/W``).
        ``inf`` marks walls. NaN, zero or negative values are errors. A
        :class:`RiemannianMetric` (a tensor field) is marched with Selling's adaptive
        stencils (no ``bucket_width`` there).
    seeds : array_like, shape (n, ndim) or (ndim,), or boolean array of the grid shape
        Seed positions in index coordinates (numpy axis order), anywhere in the domain,
        sub-voxel positions included: the grid points of the cell around a seed get the
        exact value of a point source. A boolean array makes every True point a seed.
    spacing : float or sequence of float, optional
        Physical spacing per axis (default 1); taken from ``metric`` when it is an
        :class:`IsotropicMetric`.
    order : {1, 2}, optional
        Order of the upwind finite differences (default 2).
    seed_values : float or array_like, optional
        Initial distance of each seed (default 0), e.g. to restart a front or to seed
        from a curve or region with known values. With a boolean ``seeds`` array it may
        have the grid shape.
    labels : bool
        Also compute :attr:`Front.labels`, the index of the nearest seed.
    targets : array_like, shape (m, ndim), optional
        Stop as soon as the distance is final at every target (all grid points of the
        cell around each target are accepted).
    max_distance : float
        Stop once the front passes this distance; points beyond it stay ``inf``.
    mask : array_like of bool, optional
        True where the front may travel; points outside are walls.
    factoring : bool, optional
        Source factoring (``u = u0 + tau`` with ``u0`` the distance of the cost frozen at
        the seed): exact for constant cost, and keeps order 2 near point sources. Where
        the factored update would not be causal (a cost that jumps next to the seed) the
        plain update is used. Default: on for point sources (equal seed values, seeds
        at least 4 cells apart), off otherwise (fronts restarted or seeded from a region).
    method : {"fast_marching", "iterative"}
        Fast marching (single pass, ``O(N log N)``), or Gauss-Seidel sweeps of the fixed
        point ``U = Gamma(U)`` with the same local update (a cross-check; it ignores
        ``targets`` and applies ``max_distance`` at the end).
    tol, max_sweeps
        Convergence test of the iterative method: it stops after ``2**ndim`` sweeps in a
        row change no value by more than ``tol * (1 + |u|)``, or after ``max_sweeps``.
    bucket_width : float, optional
        Use the untidy bucket queue of Yatziv et al. (2006) instead of the exact queue:
        buckets ``bucket_width * min(cost) * min(spacing)`` wide, ``O(1)`` per operation,
        at the price of an extra error of about the bucket width (measured in
        ``benchmarks/RESULTS.md``). Default: exact ordering.
    progress : bool or callable, optional
        Report progress of long solves: ``True`` prints a percentage to stderr, a callable
        is called with the fraction done (fast marching) or the sweep count (iterative)
        about ten times a second, from the calling thread; if it raises, the solve stops
        within milliseconds and the exception propagates (a way to cancel from a GUI).
        Large grids (and any solve with ``progress``) run in a worker thread so that Ctrl-C
        stops them promptly.

    Returns
    -------
    Front
        ``distance``, ``labels``, ``state`` and what path extraction needs.

    Raises
    ------
    TypeError
        Non-numeric ``metric``, ``seeds``, ``spacing`` or non-boolean ``mask``.
    ValueError
        Bad values or shapes; the message names the argument, the count and the first
        offending index.

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> front = geodesia.march(np.ones((64, 64)), [[31.5, 20.25]], spacing=(0.5, 1.0))
    >>> d = front.distance[31, 40]   # exact: |(31 - 31.5) * 0.5, 40 - 20.25|
    >>> bool(abs(d - np.hypot(0.25, 19.75)) < 1e-9)
    True
    """
    if isinstance(metric, TriMesh | MeshMetric):  # triangle meshes: see geodesia.mesh_march
        return march_mesh(metric, seeds, spacing=spacing, order=order, seed_values=seed_values, labels=labels, targets=targets,
                          max_distance=max_distance, mask=mask, factoring=factoring, method=method, tol=tol,
                          max_sweeps=max_sweeps, bucket_width=bucket_width, progress=progress)  # fmt: skip
    m = _as_metric(metric, spacing)
    shape = m.shape
    if isinstance(m, RiemannianMetric):
        return _march_riemann(
            m, seeds, order, seed_values, labels, targets, max_distance, mask, factoring, method, bucket_width, tol,
            max_sweeps, progress,
        )
    order = 2 if order is None else order
    if order not in (1, 2) or isinstance(order, bool):
        raise ValueError(f"order: expected 1 or 2, got {order!r}")
    if method not in _METHODS:
        raise ValueError(f"method: expected one of {_METHODS}, got {method!r}")
    max_distance = _check_stopping(max_distance, tol, max_sweeps)
    if bucket_width is not None:
        try:
            bucket_width = float(bucket_width)
        except (TypeError, ValueError):
            raise TypeError(f"bucket_width: expected a number, got {type(bucket_width).__name__}") from None
        if not (math.isfinite(bucket_width) and bucket_width > 0):
            raise ValueError(f"bucket_width: expected a finite number > 0, got {bucket_width}")
    pts, values = _seeds(seeds, seed_values, shape)
    if factoring is None:
        factoring = _isolated_point_sources(pts, values)
    mask8 = as_mask(mask, shape)
    tgt = _target_indices(targets, shape)

    state = np.empty(shape, dtype=np.uint8)
    distance, lab, info = _run(
        progress,
        method,
        _core.march_isotropic,
        m.cost,
        np.asarray(m.spacing, dtype=np.float64),
        pts,
        values,
        mask8,
        tgt,
        state,
        bool(labels),
        int(order),
        bool(factoring),
        max_distance,
        method == "iterative",
        float(tol),
        int(max_sweeps),
        0.0 if bucket_width is None else bucket_width,
        big=state.size >= _THREAD_MIN_SIZE,
    )
    return Front(
        distance=distance,
        labels=lab,
        state=state,
        metric=m,
        seeds=pts,
        seed_values=values,
        order=int(order),
        method=method,
        stop=info["stop"],
        accepted=int(info["accepted"]),
        sweeps=int(info["sweeps"]),
        residual=float(info["residual"]),
    )


def _march_riemann(
    m: RiemannianMetric,
    seeds: object,
    order: int | None,
    seed_values: object,
    labels: bool,
    targets: object,
    max_distance: float,
    mask: object,
    factoring: bool | None,
    method: str,
    bucket_width: float | None,
    tol: float,
    max_sweeps: int,
    progress: object = None,
) -> Front:
    """Fast marching or sweeps with Selling stencils: the Riemannian solver.

    Large grids and solves with ``progress`` run in a worker thread, as for the isotropic
    solver (Ctrl-C stops them); the stencils are built there on the first march.
    """
    unsupported = {
        "order": order not in (None, 1, 2) or isinstance(order, bool),
        "method": method not in _METHODS,
        "bucket_width": bucket_width is not None,
    }
    for name, bad in unsupported.items():
        if bad:
            raise ValueError(f"{name}: not available for a RiemannianMetric (order 1 or 2, no bucket_width)")
    max_distance = _check_stopping(max_distance, tol, max_sweeps)
    pts, values = _seeds(seeds, seed_values, m.shape)
    if factoring is None:
        factoring = _isolated_point_sources(pts, values)
    walls = as_mask(mask, m.shape)
    target_idx = _target_indices(targets, m.shape)
    # the solver's grid: with edges="extend", the grid inside a margin of ghost cells
    pad = m.ghost_cells()
    shape = tuple(n + a + b for n, (a, b) in zip(m.shape, pad, strict=True))
    lo = np.array([a for a, _ in pad])
    inner = tuple(slice(a, a + n) for a, n in zip(lo, m.shape, strict=True))
    if shape != m.shape:
        pts = pts + lo
        if walls is not None:  # walls at an edge go on through the ghost cells
            walls = np.ascontiguousarray(np.pad(walls, pad, mode="edge"))
        if target_idx.size:
            coords = np.unravel_index(target_idx, m.shape)
            target_idx = np.ravel_multi_index(tuple(c + a for c, a in zip(coords, lo, strict=True)), shape)
    distance = np.empty(shape)
    state = np.empty(shape, dtype=np.uint8)
    lab = np.empty(shape, dtype=np.int32) if labels else None

    def solve(*args: object) -> tuple:
        accepted, stop, sweeps = _core.march_riemann(m.precompute()._stencils, *args)
        return accepted, stop, {"sweeps": sweeps}  # the shape _run reports from

    accepted, stop, info = _run(
        progress, method, solve, m.tensors, pts, values, np.ascontiguousarray(target_idx, dtype=np.int64), walls,
        distance, lab, state, max_distance, bool(factoring), 2 if order is None else int(order),
        method == "iterative", float(tol), int(max_sweeps), big=distance.size >= _THREAD_MIN_SIZE,
    )
    if shape != m.shape:
        distance, state = np.ascontiguousarray(distance[inner]), np.ascontiguousarray(state[inner])
        lab = None if lab is None else np.ascontiguousarray(lab[inner])
        accepted = int(np.count_nonzero(state == State.ACCEPTED))
    return Front(
        distance=distance, labels=lab, state=state, metric=m, seeds=pts - lo, seed_values=values,
        order=2 if order is None else int(order), method=method, stop=stop, accepted=int(accepted),
        sweeps=int(info["sweeps"]),
    )
