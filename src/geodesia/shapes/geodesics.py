"""Geodesic distances inside a shape from samples of its contour, and per-point statistics.

The mask is the domain (fast marching with the mask as walls, uniform cost or a weighted
metric from a textured image); sources are contour pixels at equal arc length; distances
are divided by ``sqrt(area)`` (scale-free). The geodesic eccentricity of a point, its
largest distance to any point of the shape, is reached on the contour, so the maximum over
dense contour sources approximates it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._validate import as_int, as_numeric
from ..embedding.distances import distances_from
from .masks import NormalizedShape, as_shape_mask, boundary_samples, normalize_mask

__all__ = ["ShapeGeodesics", "point_statistics", "shape_geodesics"]


@dataclass(frozen=True, repr=False)
class ShapeGeodesics:
    """Distances from contour samples to every pixel of a shape.

    Attributes
    ----------
    mask : ndarray of bool
        The domain (normalised when :func:`shape_geodesics` normalised it).
    sources : ndarray of int, shape (k, 2)
        Contour pixels, in contour order (clockwise on screen).
    arc : ndarray, shape (k,)
        Their arc-length positions along the contour, in [0, 1).
    distances : ndarray of float32, shape (k, n_pixels)
        Distance from each source to each mask pixel (raster order), over ``scale``.
    scale : float
        ``sqrt(area)`` of the mask, times the mean cost for a weighted metric.
    """

    mask: np.ndarray
    sources: np.ndarray
    arc: np.ndarray
    distances: np.ndarray
    scale: float

    def __repr__(self) -> str:
        return f"ShapeGeodesics(sources={len(self.sources)}, pixels={self.distances.shape[1]}, scale={self.scale:.4g})"

    @cached_property
    def pixels(self) -> np.ndarray:
        """(n_pixels, 2) the mask's pixels in raster order (the columns of ``distances``)."""
        return np.argwhere(self.mask)

    @cached_property
    def inner(self) -> np.ndarray:
        """(k, k) inner distances between the sources (symmetrised)."""
        flat = np.ravel_multi_index(tuple(self.sources.T), self.mask.shape)
        col = np.searchsorted(np.flatnonzero(self.mask), flat)
        d = self.distances[:, col].astype(np.float64)
        return 0.5 * (d + d.T)


def shape_geodesics(
    mask: object,
    n_sources: int = 64,
    *,
    area: float | None = 4000.0,
    cost: object = None,
    order: int = 2,
    workers: int | None = None,
) -> ShapeGeodesics:
    """Fast marching inside a shape from ``n_sources`` contour samples.

    Parameters
    ----------
    mask : array_like of bool, 2-D, or NormalizedShape
        The shape. Its largest 4-connected piece is used.
    n_sources : int
        Contour samples at equal arc length (fewer on a short contour).
    area : float or None
        Resample the shape to about this many pixels first (:func:`normalize_mask`), so
        that every shape costs the same; None keeps the mask as it is.
    cost : array_like, optional
        A cost ``W > 0`` per pixel of ``mask`` (a weighted metric, e.g. from
        :func:`texture_cost`); default uniform. Resampled with the mask.
    order : {1, 2}
        Of the fast-marching scheme.
    workers : int, optional
        Marches at once (threads; default all cores). 1 inside a pool over shapes.

    Returns
    -------
    ShapeGeodesics

    Examples
    --------
    >>> m = np.zeros((40, 40), bool); m[5:35, 5:35] = True
    >>> g = shape_geodesics(m, 16, area=None)
    >>> g, round(float(g.inner.max()), 2)   # the diagonal of a 30 x 30 square, over sqrt(900)
    (ShapeGeodesics(sources=16, pixels=900, scale=30), 1.37)
    """
    n_sources = as_int("n_sources", n_sources, low=2)
    if isinstance(mask, NormalizedShape):
        m, w = mask.mask, mask.image if cost is None else cost
    elif area is None:
        m, w = as_shape_mask(mask), cost
    else:
        norm = normalize_mask(mask, area, image=cost)
        m, w = norm.mask, norm.image
    if w is None:
        w = np.ones(m.shape)
    else:
        w = as_numeric("cost", w).astype(np.float64)
        if w.shape != m.shape:
            raise ValueError(f"cost: shape {w.shape} does not match the mask's {m.shape}")
        if not (np.isfinite(w[m]).all() and (w[m] > 0).all()):
            raise ValueError("cost: values inside the mask must be finite and > 0")
        w = np.where(m, w, 1.0)
    src, arc = boundary_samples(m, n_sources)
    d = distances_from(w, src, mask=m, order=order, dtype=np.float32, workers=workers)
    scale = float(np.sqrt(m.sum()) * w[m].mean())
    dist = d.reshape(len(src), -1)[:, np.flatnonzero(m)] / np.float32(scale)
    if not np.isfinite(dist).all():  # the largest piece is 4-connected: cannot happen
        raise RuntimeError("shape_geodesics: part of the shape was not reached")
    return ShapeGeodesics(m, src, arc, dist, scale)


def point_statistics(geo: ShapeGeodesics, quantiles: object = (0.1, 0.25, 0.75, 0.9)) -> dict[str, np.ndarray]:
    """Per-pixel statistics of the distances to the contour samples.

    Returns
    -------
    dict of ndarray, each of shape (n_pixels,)
        ``eccentricity`` (the maximum: the geodesic eccentricity), ``mean``, ``median``,
        ``min`` (the distance to the contour), and ``q<p>`` per quantile (``q10``...).

    Examples
    --------
    >>> m = np.zeros((30, 30), bool); m[5:25, 5:25] = True
    >>> s = point_statistics(shape_geodesics(m, 32, area=None))
    >>> sorted(s)[:4], bool((s["eccentricity"] >= s["median"]).all())
    (['eccentricity', 'mean', 'median', 'min'], True)
    """
    q = as_numeric("quantiles", quantiles).astype(np.float64).ravel()
    if ((q <= 0) | (q >= 1)).any():
        raise ValueError(f"quantiles: expected values in (0, 1), got {q.tolist()}")
    d = geo.distances
    out = {"eccentricity": d.max(axis=0), "mean": d.mean(axis=0), "median": np.median(d, axis=0), "min": d.min(axis=0)}
    for p, row in zip(q, np.quantile(d, q, axis=0), strict=True):
        out[f"q{round(100 * p)}"] = row
    return out
