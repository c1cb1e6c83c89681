"""Shape descriptors from geodesic statistics.

Two kinds, both invariant to rotation, translation, scale (distances over ``sqrt(area)``)
and, up to discretisation, to bending (geodesic distances inside the shape do not change
when a part turns about a joint):

* **contour histograms**: for each of the ``k`` contour samples, the joint histogram of
  ``log`` inner distance to the other samples (over their mean) and of their arc-length
  offset along the contour (:func:`contour_histograms`), the inner-distance shape context
  proper (``log`` inner distance and inner angle: the direction in which the shortest path
  inside the shape leaves the sample, against the contour's tangent, Ling and Jacobs 2007;
  :func:`angle_histograms`), and the histogram of its inner distances to every pixel
  (:func:`source_histograms`). Compared with the cyclic alignment of
  :mod:`geodesia.shapes.retrieval`;
* **distributions over the shape**: histograms and quantile vectors of per-pixel
  statistics (distance to the contour, median distance, geodesic eccentricity).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._validate import as_int, as_positive
from .geodesics import ShapeGeodesics, point_statistics, shape_geodesics

__all__ = ["HISTOGRAM_RANGES", "QUANTILE_LEVELS", "ShapeDescriptor", "angle_histograms", "contour_histograms", "describe",
           "source_histograms"]  # fmt: skip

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


def _log_bins(distance_range: tuple[float, float]) -> Callable[[np.ndarray, int], np.ndarray]:
    """The position, in bins of ``n`` over ``log(distance_range)``, of log distance ratios
    (the range checked: ``0 < low < high``)."""
    try:
        lo, hi = (as_positive("distance_range", float(v)) for v in distance_range)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"distance_range: expected (low, high) with 0 < low < high, got {distance_range!r}") from exc
    if not lo < hi:
        raise ValueError(f"distance_range: expected low < high, got {distance_range}")
    a, b = np.log(lo), np.log(hi)
    return lambda rel, n: (rel - a) / (b - a) * n


def _log_inner(geo: ShapeGeodesics) -> np.ndarray:
    """(k, k) log of the inner distances between the sources over their mean."""
    d = geo.inner
    return np.log(np.maximum(d / max(float(d.mean()), 1e-12), 1e-9))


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
    position = _log_bins(distance_range)
    k = len(geo.inner)
    bi = np.clip(position(_log_inner(geo), nd).astype(np.int64), 0, nd - 1)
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


def _inner_angles(geo: ShapeGeodesics, radius: int = 2) -> np.ndarray:
    """(k, k) angle in [0, 2 pi) at sample i between the contour's tangent (in contour order)
    and the direction of the shortest path to sample j, ``-grad u_j``; the gradient is the
    least-squares plane through the distance map of j at the shape's pixels within
    ``radius`` of i (symmetric, so rotations and mirrors see the same estimate)."""
    m, s = geo.mask, geo.sources
    idx = -np.ones(m.shape, np.int64)
    idx[m] = np.arange(int(m.sum()))
    span = range(-radius, radius + 1)
    off = np.array([(a, b) for a in span for b in span if 0 < a * a + b * b <= radius * radius])
    r, c = s[:, None, 0] + off[None, :, 0], s[:, None, 1] + off[None, :, 1]  # (k, o)
    inside = (r >= 0) & (r < m.shape[0]) & (c >= 0) & (c < m.shape[1])
    col = np.where(inside, idx[np.clip(r, 0, m.shape[0] - 1), np.clip(c, 0, m.shape[1] - 1)], -1)
    ok = (col >= 0).astype(np.float64)  # (k, o): which neighbours of i are in the shape
    here = idx[s[:, 0], s[:, 1]]
    a = off[None, :, :] * ok[:, :, None]  # (k, o, 2), rows of missing neighbours zero
    ata = np.einsum("koa,kob->kab", a, a) + 1e-9 * np.eye(2)
    pinv = np.linalg.solve(ata, a.transpose(0, 2, 1))  # (k, 2, o)
    d = geo.distances.astype(np.float64)  # (j, pixel)
    du = (d[:, np.maximum(col, 0)] - d[:, here][:, :, None]) * ok[None]  # (j, i, o)
    g = np.einsum("iao,jio->ija", pinv, du)  # (i, j, 2): grad u_j at sample i
    dr, dc = -g[..., 0], -g[..., 1]  # towards j
    p = s.astype(np.float64)
    t = np.roll(p, -1, axis=0) - np.roll(p, 1, axis=0)
    t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-12)
    return np.mod(np.arctan2(t[:, :1] * dc - t[:, 1:] * dr, t[:, :1] * dr + t[:, 1:] * dc), 2 * np.pi)


def angle_histograms(
    geo: ShapeGeodesics, distance_bins: int = 12, angle_bins: int = 24, distance_range: tuple[float, float] = (0.08, 3.5)
) -> tuple[np.ndarray, np.ndarray]:
    """Per-contour-sample joint histograms of log inner distance and inner angle (bilinear
    soft binning): the inner-distance shape context (Ling and Jacobs, 2007) on the
    fast-marching distances.

    The inner angle at sample i towards sample j is the angle between the contour's tangent
    at i and the direction in which the shortest path inside the shape leaves i for j
    (``-grad u_j`` at i, from the distance map of j): invariant to rotation, scale and, up to
    discretisation, bending.

    Parameters
    ----------
    geo : ShapeGeodesics
    distance_bins, angle_bins : int
        Bins of ``log(d / mean d)`` over ``distance_range`` (outside: the end bins) and of
        the angle over ``[0, 2 pi)`` (``angle_bins`` even, so that a mirror maps bins to bins).
    distance_range : (float, float)
        Of ``d / mean d``, ``0 < low < high``.

    Returns
    -------
    (ndarray, ndarray)
        The histograms (k, distance_bins * angle_bins), rows summing to 1, and those of the
        mirrored shape (contour reversed, angle ``a`` -> ``pi - a``).

    Examples
    --------
    >>> m = np.zeros((40, 40), bool); m[5:35, 10:30] = True
    >>> h, hm = angle_histograms(shape_geodesics(m, 24, area=None), 4, 8)
    >>> h.shape, bool(np.allclose(h.sum(axis=1), 1))
    ((24, 32), True)
    """
    nd = as_int("distance_bins", distance_bins, low=1)
    na = as_int("angle_bins", angle_bins, low=2)
    if na % 2:
        raise ValueError(f"angle_bins: expected an even number (a mirror maps its bins to bins), got {na}")
    position = _log_bins(distance_range)
    k = len(geo.inner)
    # soft (bilinear) binning: ~100 pairs per row over nd x na bins would be too sparse for
    # hard bins (a pixel's worth of rotation would move counts between bins)
    fd = np.clip(position(_log_inner(geo), nd) - 0.5, 0, nd - 1)
    fa = _inner_angles(geo) / (2 * np.pi) * na - 0.5  # circular
    d0, a0 = np.minimum(np.floor(fd).astype(np.int64), nd - 1), np.floor(fa).astype(np.int64)
    wd, wa = fd - d0, fa - a0
    rows = np.repeat(np.arange(k), k)
    keep = rows != np.tile(np.arange(k), k)
    h = np.zeros((k, nd, na))
    for dd, wdd in ((d0, 1 - wd), (np.minimum(d0 + 1, nd - 1), wd)):
        for aa, waa in ((a0 % na, 1 - wa), ((a0 + 1) % na, wa)):
            np.add.at(h, (rows[keep], dd.ravel()[keep], aa.ravel()[keep]), (wdd * waa).ravel()[keep])
    h = h.reshape(k, -1)
    h /= np.maximum(h.sum(axis=1, keepdims=True), 1.0)
    # mirror: the contour runs the other way and angles turn over: a -> pi - a (bin b -> na/2 - 1 - b)
    hm = h.reshape(k, nd, na)[::-1][:, :, (na // 2 - 1 - np.arange(na)) % na].reshape(k, -1)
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
    position = _log_bins(distance_range)
    d = geo.distances
    rel = np.log(np.maximum(d / np.maximum(d.mean(axis=1, keepdims=True), 1e-12), 1e-9))
    b = np.clip(position(rel, nb).astype(np.int64), 0, nb - 1)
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
    pixel_weight: float = 0.4,
    angle_weight: float = 0.3,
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
    pixel_weight, angle_weight : float
        ``w, a >= 0`` with ``w + a <= 1``: each contour sample's row is ``1 - w - a`` times
        its contour histogram, ``w`` times its source histogram and ``a`` times its
        inner-distance shape context (:func:`angle_histograms`, 12 x 24 bins), still summing
        to 1. The defaults scored best on the MPEG-7 development subset
        (``benchmarks/RESULTS_shapes.md``; ``angle_weight=0`` and ``pixel_weight=0.6`` give the
        former descriptor).

    Returns
    -------
    ShapeDescriptor

    Examples
    --------
    >>> m = np.zeros((60, 60), bool); m[10:50, 20:40] = True
    >>> describe(m, 32, area=None)
    ShapeDescriptor(contour=32x496, statistics=['eccentricity', 'median', 'min'])
    """
    geo = mask if isinstance(mask, ShapeGeodesics) else shape_geodesics(mask, n_sources, area=area, cost=cost, workers=workers)
    w = as_positive("pixel_weight", pixel_weight, allow_zero=True)
    a = as_positive("angle_weight", angle_weight, allow_zero=True)
    if w + a > 1:
        raise ValueError(f"pixel_weight, angle_weight: expected a sum in [0, 1], got {pixel_weight} + {angle_weight}")
    h, hm = contour_histograms(geo, distance_bins, arc_bins, (0.08, 3.5))
    px = source_histograms(geo, pixel_bins)
    parts, mirrored = [(1 - w - a) * h, w * px], [(1 - w - a) * hm, w * px[::-1]]
    if a > 0:
        ha, ham = angle_histograms(geo)
        parts.append(a * ha)
        mirrored.append(a * ham)
    h, hm = np.hstack(parts), np.hstack(mirrored)
    stats = point_statistics(geo)
    hists, quants = {}, {}
    for name, (lo, hi) in HISTOGRAM_RANGES.items():
        v = stats[name].astype(np.float64)
        counts = np.histogram(np.clip(v, lo, hi), bins=32, range=(lo, hi))[0].astype(np.float64)
        hists[name] = counts / counts.sum()
        quants[name] = np.quantile(v, QUANTILE_LEVELS)
    return ShapeDescriptor(h, hm, hists, quants)
