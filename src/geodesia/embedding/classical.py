"""Classical multidimensional scaling (Torgerson 1952) and its landmark version (de Silva
and Tenenbaum 2004).

Classical MDS double-centres the squared distances, ``B = -J D^2 J / 2`` with
``J = I - 11^T / n``, and takes the ``dim`` leading eigenvectors scaled by the square roots of
their eigenvalues: for Euclidean distances it recovers the points up to a rigid motion; for
geodesic distances it is the least-squares fit of the Gram matrix ("strain"), and the usual
start of SMACOF. Landmark MDS embeds ``k`` landmarks by classical MDS and places every other
point from its distances to them (a linear map of its squared distances): ``k`` marches
instead of ``n``, and ``O(k n)`` memory.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from .._validate import as_numeric
from .result import Embedding
from .stress import as_distance_matrix, landmark_stress, stress_of, symmetrized

__all__ = ["as_dim", "classical_mds", "landmark_mds", "mds"]

_DENSE_EIGH = 600  # up to this size LAPACK's eigh, above it Lanczos (eigsh) on the dense matrix


def as_dim(dim: object, n: int) -> int:
    """``dim`` checked as an integer in ``[1, n - 1]``.

    Examples
    --------
    >>> as_dim(2, 10)
    2
    """
    if isinstance(dim, bool) or not isinstance(dim, int | np.integer):
        raise TypeError(f"dim: expected an int, got {type(dim).__name__}")
    if not 1 <= int(dim) < n:
        raise ValueError(f"dim: expected 1 <= dim < {n} (fewer than the points), got {dim}")
    return int(dim)


def _top_eigenpairs(B: np.ndarray, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``dim`` largest eigenvalues of the symmetric ``B`` (descending) and their vectors."""
    n = len(B)
    if n <= _DENSE_EIGH or dim >= n - 1:
        w, V = sla.eigh(B, subset_by_index=[n - dim, n - 1])
    else:  # deterministic start vector: runs repeat bit for bit
        v0 = np.random.default_rng(0).standard_normal(n)
        w, V = spla.eigsh(B, k=dim, which="LA", v0=v0, tol=1e-12)
    order = np.argsort(w)[::-1]
    return w[order], V[:, order]


def classical_mds(D2: np.ndarray, dim: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(coords, eigenvalues, eigenvectors) of classical MDS on the squared distances ``D2``
    (checked arrays; :func:`mds` is the public entry).

    Examples
    --------
    >>> D2 = np.array([[0.0, 1, 4], [1, 0, 1], [4, 1, 0]])  # three points on a line
    >>> np.round(classical_mds(D2, 1)[1], 12).tolist()
    [2.0]
    """
    B = -0.5 * D2
    B -= B.mean(axis=0)[None, :]
    B -= B.mean(axis=1)[:, None]
    B = 0.5 * (B + B.T)
    w, V = _top_eigenpairs(B, dim)
    return V * np.sqrt(np.maximum(w, 0.0)), w, V


def mds(D: object, dim: int = 2) -> Embedding:
    """Classical MDS of a distance matrix.

    Parameters
    ----------
    D : array_like, shape (n, n)
        Symmetric distances with a zero diagonal (all finite: classical MDS has no weights;
        use :func:`~geodesia.embedding.smacof` with weights for missing pairs).
    dim : int
        Dimension of the embedding.

    Returns
    -------
    Embedding
        ``coords`` (n, dim), centred, axes along the principal directions;
        ``eigenvalues`` of the double-centred matrix (negative ones mean ``D`` is not
        Euclidean in that direction: those coordinates are 0); ``stress`` of the fit.

    Examples
    --------
    >>> import numpy as np
    >>> X = np.array([[0.0, 0], [4, 0], [4, 3], [0, 3]])
    >>> D = np.linalg.norm(X[:, None] - X[None], axis=-1)
    >>> e = mds(D, 2)
    >>> e.stress < 1e-12, np.allclose(np.linalg.norm(e.coords[:, None] - e.coords[None], axis=-1), D)
    (True, True)
    """
    Dm = as_distance_matrix(D)
    if not np.isfinite(Dm).all():
        raise ValueError("D: classical MDS needs every distance; give smacof weights 0 for the missing pairs")
    dim = as_dim(dim, len(Dm))
    coords, w, _ = classical_mds(Dm * Dm, dim)
    return Embedding(coords=coords, method="mds", stress=stress_of(coords, Dm), eigenvalues=w)


def landmark_mds(D: object, landmarks: object, dim: int = 2) -> Embedding:
    """Landmark MDS: every point placed from its distances to ``k`` landmarks.

    Parameters
    ----------
    D : array_like, shape (k, n)
        Distances from each landmark (row) to every point (column).
    landmarks : array_like of int, shape (k,)
        The column of each landmark (``D[:, landmarks]`` is the landmarks' own k x k
        matrix: zero diagonal, symmetric to 5 %, symmetrised here since marched distances
        differ slightly both ways). At least ``dim + 1`` landmarks, not all in a
        ``dim - 1`` dimensional position (farthest-point samples are a good choice).
    dim : int

    Returns
    -------
    Embedding
        ``coords`` (n, dim); ``stress`` over the k x n known pairs; ``eigenvalues`` of the
        landmarks' classical MDS.

    Examples
    --------
    >>> import numpy as np
    >>> X = np.random.default_rng(0).random((50, 2))
    >>> D = np.linalg.norm(X[:, None] - X[None], axis=-1)
    >>> e = landmark_mds(D[[0, 10, 20, 30]], [0, 10, 20, 30], 2)
    >>> bool(e.stress < 1e-10)
    True
    """
    Dk = as_numeric("D", D).astype(np.float64)
    if Dk.ndim != 2 or Dk.shape[0] < 2 or Dk.shape[1] < Dk.shape[0]:
        raise ValueError(f"D: expected shape (k, n) with 2 <= k <= n, got {Dk.shape}")
    if not np.isfinite(Dk).all() or (Dk < 0).any():
        raise ValueError("D: expected finite, non-negative distances (is every point reachable from every landmark?)")
    k, n = Dk.shape
    lm = np.asarray(landmarks)
    if lm.shape != (k,) or not np.issubdtype(lm.dtype, np.integer) or lm.min() < 0 or lm.max() >= n or len(np.unique(lm)) != k:
        raise ValueError(f"landmarks: expected {k} distinct column indices in [0, {n}), one per row of D")
    dim = as_dim(dim, k)
    block = Dk[:, lm]
    scale = max(float(block.max()), 1e-300)
    if np.abs(np.diagonal(block)).max() > 1e-9 * scale:
        raise ValueError("landmarks: D[i, landmarks[i]] must be 0 (row i holds the distances from landmarks[i])")
    if np.abs(block - block.T).max() > 0.05 * scale:
        raise ValueError("D: the landmarks' own distances D[:, landmarks] are not symmetric (more than 5 % apart)")
    Dl = as_distance_matrix(symmetrized(block), name="D[:, landmarks]")  # marched: d(a, b) and d(b, a) differ a little
    D2 = Dl * Dl
    _, w, V = classical_mds(D2, dim)
    if not (w > 1e-12 * max(float(w[0]), 1e-300)).all():
        raise ValueError(f"landmarks: they span fewer than dim = {dim} dimensions (eigenvalues {w.tolist()}); choose more or others")
    pinv = V / np.sqrt(w)  # (k, dim): the pseudo-inverse transpose of the landmarks' coordinates
    coords = -0.5 * ((Dk * Dk) - D2.mean(axis=1)[:, None]).T @ pinv
    coords -= coords.mean(axis=0)
    return Embedding(coords=coords, method="landmark_mds", stress=landmark_stress(coords, lm, Dk), eigenvalues=w)
