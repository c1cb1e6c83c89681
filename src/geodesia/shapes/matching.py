"""Contour matching: the distance between two shapes' per-sample contour histograms.

Both matchings compare sample ``i`` of one contour with sample ``j`` of the other by the
squared Hellinger distance of their histograms, ``1 - <sqrt a_i, sqrt b_j>`` (in [0, 1]),
and try the other contour both ways round (its mirror image: order reversed):

* ``"cyclic"``: the rigid alignment, ``j = i + s``; the cost is the mean over ``i``,
  minimised over every shift ``s``. All the shifts of a block of queries against every shape
  come from one FFT product (circular cross-correlation of the square-rooted histograms).
* ``"dp"``: the order-preserving matching of Ling and Jacobs (2007) by dynamic programming
  in the C++ core: each sample is matched at most once and in contour order, a sample left
  out costs ``skip_cost``, and ``|i - j| <= band`` after the best cyclic shift of each
  orientation (the starting point); the smaller of the two orientations' costs over ``k``.
  Parts that stretch or shrink along the contour (a leg bent, a longer neck) shift the
  correspondence by a few samples, which the rigid alignment cannot follow. It costs about
  ``k * band * bins`` operations per pair: 700 shapes take a minute or two on 2 cores.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .. import _core
from .._validate import as_int, as_positive
from .descriptors import ShapeDescriptor

__all__ = ["MATCHINGS", "contour_distances"]

#: The contour matchings of :func:`contour_distances`.
MATCHINGS = ("cyclic", "dp")

Progress = Callable[[int, int], object] | None


def _square_roots(descriptors: Sequence[ShapeDescriptor]) -> tuple[np.ndarray, np.ndarray]:
    """(n, k, bins) float32 square roots of the contour histograms, and of the mirrored ones."""
    ks = {d.contour.shape for d in descriptors}
    if len(ks) != 1:
        raise ValueError(f"descriptors: contour histograms differ in shape ({sorted(ks)}); describe all with the same settings")
    h = np.sqrt(np.stack([d.contour for d in descriptors]).astype(np.float32))
    hm = np.sqrt(np.stack([d.mirrored for d in descriptors]).astype(np.float32))
    return h, hm


def _alignments(f: np.ndarray, fm: np.ndarray, rows: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """For the given queries against every shape, in both orientations: the largest
    correlation ``sum_i <a_i, b_(i+s)>`` over the shifts ``s`` and its shift, (2, q, n) each.

    Per frequency, one matrix product of the queries' spectra with every shape's
    (``conj(A_f) B_f^T``, BLAS); the inverse FFT along the frequencies gives every shift.
    """
    q = np.conj(f[rows]).transpose(1, 0, 2)  # (freq, q, B)
    best, shift = [], []
    for target in (f, fm):
        corr = np.fft.irfft(q @ target.transpose(1, 2, 0), n=k, axis=0)  # (shift, q, n)
        best.append(corr.max(axis=0))
        shift.append(corr.argmax(axis=0))
    return np.stack(best), np.stack(shift)


def _cyclic_and_starts(h: np.ndarray, hm: np.ndarray, workers: int, progress: Progress) -> tuple[np.ndarray, np.ndarray]:
    """The cyclic distances (n, n) and each pair's best shift per orientation (2, n, n)."""
    n, k = h.shape[:2]
    f = np.fft.rfft(h, axis=1).astype(np.complex64)
    fm = np.fft.rfft(hm, axis=1).astype(np.complex64)
    size = max(1, min(64, -(-n // workers)))  # rows per block: (k, size, n) floats at a time
    blocks = [np.arange(i, min(i + size, n)) for i in range(0, n, size)]
    dist = np.zeros((n, n))
    starts = np.zeros((2, n, n), np.int64)
    with ThreadPoolExecutor(max_workers=workers, thread_name_prefix="geodesia-shapes") as pool:
        done = 0
        for rows, (best, shift) in zip(blocks, pool.map(lambda r: _alignments(f, fm, r, k), blocks), strict=True):
            dist[rows] = np.clip(1.0 - best.max(axis=0) / k, 0.0, None)
            starts[:, rows] = shift
            done += len(rows)
            if progress is not None:
                progress(done, n)
    return dist, starts


def _dp(
    h: np.ndarray, hm: np.ndarray, starts: np.ndarray, skip: float, band: int, workers: int, progress: Progress
) -> np.ndarray:
    """DP matching costs of every pair i < j (query i), both orientations, (n, n) symmetric."""
    n = len(h)
    out = np.zeros((n, n))
    # blocks of query rows holding about the same number of pairs, for progress and Ctrl-C
    edges = np.searchsorted(np.cumsum(np.arange(n - 1, -1, -1)), np.linspace(0, n * (n - 1) / 2, 21)[1:-1])
    for rows in np.split(np.arange(n), np.unique(edges + 1)):
        i, j = (a.ravel() for a in np.meshgrid(rows, np.arange(n), indexing="ij"))
        keep = j > i
        i, j = i[keep], j[keep]
        if len(i):
            pairs = np.ascontiguousarray(np.stack([i, j], axis=1))
            cost = np.minimum(
                *(_core.match_contours(a=h, b=b, pairs=pairs, start=np.ascontiguousarray(s[i, j]), skip=skip,
                                       band=band, threads=workers) for b, s in ((h, starts[0]), (hm, starts[1])))
            )  # fmt: skip
            out[i, j] = out[j, i] = np.maximum(cost, 0.0)
        if progress is not None and len(rows):
            progress(int(rows[-1]) + 1, n)
    return out


def contour_distances(
    descriptors: Sequence[ShapeDescriptor],
    *,
    matching: str = "dp",
    skip_cost: float = 0.15,
    band: int = 20,
    workers: int | None = None,
    progress: Progress = None,
) -> np.ndarray:
    """The (n, n) contour distances between descriptors (symmetric, zero diagonal).

    Parameters
    ----------
    descriptors : sequence of ShapeDescriptor
        Made with the same settings (the same number of contour samples and bins).
    matching : {"dp", "cyclic"}
        The order-preserving DP matching (default) or the rigid cyclic alignment (see the
        module's docstring).
    skip_cost : float
        ``"dp"``: the cost of a sample left out, ``>= 0`` (a matched pair costs at most 1).
        The default and ``band`` scored best on the MPEG-7 development subset
        (``benchmarks/RESULTS_shapes.md``).
    band : int
        ``"dp"``: the largest offset ``|i - j|`` along the contours after the alignment, ``>= 1``.
    workers : int, optional
        Threads (default all cores).
    progress : callable, optional
        ``progress(done, n)``: rows aligned, then (``"dp"``) rows matched.

    Returns
    -------
    ndarray, shape (n, n)
        In [0, 1] (``"cyclic"``) or ``[0, 1 + skip_cost]`` (``"dp"``).

    Examples
    --------
    >>> from geodesia.shapes import describe
    >>> sq = np.zeros((40, 40), bool); sq[8:32, 8:32] = True
    >>> bar = np.zeros((40, 40), bool); bar[16:24, 4:36] = True
    >>> D = contour_distances([describe(m, 32, area=None) for m in (sq, sq.T.copy(), bar)])
    >>> bool(D[0, 1] < 1e-6 < D[0, 2])
    True
    """
    if matching not in MATCHINGS:
        raise ValueError(f"matching: expected one of {MATCHINGS}, got {matching!r}")
    skip = as_positive("skip_cost", skip_cost, allow_zero=True)
    band = as_int("band", band, low=1)
    workers = (os.cpu_count() or 1) if workers is None else as_int("workers", workers, low=1)
    ds = list(descriptors)
    if not ds or not all(isinstance(d, ShapeDescriptor) for d in ds):
        raise TypeError("descriptors: expected a non-empty sequence of ShapeDescriptor")
    h, hm = _square_roots(ds)
    if matching == "cyclic":
        dist, _ = _cyclic_and_starts(h, hm, workers, progress)
        dist = 0.5 * (dist + dist.T)
        np.fill_diagonal(dist, 0.0)
        return dist
    n = len(ds)
    half = None if progress is None else (lambda done, _n: progress(done // 2, n))
    _, starts = _cyclic_and_starts(h, hm, workers, half)
    rest = None if progress is None else (lambda done, _n: progress((n + done) // 2, n))
    return _dp(h, hm, starts, skip, band, workers, rest)
