"""Fast marching and the iterative scheme on grids, isotropic and Riemannian.

:func:`march_grid` is the grid backend of :func:`geodesia.march`: it checks what only a
grid has (seed points, targets, the mask), lays out the solver's grid (ghost cells for a
Riemannian metric with ``edges="extend"``) and calls the core with caller-allocated outputs.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from .._result import State
from .._solve import THREAD_MIN_SIZE, MarchOptions, run_solve
from .._validate import as_mask, as_points, as_values
from .backtracking import tensor_unit
from .domain import cell_corners
from .front import Front
from .metric import GridMetric, IsotropicMetric
from .riemannian import RiemannianMetric

__all__ = ["core_metric", "grid_factoring", "grid_seeds", "isolated_point_sources", "march_grid", "target_indices"]


def march_grid(
    metric: GridMetric, seeds: object, options: MarchOptions, *, seed_values: object = None, targets: object = None,
    mask: object = None,
) -> Front:
    """Geodesic distance on a grid; see :func:`geodesia.march` for the arguments.

    Examples
    --------
    >>> import numpy as np
    >>> f = march_grid(IsotropicMetric(np.ones((5, 5))), [[0, 0]], MarchOptions())
    >>> bool(abs(f.distance[4, 4] - np.hypot(4, 4)) < 1e-12)
    True
    """
    if isinstance(metric, RiemannianMetric):
        return _march_riemann(metric, seeds, options, seed_values, targets, mask)
    if not isinstance(metric, IsotropicMetric):
        raise TypeError(f"metric: expected an IsotropicMetric or a RiemannianMetric, got {type(metric).__name__}")
    shape = metric.shape
    order = 2 if options.order is None else options.order
    pts, values = grid_seeds(seeds, seed_values, shape)
    factoring = grid_factoring(options, pts, values)
    mask8 = as_mask(mask, shape)
    tgt = target_indices(targets, shape)
    distance = np.empty(shape)
    labels = np.empty(shape, dtype=np.int32) if options.labels else None
    state = np.empty(shape, dtype=np.uint8)

    def solve(progress: object) -> dict:
        return _core.march_isotropic(
            cost=metric.cost, spacing=np.asarray(metric.spacing, dtype=np.float64), seeds=pts, seed_values=values,
            mask=mask8, targets=tgt, distance=distance, labels=labels, state=state, order=order, factoring=factoring,
            max_distance=options.max_distance, iterative=options.iterative, tol=options.tol,
            max_sweeps=options.max_sweeps, bucket_width=options.bucket_width or 0.0, progress=progress,
        )

    info = run_solve(solve, options.progress, options.method, big=state.size >= THREAD_MIN_SIZE)
    return Front(
        distance=distance, labels=labels, state=state, metric=metric, seeds=pts, seed_values=values,
        order=order, method=options.method, stop=info["stop"], accepted=int(info["accepted"]), sweeps=int(info["sweeps"]),
        residual=float(info["residual"]),
    )


def _march_riemann(
    m: RiemannianMetric, seeds: object, options: MarchOptions, seed_values: object, targets: object, mask: object
) -> Front:
    """Fast marching or sweeps with Selling stencils, on the grid inside its ghost cells.

    Large grids and solves with ``progress`` run in a worker thread, as for the isotropic
    solver (Ctrl-C stops them); the stencils are built there on the first march.
    """
    if options.bucket_width is not None:
        raise ValueError("bucket_width: not available for a RiemannianMetric (order 1 or 2, no bucket_width)")
    order = 2 if options.order is None else options.order
    if options.iterative and order == 2:
        raise ValueError(
            "order: the iterative scheme with a RiemannianMetric solves order 1 only (at order 2 its sweeps can "
            "settle on another fixed point than fast marching's on rough tensor fields); use order=1, or "
            "method='fast_marching'"
        )
    pts, values = grid_seeds(seeds, seed_values, m.shape)
    factoring = grid_factoring(options, pts, values)
    walls = as_mask(mask, m.shape)
    target_idx = target_indices(targets, m.shape)
    core, unit = core_metric(m)
    # the solver's grid: with edges="extend", the grid inside a margin of ghost cells
    pad = core.ghost_cells()
    shape = tuple(n + a + b for n, (a, b) in zip(m.shape, pad, strict=True))
    lo = np.array([a for a, _ in pad])
    padded = shape != m.shape
    if padded:
        pts = pts + lo
        if walls is not None:  # walls at an edge go on through the ghost cells
            walls = np.ascontiguousarray(np.pad(walls, pad, mode="edge"))
        if target_idx.size:
            coords = np.unravel_index(target_idx, m.shape)
            target_idx = np.ravel_multi_index(tuple(c + a for c, a in zip(coords, lo, strict=True)), shape)
    distance = np.empty(shape)
    state = np.empty(shape, dtype=np.uint8)
    labels = np.empty(shape, dtype=np.int32) if options.labels else None

    def solve(progress: object) -> dict:
        return _core.march_riemann(
            stencils=core.stencil_set, tensors=core.tensors, seeds=pts, seed_values=values / unit, mask=walls,
            targets=np.ascontiguousarray(target_idx, dtype=np.int64), distance=distance, labels=labels, state=state,
            order=order, factoring=factoring, max_distance=options.max_distance / unit, iterative=options.iterative,
            tol=options.tol, max_sweeps=options.max_sweeps, progress=progress,
        )

    info = run_solve(solve, options.progress, options.method, big=distance.size >= THREAD_MIN_SIZE)
    if unit != 1.0:
        distance *= unit
    accepted = int(info["accepted"])
    if padded:
        inner = tuple(slice(a, a + n) for a, n in zip(lo, m.shape, strict=True))
        distance, state = np.ascontiguousarray(distance[inner]), np.ascontiguousarray(state[inner])
        labels = None if labels is None else np.ascontiguousarray(labels[inner])
        accepted = int(np.count_nonzero(state == State.ACCEPTED))
    return Front(
        distance=distance, labels=labels, state=state, metric=m, seeds=pts - lo, seed_values=values, order=order,
        method=options.method, stop=info["stop"], accepted=accepted, sweeps=int(info["sweeps"]),
        residual=float(info["residual"]),
    )


def core_metric(m: RiemannianMetric) -> tuple[RiemannianMetric, float]:
    """The metric the core marches on and its unit of distance: ``m`` itself, or ``m``
    with its tensors divided by ``unit**2`` (:func:`tensor_unit`), distances in ``unit``."""
    unit = tensor_unit(m.tensors)
    if unit == 1.0:
        return m, 1.0
    return RiemannianMetric(m.tensors / unit**2, m.spacing, max_anisotropy=math.inf, edges=m.edges), unit


def grid_seeds(seeds: object, seed_values: object, shape: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Seed points (index coordinates, a boolean region allowed) and their values, checked."""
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


def grid_factoring(options: MarchOptions, pts: np.ndarray, values: np.ndarray) -> bool:
    """Whether the march factors its sources: ``options.factoring``, by default on for
    isolated point sources (:func:`isolated_point_sources`). The iterative scheme solves the
    unfactored system only: where the factored update is not causal it hands over to the
    plain one, and Gauss-Seidel sweeps then settle on another fixed point than fast marching
    (0.2 off at a corner next to a sub-voxel seed of a constant cost), so it is off by default
    there and ``factoring=True`` is refused."""
    if options.iterative:
        if options.factoring:
            raise ValueError(
                "factoring: the iterative scheme solves the unfactored system only (the factored one has several "
                "fixed points where its update is not causal); use factoring=False, or method='fast_marching'"
            )
        return False
    return isolated_point_sources(pts, values) if options.factoring is None else options.factoring


def isolated_point_sources(pts: np.ndarray, values: np.ndarray) -> bool:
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


def target_indices(targets: object, shape: tuple[int, ...]) -> np.ndarray:
    """Flat indices of the grid points around each target (its cell's corners)."""
    if targets is None:
        return np.empty(0, dtype=np.int64)
    corners, weights = cell_corners(as_points("targets", targets, shape), shape)
    idx = np.ravel_multi_index(tuple(corners[weights > 0].T), shape)
    return np.ascontiguousarray(np.unique(idx), dtype=np.int64)
