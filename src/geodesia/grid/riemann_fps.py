"""Farthest-point sampling of a 2-D grid under a :class:`RiemannianMetric`, in one core call.

The core runs the whole loop (``src/cpp/riemann_fps.hpp``): each new sample is the point
of largest distance in the map (the first one in C order among equal ones), its march is
the solver's own fast march from that point to that distance, and the map keeps the
smaller distance, with the new label where it is smaller. The samples, map and labels are
those of one :func:`geodesia.march` per sample (``max_distance`` the current largest
distance), bit for bit (unless ``prune``); each march only touches the points it reaches, and
the argmax reads per-tile maxima that the marches keep up to date.
"""

from __future__ import annotations

import numpy as np

from .. import _core
from .._solve import THREAD_MIN_SIZE, run_solve
from .._validate import as_int, as_mask
from .march import core_metric
from .riemannian import RiemannianMetric

__all__ = ["riemann_fps"]


def riemann_fps(metric: RiemannianMetric, distance: object, labels: object, points: object, n: int, *, order: int = 2,
                factoring: bool = True, mask: object = None,
                stop_unreachable: bool = False, prune: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Farthest-point samples ``len(points)..n - 1`` of a 2-D Riemannian metric, from the
    map of the first ones.

    Parameters
    ----------
    metric : RiemannianMetric
        A 2-D metric.
    distance : array_like (h, w)
        The distance map of the samples ``points`` (``inf`` where unreached), >= 0.
    labels : array_like of int (h, w)
        The sample nearest each point (any value where unreached).
    points : array_like of int (k, 2)
        The samples so far, ``k >= 1``, in grid indices.
    n : int
        Number of samples wanted, ``n >= k``.
    order : {1, 2}
        Order of each march.
    factoring : bool
        Source factoring in each march (point sources: on by default in :func:`geodesia.march`).
    mask : array_like of bool (h, w), optional
        True where the fronts may travel.
    stop_unreachable : bool
        Stop when the largest finite distance is not > 0 (no point left to reach).
    prune : bool
        Stop each march at the points it does not bring closer (they keep its value, but
        update no neighbour): much less work, and not the same map as one march per
        sample (near the sides of the cells a value may miss a term).

    Returns
    -------
    points : ndarray of int64 (m, 2)
        The samples (``m = n``, or fewer with ``stop_unreachable``).
    distance, labels : ndarray (h, w)
        The map of the ``m`` samples and its labels (int32).
    radii : ndarray (m,)
        ``radii[j - 1]``: the largest distance of the map of the first ``j`` samples, for
        ``j >= k`` (NaN below).

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> m = RiemannianMetric(np.broadcast_to(np.eye(2), (9, 9, 2, 2)))
    >>> f = geodesia.march(m, [[0.0, 0.0]], labels=True)
    >>> p, d, lab, r = riemann_fps(m, f.distance, f.labels, [[0, 0]], 3)
    >>> p.tolist(), r.round(6).tolist(), bool(d.max() == r[2])
    ([[0, 0], [8, 8], [0, 8]], [11.313708, 8.0, 8.0], True)
    """
    if not isinstance(metric, RiemannianMetric) or metric.ndim != 2:
        raise TypeError(f"metric: expected a 2-D RiemannianMetric, got {type(metric).__name__}")
    shape = metric.shape
    dist = np.array(distance, dtype=np.float64)
    if dist.shape != shape:
        raise ValueError(f"distance: expected the grid shape {shape}, got {dist.shape}")
    if np.isnan(dist).any() or (dist < 0).any():
        raise ValueError("distance: expected values >= 0 (inf where unreached), got NaN or negative values")
    lab = np.array(labels, dtype=np.int32)
    if lab.shape != shape:
        raise ValueError(f"labels: expected the grid shape {shape}, got {lab.shape}")
    first = np.asarray(points)
    if first.ndim != 2 or first.shape[1] != 2 or len(first) < 1 or not np.issubdtype(first.dtype, np.integer):
        raise ValueError(f"points: expected integer grid indices of shape (k, 2), k >= 1, got {first.shape}")
    if np.any(first < 0) or np.any(first >= np.asarray(shape)):
        raise ValueError(f"points: grid indices outside the grid of shape {shape}")
    n = as_int("n", n, low=len(first), high=min(shape[0] * shape[1], 2**31 - 1))
    order = as_int("order", order, low=1, high=2)
    walls = as_mask(mask, shape)
    core, unit = core_metric(metric)
    pad = core.ghost_cells()
    if walls is not None:  # walls at an edge go on through the ghost cells, as in a march
        walls = np.ascontiguousarray(np.pad(walls, pad, mode="edge"))
    out = np.empty((n, 2), dtype=np.int64)
    out[: len(first)] = first
    radii = np.full(n, np.nan)
    if unit != 1.0:
        dist /= unit

    def solve(progress: object) -> dict:
        count = _core.fps_riemann(
            stencils=core.stencil_set, tensors=core.tensors, mask=walls, distance=dist, labels=lab, points=out,
            radii=radii, first=len(first), order=order, factoring=bool(factoring), stop_unreachable=bool(stop_unreachable),
            prune=bool(prune), progress=progress,
        )
        return {"count": count}

    count = run_solve(solve, None, "fast_marching", big=dist.size >= THREAD_MIN_SIZE)["count"]
    if unit != 1.0:
        dist *= unit
        radii *= unit
    return out[:count], dist, lab, radii[:count]
