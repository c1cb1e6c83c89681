"""Shape descriptors from geodesic statistics.

Two kinds, both invariant to rotation, translation, scale (distances over ``sqrt(area)``)
and, up to discretisation, to bending (geodesic distances inside the shape do not change
when a part turns about a joint):

* **contour histograms** (an inner-distance shape context without angles): for each of the
  ``k`` contour samples, the joint histogram of ``log`` inner distance to the other samples
  (over their mean) and of their arc-length offset along the contour, followed by the
  histogram of its inner distances to every pixel (:func:`source_histograms`). Compared
  with the cyclic alignment of :mod:`geodesia.shapes.retrieval`;
* **distributions over the shape**: histograms and quantile vectors of per-pixel
  statistics (distance to the contour, median distance, geodesic eccentricity).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_int, as_positive
from .geodesics import ShapeGeodesics, point_statistics, shape_geodesics

__all__ = ["HISTOGRAM_RANGES", "QUANTILE_LEVELS", "ShapeDescriptor", "contour_histograms", "describe", "source_histograms"]

#: Fixed bins (32 over each range, in units of ``sqrt(area)``) of the per-pixel statistics:
#: ranges hold 99.9 % of the values met on the MPEG-7 development subset.
HISTOGRAM_RANGES = {"min": (0.0, 0.5), "median": (0.4, 2.5), "eccentricity": (0.6, 4.5)}
#: Levels of the quantile vectors (so that their mean absolute difference is W1).
QUANTILE_LEVELS = np.linspace(0.025, 0.975, 20)


@dataclass(frozen=True, repr=False)
class ShapeDescriptor:
    """What retrieval compares.

    Attributes
    ----------
    contour : ndarray, shape (k, distance_bins * arc_bins + pixel_bins)
        One normalised histogram per contour sample, in contour order: its contour
        histogram and its source histogram, weighted (:func:`describe`).
    mirrored : ndarray, same shape
        The same for the mirror image (order reversed, arc offsets negated).
    histograms : dict of ndarray
        Normalised 32-bin histograms of ``min``, ``median``, ``eccentricity`` over the pixels
        (bins in :data:`HISTOGRAM_RANGES`).
    quantiles : dict of ndarray
        The same statistics at :data:`QUANTILE_LEVELS`.
    """

    contour: np.ndarray
    mirrored: np.ndarray
    histograms: dict[str, np.ndarray]
    quantiles: dict[str, np.ndarray]

    def __repr__(self) -> str:
        k, b = self.contour.shape
        return f"ShapeDescriptor(contour={k}x{b}, statistics={sorted(self.histograms)})"


def contour_histograms(
    geo: ShapeGeodesics, distance_bins: int = 10, arc_bins: int = 12, distance_range: tuple[float, float] = (0.1, 3.0)
) -> tuple[np.ndarray, np.ndarray]:
    """Per-contour-sample joint histograms of log inner distance and arc-length offset.

    Parameters
    ----------
    geo : ShapeGeodesics
    distance_bins, arc_bins : int
        Bins of ``log(d / mean d)`` over ``distance_range`` (values outside go to the end
        bins) and of the offset ``(s_j - s_i) mod 1`` along the contour.
    distance_range : (float, float)
        Of ``d / mean d``, ``0 < low < high``.

    Returns
    -------
    (ndarray, ndarray)
        The histograms (k, distance_bins * arc_bins), rows summing to 1, and those of the
        mirrored shape.

    Examples
    --------
    >>> m = np.zeros((40, 40), bool); m[5:35, 10:30] = True
    >>> h, hm = contour_histograms(shape_geodesics(m, 24, area=None), 4, 4)
    >>> h.shape, bool(np.allclose(h.sum(axis=1), 1))
    ((24, 16), True)
    """
    nd = as_int("distance_bins", distance_bins, low=1)
    na = as_int("arc_bins", arc_bins, low=1)
    lo, hi = (as_positive("distance_range", float(v)) for v in distance_range)
    if not lo < hi:
        raise ValueError(f"distance_range: expected low < high, got {distance_range}")
    d = geo.inner
    k = len(d)
    rel = np.log(np.maximum(d / max(float(d.mean()), 1e-12), 1e-9))
    bi = np.clip(((rel - np.log(lo)) / (np.log(hi) - np.log(lo)) * nd).astype(np.int64), 0, nd - 1)
    offset = (geo.arc[None, :] - geo.arc[:, None]) % 1.0
    ai = np.minimum((offset * na).astype(np.int64), na - 1)
    rows = np.repeat(np.arange(k), k)
    keep = rows != np.tile(np.arange(k), k)
    h = np.zeros((k, nd, na))
    np.add.at(h, (rows[keep], bi.ravel()[keep], ai.ravel()[keep]), 1.0)
    h = h.reshape(k, -1)
    h /= np.maximum(h.sum(axis=1, keepdims=True), 1.0)
    # mirror: the contour runs the other way; an offset t becomes 1 - t (bin a -> na-1-a)
    hm = h.reshape(k, nd, na)[::-1, :, ::-1].reshape(k, -1)
    return h, np.ascontiguousarray(hm)


def source_histograms(geo: ShapeGeodesics, bins: int = 16, distance_range: tuple[float, float] = (0.1, 3.0)) -> np.ndarray:
    """Per-contour-sample histograms of ``log(d / mean d)`` over every pixel of the shape:
    the distribution of the inner distances from each contour sample to the interior.

    Parameters
    ----------
    geo : ShapeGeodesics
    bins : int
        Bins over ``distance_range`` (values outside go to the end bins).
    distance_range : (float, float)
        Of ``d / mean d`` (the mean over the pixels, per sample), ``0 < low < high``.

    Returns
    -------
    ndarray, shape (k, bins)
        Rows summing to 1, in contour order.

    Examples
    --------
    >>> m = np.zeros((40, 40), bool); m[5:35, 10:30] = True
    >>> h = source_histograms(shape_geodesics(m, 24, area=None), 8)
    >>> h.shape, bool(np.allclose(h.sum(axis=1), 1))
    ((24, 8), True)
    """
    nb = as_int("bins", bins, low=1)
    lo, hi = (as_positive("distance_range", float(v)) for v in distance_range)
    if not lo < hi:
        raise ValueError(f"distance_range: expected low < high, got {distance_range}")
    d = geo.distances
    rel = np.log(np.maximum(d / np.maximum(d.mean(axis=1, keepdims=True), 1e-12), 1e-9))
    b = np.clip(((rel - np.log(lo)) / (np.log(hi) - np.log(lo)) * nb).astype(np.int64), 0, nb - 1)
    h = np.zeros((len(d), nb))
    np.add.at(h, (np.repeat(np.arange(len(d)), d.shape[1]), b.ravel()), 1.0)
    return h / h.sum(axis=1, keepdims=True)


def describe(
    mask: object,
    n_sources: int = 100,
    *,
    area: float | None = 4000.0,
    cost: object = None,
    distance_bins: int = 12,
    arc_bins: int = 16,
    pixel_bins: int = 16,
    pixel_weight: float = 0.6,
    workers: int | None = None,
) -> ShapeDescriptor:
    """The descriptor of one shape (or of its :class:`ShapeGeodesics`).

    Parameters
    ----------
    mask : array_like of bool, NormalizedShape or ShapeGeodesics
    n_sources, area, cost, workers
        As for :func:`shape_geodesics` (ignored for a ShapeGeodesics).
    distance_bins, arc_bins
        As for :func:`contour_histograms` (over ``d / mean d`` in [0.08, 3.5]).
    pixel_bins : int
        As ``bins`` for :func:`source_histograms`.
    pixel_weight : float
        In [0, 1]: each contour sample's histogram is ``(1 - w)`` times its contour
        histogram followed by ``w`` times its source histogram (still summing to 1).

    Returns
    -------
    ShapeDescriptor

    Examples
    --------
    >>> m = np.zeros((60, 60), bool); m[10:50, 20:40] = True
    >>> describe(m, 32, area=None)
    ShapeDescriptor(contour=32x208, statistics=['eccentricity', 'median', 'min'])
    """
    geo = mask if isinstance(mask, ShapeGeodesics) else shape_geodesics(mask, n_sources, area=area, cost=cost, workers=workers)
    w = as_positive("pixel_weight", pixel_weight, allow_zero=True)
    if w > 1:
        raise ValueError(f"pixel_weight: expected a value in [0, 1], got {pixel_weight}")
    h, hm = contour_histograms(geo, distance_bins, arc_bins, (0.08, 3.5))
    px = source_histograms(geo, pixel_bins)
    h, hm = np.hstack([(1 - w) * h, w * px]), np.hstack([(1 - w) * hm, w * px[::-1]])
    stats = point_statistics(geo)
    hists, quants = {}, {}
    for name, (lo, hi) in HISTOGRAM_RANGES.items():
        v = stats[name].astype(np.float64)
        counts = np.histogram(np.clip(v, lo, hi), bins=32, range=(lo, hi))[0].astype(np.float64)
        hists[name] = counts / counts.sum()
        quants[name] = np.quantile(v, QUANTILE_LEVELS)
    return ShapeDescriptor(h, hm, hists, quants)
