"""Retrieval: distances between shape descriptors, the distance matrix of a collection
(all cores), and the scores of a retrieval (bull's-eye, top-k, precision/recall).

The contour part of the distance matches the two contours' per-sample histograms
(:mod:`geodesia.shapes.matching`: order-preserving DP matching by default, or the rigid
cyclic alignment); the per-pixel statistics add chi-square distances of their histograms.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from .._validate import as_int, as_numeric, as_positive
from .compare import chi_square
from .descriptors import ShapeDescriptor, describe
from .matching import contour_distances

__all__ = [
    "DescriptorWeights",
    "bullseye_score",
    "descriptor_distances",
    "distance_matrix",
    "precision_recall",
    "top_k_counts",
]

Progress = Callable[[int, int], object] | None


@dataclass(frozen=True)
class DescriptorWeights:
    """Fixed weights of the combined distance (chosen once on the MPEG-7 development
    subset, see ``docs/shapes.md``; not learned per query or per class).

    ``d = contour + min * chi2(min) + median * chi2(median) + eccentricity * chi2(eccentricity)``
    where ``contour`` is the matched contour-histogram distance
    (:func:`geodesia.shapes.matching.contour_distances`) and each
    ``chi2`` compares the 32-bin histograms of a per-pixel statistic.
    """

    contour: float = 1.0
    min: float = 0.05
    median: float = 0.05
    eccentricity: float = 0.0

    def __post_init__(self) -> None:
        for name in ("contour", "min", "median", "eccentricity"):
            as_positive(name, getattr(self, name), allow_zero=True)


def _chi2_matrix(h: np.ndarray) -> np.ndarray:
    return np.stack([chi_square(row, h) for row in h])


def descriptor_distances(
    descriptors: Sequence[ShapeDescriptor],
    weights: DescriptorWeights | None = None,
    *,
    matching: str = "dp",
    skip_cost: float = 0.15,
    band: int = 20,
    workers: int | None = None,
    progress: Progress = None,
) -> np.ndarray:
    """The (n, n) matrix of combined distances between descriptors (symmetric, zero
    diagonal up to round-off).

    Parameters
    ----------
    descriptors : sequence of ShapeDescriptor
        Made with the same settings.
    weights : DescriptorWeights, optional
    matching, skip_cost, band
        The contour matching (:func:`geodesia.shapes.matching.contour_distances`): ``"dp"``
        (order-preserving, the default) or ``"cyclic"`` (rigid, faster).
    workers : int, optional
        Threads (default all cores; numpy's FFT and products and the C++ matching release
        the GIL).
    progress : callable, optional
        ``progress(done, n)`` as rows of the matrix are done.

    Returns
    -------
    ndarray, shape (n, n)

    Examples
    --------
    >>> sq = np.zeros((40, 40), bool); sq[8:32, 8:32] = True
    >>> bar = np.zeros((40, 40), bool); bar[16:24, 4:36] = True
    >>> ds = [describe(m, 32, area=None) for m in (sq, sq.T.copy(), bar)]
    >>> D = descriptor_distances(ds)
    >>> bool(D[0, 1] < 1e-6 < D[0, 2])
    True
    """
    w = DescriptorWeights() if weights is None else weights
    if not isinstance(w, DescriptorWeights):
        raise TypeError(f"weights: expected DescriptorWeights or None, got {type(w).__name__}")
    ds = list(descriptors)
    out = w.contour * contour_distances(ds, matching=matching, skip_cost=skip_cost, band=band, workers=workers, progress=progress)
    for name in ("min", "median", "eccentricity"):
        if getattr(w, name) > 0:
            out += getattr(w, name) * _chi2_matrix(np.stack([d.histograms[name] for d in ds]))
    out = 0.5 * (out + out.T)
    np.fill_diagonal(out, 0.0)
    return out


def distance_matrix(
    masks: Sequence[object],
    *,
    n_sources: int = 100,
    area: float | None = 4000.0,
    costs: Sequence[object] | None = None,
    weights: DescriptorWeights | None = None,
    matching: str = "dp",
    skip_cost: float = 0.15,
    band: int = 20,
    workers: int | None = None,
    progress: Progress = None,
) -> np.ndarray:
    """Combined geodesic-statistics distances between shapes, (n, n).

    Each shape is described (:func:`describe`: fast marching from ``n_sources`` contour
    samples inside the normalised mask) on a pool of ``workers`` threads, one shape per
    thread, then the descriptors are compared (:func:`descriptor_distances`).

    Parameters
    ----------
    masks : sequence of array_like of bool
    n_sources, area
        As for :func:`shape_geodesics`.
    costs : sequence of array_like, optional
        One cost image per mask (textured shapes, :func:`texture_cost`), or None.
    weights : DescriptorWeights, optional
    matching, skip_cost, band
        As for :func:`descriptor_distances`.
    workers : int, optional
        Threads (default all cores).
    progress : callable, optional
        ``progress(done, total)`` with ``total = 2 n``: shapes described, then query rows.

    Returns
    -------
    ndarray, shape (n, n)

    Examples
    --------
    >>> disk = np.hypot(*np.mgrid[-30:31, -30:31]) < 25
    >>> bar = np.zeros((61, 61), bool); bar[25:36, 3:58] = True
    >>> D = distance_matrix([disk, disk[:, ::-1], bar], n_sources=32, area=1500)
    >>> D.shape, bool(D[0, 1] < D[0, 2])
    ((3, 3), True)
    """
    ms = list(masks)
    if not ms:
        raise ValueError("masks: no shape given")
    cs = [None] * len(ms) if costs is None else list(costs)
    if len(cs) != len(ms):
        raise ValueError(f"costs: expected one per mask ({len(ms)}), got {len(cs)}")
    workers = (os.cpu_count() or 1) if workers is None else as_int("workers", workers, low=1)
    n = len(ms)
    ds: list[ShapeDescriptor | None] = [None] * n
    with ThreadPoolExecutor(max_workers=workers, thread_name_prefix="geodesia-shapes") as pool:
        futures = [pool.submit(describe, m, n_sources, area=area, cost=c, workers=1) for m, c in zip(ms, cs, strict=True)]
        for i, fut in enumerate(futures):
            ds[i] = fut.result()
            if progress is not None:
                progress(i + 1, 2 * n)
    rows = None if progress is None else (lambda done, _n: progress(n + done, 2 * n))
    return descriptor_distances(ds, weights, matching=matching, skip_cost=skip_cost, band=band, workers=workers, progress=rows)  # type: ignore[arg-type]


def _check(D: object, labels: object) -> tuple[np.ndarray, np.ndarray]:
    d = as_numeric("D", D).astype(np.float64)
    if d.ndim != 2 or d.shape[0] != d.shape[1]:
        raise ValueError(f"D: expected a square matrix, got shape {d.shape}")
    lab = np.asarray(labels)
    if lab.shape != (d.shape[0],):
        raise ValueError(f"labels: expected {d.shape[0]} labels (one per row of D), got shape {lab.shape}")
    return d, lab


def _ranked(d: np.ndarray) -> np.ndarray:
    """Each row's shapes nearest first, the query itself first (ties by index)."""
    d = d.copy()
    np.fill_diagonal(d, -np.inf)
    return np.argsort(d, axis=1, kind="stable")


def bullseye_score(D: object, labels: object, top: int | None = None) -> float:
    """The bull's-eye score: same-class shapes among each query's ``top`` nearest (the
    query included), over the number of same-class pairs.

    With ``top=None`` it is twice the class size (MPEG-7: 40 for 20 per class), which then
    must be the same for every class.

    Examples
    --------
    >>> D = np.array([[0, 1, 5, 5], [1, 0, 5, 5], [5, 5, 0, 1], [5, 5, 1, 0.0]])
    >>> bullseye_score(D, ["a", "a", "b", "b"], top=2)
    1.0
    """
    d, lab = _check(D, labels)
    _, inverse, counts = np.unique(lab, return_inverse=True, return_counts=True)
    if top is None:
        if len(set(counts.tolist())) != 1:
            raise ValueError("top: classes differ in size; give top explicitly")
        top = 2 * int(counts[0])
    top = as_int("top", top, low=1, high=len(lab))
    hits = (inverse[_ranked(d)[:, :top]] == inverse[:, None]).sum()
    return float(hits / counts[inverse].sum())


def top_k_counts(D: object, labels: object, k: int = 20) -> np.ndarray:
    """For each rank r = 1..k, how many queries have a same-class shape at rank r (the
    query itself left out).

    Examples
    --------
    >>> D = np.array([[0, 1, 2], [1, 0, 2], [2, 1, 0.0]])
    >>> top_k_counts(D, [0, 0, 1], k=2).tolist()
    [2, 0]
    """
    d, lab = _check(D, labels)
    k = as_int("k", k, low=1, high=len(lab) - 1)
    order = _ranked(d)[:, 1 : k + 1]
    return (lab[order] == lab[:, None]).sum(axis=0)


def precision_recall(D: object, labels: object) -> tuple[np.ndarray, np.ndarray]:
    """Mean precision and recall over the queries after 1, 2, ..., n - 1 retrieved shapes
    (the query itself left out).

    Returns
    -------
    (ndarray, ndarray)
        ``precision[r - 1]``, ``recall[r - 1]`` after ``r`` shapes.

    Examples
    --------
    >>> D = np.array([[0, 1, 2], [1, 0, 2], [2, 1, 0.0]])
    >>> p, r = precision_recall(D, ["a", "a", "b"])
    >>> p.round(3).tolist(), r.round(3).tolist()
    ([0.667, 0.333], [0.667, 0.667])
    """
    d, lab = _check(D, labels)
    rel = (lab[_ranked(d)[:, 1:]] == lab[:, None]).astype(np.float64)
    hits = np.cumsum(rel, axis=1)
    ranks = np.arange(1, rel.shape[1] + 1)
    n_rel = rel.sum(axis=1, keepdims=True)
    recall = np.divide(hits, n_rel, out=np.zeros_like(hits), where=n_rel > 0)
    return (hits / ranks).mean(axis=0), recall.mean(axis=0)
