"""Normalised stress of an embedding against the distances it should reproduce."""

from __future__ import annotations

import numpy as np

from .._validate import as_numeric

__all__ = ["as_distance_matrix", "as_weights", "cross_distances", "landmark_stress", "normalized_stress", "pairwise", "stress_from_distances",
           "stress_of", "symmetrized"]  # fmt: skip


def as_distance_matrix(D: object, *, name: str = "D") -> np.ndarray:
    """``D`` checked as a square, symmetric, non-negative distance matrix with a zero
    diagonal (float64; ``inf`` is allowed where no distance is known, for weights 0).

    Examples
    --------
    >>> as_distance_matrix([[0, 1], [1, 0]]).dtype
    dtype('float64')
    """
    arr = as_numeric(name, D).astype(np.float64)
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1] or arr.shape[0] < 2:
        raise ValueError(f"{name}: expected a square (n, n) distance matrix with n >= 2, got shape {arr.shape}")
    if np.isnan(arr).any():
        raise ValueError(f"{name}: {int(np.isnan(arr).sum())} NaN value(s)")
    if (arr < 0).any():
        raise ValueError(f"{name}: {int((arr < 0).sum())} negative distance(s)")
    if np.any(np.diagonal(arr) != 0):
        raise ValueError(f"{name}: the diagonal must be zero (the distance of a point to itself)")
    finite = np.isfinite(arr)
    scale = float(np.abs(arr[finite]).max()) if finite.any() else 0.0
    if not np.array_equal(finite, finite.T) or np.abs(np.where(finite, arr - arr.T, 0.0)).max() > 1e-9 * max(scale, 1e-300):
        raise ValueError(f"{name}: not symmetric (use (D + D.T) / 2 for a one-sided geodesic matrix)")
    return np.where(finite, 0.5 * (arr + arr.T), np.inf)


def as_weights(weights: object, D: np.ndarray) -> np.ndarray:
    """The pair weights: ``weights`` checked (symmetric, non-negative, finite, shape of
    ``D``), or ones; zero wherever ``D`` is infinite (pairs without a distance).

    Examples
    --------
    >>> as_weights(None, np.array([[0.0, np.inf], [np.inf, 0.0]])).tolist()
    [[0.0, 0.0], [0.0, 0.0]]
    """
    if weights is None:
        W = np.ones_like(D)
    else:
        W = as_numeric("weights", weights).astype(np.float64)
        if W.shape != D.shape:
            raise ValueError(f"weights: expected the shape of D {D.shape}, got {W.shape}")
        if not np.isfinite(W).all() or (W < 0).any():
            raise ValueError("weights: expected finite, non-negative values")
        if np.abs(W - W.T).max() > 1e-12 * max(float(W.max()), 1e-300):
            raise ValueError("weights: not symmetric")
    W = np.where(np.isfinite(D), W, 0.0)
    np.fill_diagonal(W, 0.0)
    return W


def normalized_stress(X: object, D: object, weights: object = None) -> float:
    """Kruskal's stress-1 of the points ``X`` (n, dim) against the distances ``D`` (n, n):
    ``sqrt(sum w (|x_i - x_j| - D_ij)^2 / sum w D_ij^2)`` over all pairs (0: a perfect fit).

    Examples
    --------
    >>> import numpy as np
    >>> X = np.array([[0.0, 0], [3, 0], [0, 4]])
    >>> D = np.linalg.norm(X[:, None] - X[None], axis=-1)
    >>> normalized_stress(X, D), round(normalized_stress(2 * X, D), 6)
    (0.0, 1.0)
    """
    Dm = as_distance_matrix(D)
    x = as_numeric("X", X).astype(np.float64)
    if x.ndim != 2 or len(x) != len(Dm):
        raise ValueError(f"X: expected shape ({len(Dm)}, dim), got {x.shape}")
    W = as_weights(weights, Dm)
    return stress_of(x, np.where(W > 0, Dm, 0.0), W)


def stress_of(x: np.ndarray, D: np.ndarray, W: np.ndarray | None = None) -> float:
    """:func:`normalized_stress` on checked arrays: ``D`` finite where ``W > 0`` (and zero
    elsewhere), ``W`` None for unit weights on every pair.

    Examples
    --------
    >>> stress_of(np.array([[0.0], [2.0]]), np.array([[0.0, 1.0], [1.0, 0.0]]))
    1.0
    """
    return stress_from_distances(pairwise(x), D, W)


def stress_from_distances(d: np.ndarray, D: np.ndarray, W: np.ndarray | None = None) -> float:
    """Normalised stress of the embedded distances ``d`` against ``D`` (same shape; ``W``
    weights or None for ones): ``sqrt(sum W (d - D)^2 / sum W D^2)``, 0 when ``D`` is 0.

    Examples
    --------
    >>> stress_from_distances(np.array([2.0]), np.array([1.0]))
    1.0
    """
    if W is None:
        num, den = float(np.sum((d - D) ** 2)), float(np.sum(D * D))
    else:
        num, den = float(np.sum(W * (d - D) ** 2)), float(np.sum(W * D * D))
    return float(np.sqrt(num / den)) if den > 0 else 0.0


def landmark_stress(x: np.ndarray, landmarks: np.ndarray, D: np.ndarray) -> float:
    """Normalised stress over the ``k x n`` pairs of ``D`` (k, n): the distances from the
    points ``landmarks`` to every point of ``x`` (n, dim).

    Examples
    --------
    >>> x = np.array([[0.0], [1.0], [3.0]])
    >>> landmark_stress(x, np.array([0]), np.array([[0.0, 1.0, 3.0]]))
    0.0
    """
    return stress_from_distances(cross_distances(x[landmarks], x), D)


def symmetrized(D: np.ndarray) -> np.ndarray:
    """``(D + D^T) / 2`` with a zero diagonal (marched distances differ a little both ways).

    Examples
    --------
    >>> symmetrized(np.array([[1.0, 2.0], [4.0, 0.0]])).tolist()
    [[0.0, 3.0], [3.0, 0.0]]
    """
    S = 0.5 * (D + D.T)
    np.fill_diagonal(S, 0.0)
    return S


def cross_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Euclidean distances between the rows of ``a`` (k, dim) and of ``b`` (n, dim), (k, n),
    by the Gram matrix: no (k, n, dim) temporary.

    Examples
    --------
    >>> cross_distances(np.array([[0.0, 0]]), np.array([[3.0, 4], [0, 1]])).tolist()
    [[5.0, 1.0]]
    """
    d2 = np.einsum("ij,ij->i", a, a)[:, None] + np.einsum("ij,ij->i", b, b)[None, :] - 2.0 * (a @ b.T)
    return np.sqrt(np.maximum(d2, 0.0, out=d2), out=d2)


def pairwise(x: np.ndarray) -> np.ndarray:
    """Euclidean distances between the rows of ``x``, (n, n), by the Gram matrix (exact
    zeros on the diagonal).

    Examples
    --------
    >>> pairwise(np.array([[0.0, 0], [3, 4]])).tolist()
    [[0.0, 5.0], [5.0, 0.0]]
    """
    d = cross_distances(x, x)
    np.fill_diagonal(d, 0.0)
    return d
