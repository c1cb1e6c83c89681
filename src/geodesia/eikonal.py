"""The eikonal entry point: :func:`march` checks the options once and hands them to the
grid backend (:mod:`geodesia.grid.march`) or the mesh backend (:mod:`geodesia.mesh.march`)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Literal

import numpy as np

from ._solve import MarchOptions
from .grid.front import Front
from .grid.march import march_grid
from .grid.metric import GridMetric, as_grid_metric
from .grid.window import WindowedMetric
from .grid.window_march import march_windowed
from .mesh.front import MeshFront
from .mesh.march import march_mesh
from .mesh.metric import MeshMetric
from .mesh.trimesh import TriMesh

__all__ = ["march"]


def march(
    metric: np.ndarray | GridMetric | WindowedMetric | TriMesh | MeshMetric,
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
) -> Front | MeshFront:
    """Geodesic distance from seeds: solve ``|grad u| = W`` on a 1-, 2- or 3-D grid.

    Parameters
    ----------
    metric : array_like, IsotropicMetric, RiemannianMetric, WindowedMetric, TriMesh or MeshMetric
        Cost ``W > 0`` per grid point (travel time per unit length; speed is ``1/W``).
        ``inf`` marks walls. NaN, zero or negative values are errors. A
        :class:`RiemannianMetric` (a tensor field) is marched with Selling's adaptive
        stencils (no ``bucket_width`` there). A :class:`TriMesh` or :class:`MeshMetric`
        is marched on the surface: see :func:`geodesia.mesh.march_mesh` for what differs
        there (vertex seeds and targets, first order). A
        :class:`~geodesia.grid.window.WindowedMetric` (the lazy vesselness of a volume
        larger than memory) is marched in a box that grows until the front stops inside it,
        so it needs ``targets`` or a finite ``max_distance``; the front then covers that box
        (``front.box``; see :func:`geodesia.grid.window_march.march_windowed`).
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
        On grids the iterative method solves the unfactored scheme only: off by default
        there, and ``factoring=True`` with it is a ``ValueError``.
    method : {"fast_marching", "iterative"}
        Fast marching (single pass, ``O(N log N)``), or Gauss-Seidel sweeps of the fixed
        point ``U = Gamma(U)`` with the same local update (a cross-check; it ignores
        ``targets`` and applies ``max_distance`` at the end). On grids it solves the
        unfactored scheme, and with a :class:`RiemannianMetric` order 1 only: at order 2
        its sweeps can settle on another fixed point than fast marching's on a rough
        tensor field (largest relative difference per 11 x 13 random field: median 1e-3
        to 3e-3, up to 0.1), so ``order=2`` (the default) with it is a ``ValueError``.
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
        Large grids (and any solve with ``progress``) run in a worker thread; smaller ones
        run in the calling thread and look for a pending Ctrl-C every 100 ms: either way
        Ctrl-C stops a solve promptly.

    Returns
    -------
    Front or MeshFront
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
    options = MarchOptions(
        order=order, labels=labels, max_distance=max_distance, factoring=factoring, method=method, tol=tol,
        max_sweeps=max_sweeps, bucket_width=bucket_width, progress=progress,
    )
    if isinstance(metric, TriMesh | MeshMetric):
        if spacing is not None:
            raise ValueError("spacing: a mesh carries its own coordinates (scale the vertices instead)")
        return march_mesh(metric, seeds, options, seed_values=seed_values, targets=targets, mask=mask)
    if isinstance(metric, WindowedMetric):  # marched in a box that grows until the front stops inside it
        if spacing is not None:
            raise ValueError("spacing: a windowed metric carries its own spacing")
        return march_windowed(metric, seeds, options, seed_values=seed_values, targets=targets, mask=mask)
    return march_grid(as_grid_metric(metric, spacing), seeds, options, seed_values=seed_values, targets=targets, mask=mask)
