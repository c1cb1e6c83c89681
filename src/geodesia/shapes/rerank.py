"""Re-ranking of a retrieval by diffusion on the k-nearest-neighbour graph of the
collection (a locally constrained diffusion process, after Yang, Koknar-Tezel and Latecki,
CVPR 2009): two shapes are close when their neighbourhoods are. It uses the whole
collection's distances, so its scores are reported apart from the plain ones.
"""

from __future__ import annotations

import numpy as np

from .._validate import as_int, as_numeric

__all__ = ["rerank"]


def rerank(D: object, k: int = 8, iterations: int = 5) -> np.ndarray:
    """Distances re-ranked by kNN-graph diffusion.

    ``W_ij = exp(-D_ij^2 / (sigma_i sigma_j))`` with ``sigma_i`` the distance of ``i`` to its
    k-th neighbour; ``P`` keeps each row's ``k`` largest affinities, normalised to sum 1;
    ``A <- P A P^T`` from ``A = W``, ``iterations`` times. Returns ``max(A) - A``.

    Parameters
    ----------
    D : array_like, shape (n, n)
        Symmetric, non-negative distances (zero diagonal).
    k : int
        Neighbours kept, in ``[1, n - 1]``.
    iterations : int
        Diffusion steps (>= 0).

    Returns
    -------
    ndarray, shape (n, n)
        New distances: smaller is closer (symmetric).

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> x = np.concatenate([rng.normal(0, 1, 20), rng.normal(6, 1, 20)])
    >>> R = rerank(np.abs(x[:, None] - x[None]), k=5)
    >>> bool(R[:20, :20].mean() < R[:20, 20:].mean())
    True
    """
    d = as_numeric("D", D).astype(np.float64)
    if d.ndim != 2 or d.shape[0] != d.shape[1] or not np.isfinite(d).all() or (d < 0).any():
        raise ValueError(f"D: expected a square matrix of finite distances >= 0, got shape {d.shape}")
    n = len(d)
    k = as_int("k", k, low=1, high=n - 1)
    iterations = as_int("iterations", iterations, low=0)
    d = 0.5 * (d + d.T)
    np.fill_diagonal(d, 0.0)
    sigma = np.maximum(np.sort(d, axis=1)[:, k], 1e-12)
    w = np.exp(-(d**2) / (sigma[:, None] * sigma[None, :]))
    keep = np.argsort(-w, axis=1, kind="stable")[:, : k + 1]  # the point itself and its k neighbours
    p = np.zeros_like(w)
    rows = np.arange(n)[:, None]
    p[rows, keep] = w[rows, keep]
    p /= p.sum(axis=1, keepdims=True)
    a = w
    for _ in range(iterations):
        a = p @ a @ p.T
    a = 0.5 * (a + a.T)
    return float(a.max()) - a
