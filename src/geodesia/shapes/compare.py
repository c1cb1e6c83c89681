"""Distances between descriptors: L1, chi-square, and the 1-D Wasserstein (earth mover's)
distance, for single vectors or for one query against many rows at once.

Histograms are compared bin by bin (L1, chi-square); quantile vectors by their mean
absolute difference, which is the 1-D Wasserstein distance between the distributions they
sample (``W1 = integral |F^-1(p) - G^-1(p)| dp``); histograms on a common set of bins by
the L1 distance of their cumulative sums (W1 again, in units of the bin width).
"""

from __future__ import annotations

import numpy as np

from .._validate import as_numeric

__all__ = ["chi_square", "l1", "wasserstein_1d", "wasserstein_histograms"]


def _pair(a: object, b: object) -> tuple[np.ndarray, np.ndarray]:
    x = as_numeric("a", a).astype(np.float64)
    y = as_numeric("b", b).astype(np.float64)
    if x.shape[-1:] != y.shape[-1:]:
        raise ValueError(f"b: last axis of length {y.shape[-1:]} does not match a's {x.shape[-1:]}")
    if not (np.isfinite(x).all() and np.isfinite(y).all()):
        raise ValueError("a, b: values must be finite")
    return x, y


def l1(a: object, b: object) -> np.ndarray | float:
    """Sum of absolute differences along the last axis (broadcasting).

    Examples
    --------
    >>> l1([0.5, 0.5, 0.0], [0.0, 0.5, 0.5])
    1.0
    """
    x, y = _pair(a, b)
    d = np.abs(x - y).sum(axis=-1)
    return float(d) if d.ndim == 0 else d


def chi_square(a: object, b: object) -> np.ndarray | float:
    """``1/2 sum (a - b)^2 / (a + b)`` along the last axis (0/0 counts 0); in [0, 1] for
    normalised histograms.

    Examples
    --------
    >>> chi_square([0.5, 0.5, 0.0], [0.0, 0.5, 0.5])
    0.5
    """
    x, y = _pair(a, b)
    if (x < 0).any() or (y < 0).any():
        raise ValueError("a, b: chi-square compares non-negative histograms")
    s = x + y
    d = 0.5 * np.divide((x - y) ** 2, s, out=np.zeros(np.broadcast_shapes(x.shape, y.shape)), where=s > 0).sum(axis=-1)
    return float(d) if d.ndim == 0 else d


def wasserstein_1d(a: object, b: object) -> np.ndarray | float:
    """W1 between two distributions given by quantile vectors at the same equally spaced
    levels: the mean absolute difference along the last axis.

    Examples
    --------
    >>> q = np.linspace(0.05, 0.95, 10)
    >>> round(wasserstein_1d(q, q + 0.25), 6)   # a shift by 0.25
    0.25
    """
    x, y = _pair(a, b)
    d = np.abs(x - y).mean(axis=-1)
    return float(d) if d.ndim == 0 else d


def wasserstein_histograms(a: object, b: object, bin_width: float = 1.0) -> np.ndarray | float:
    """W1 between normalised histograms on the same bins: the L1 distance of their
    cumulative sums, times ``bin_width``.

    Examples
    --------
    >>> wasserstein_histograms([1.0, 0.0, 0.0], [0.0, 0.0, 1.0])   # two bins apart
    2.0
    """
    x, y = _pair(a, b)
    d = np.abs(np.cumsum(x, axis=-1) - np.cumsum(y, axis=-1)).sum(axis=-1) * float(bin_width)
    return float(d) if d.ndim == 0 else d
