"""Geodesic segmentation from seeds: distance map and geodesic Voronoi labels (no Qt)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

import geodesia as geo

__all__ = ["Segmentation", "geodesic_segmentation"]


@dataclass(frozen=True, eq=False)
class Segmentation:
    """Result of :func:`geodesic_segmentation`.

    Attributes
    ----------
    distance : ndarray of float
        Geodesic distance to the nearest seed (physical units of the metric), ``inf``
        where unreached (beyond ``max_distance`` or behind walls).
    labels : ndarray of int32
        Label of the nearest seed: 1..n for point seeds, the seed region's value for a
        label image; 0 where unreached.
    seeds : ndarray, shape (n, ndim)
        Seed points used (index coordinates).
    """

    distance: np.ndarray
    labels: np.ndarray
    seeds: np.ndarray


def geodesic_segmentation(
    metric: geo.IsotropicMetric | geo.RiemannianMetric,
    seeds: np.ndarray,
    *,
    max_distance: float | None = None,
    progress: Callable[[float], None] | None = None,
) -> Segmentation:
    """Geodesic distance map and Voronoi labels from seed points or seed regions.

    Parameters
    ----------
    metric : geodesia.IsotropicMetric or RiemannianMetric
        E.g. from :class:`~napari_geodesia.MetricSpec`.
    seeds : ndarray
        Either points, shape (n, ndim), in index coordinates (each its own label 1..n), or
        an integer label image of the metric's shape (each non-zero region seeds its label).
    max_distance : float, optional
        Stop the front at this geodesic distance (physical units); None or <= 0: no limit.
    progress : callable, optional
        Fraction done in [0, 1]; may raise :class:`~napari_geodesia._metrics.Cancelled`.

    Returns
    -------
    Segmentation

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> seg = geodesic_segmentation(geodesia.IsotropicMetric(np.ones((5, 9))), np.array([[2, 1], [2, 7]]))
    >>> seg.labels[2].tolist()
    [1, 1, 1, 1, 1, 2, 2, 2, 2]
    """
    seeds = np.asarray(seeds)
    if seeds.shape == metric.shape and (np.issubdtype(seeds.dtype, np.integer) or seeds.dtype == bool):
        pts = np.argwhere(seeds != 0).astype(np.float64)
        values = seeds[seeds != 0].astype(np.int32)
        factoring = False  # regions, not point sources
        if len(pts) == 0:
            raise ValueError("seeds: the label image has no non-zero voxel to start from")
    else:
        pts = np.atleast_2d(np.asarray(seeds, dtype=np.float64))
        if pts.ndim != 2 or pts.shape[1] != metric.ndim or len(pts) == 0:
            raise ValueError(f"seeds: expected points of shape (n, {metric.ndim}) or a label image of shape {metric.shape}, got {seeds.shape}")
        values = np.arange(1, len(pts) + 1, dtype=np.int32)
        factoring = None
    limit = math.inf if not max_distance or max_distance <= 0 else float(max_distance)
    kw = {} if isinstance(metric, geo.RiemannianMetric) else {"progress": progress}
    front = geo.march(metric, pts, labels=True, max_distance=limit, factoring=factoring, **kw)
    idx = np.asarray(front.labels)
    labels = np.where(idx >= 0, values[np.clip(idx, 0, None)], 0).astype(np.int32)
    return Segmentation(np.asarray(front.distance), labels, pts)
