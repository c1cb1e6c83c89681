"""Manifold learning: Isomap (Tenenbaum, de Silva and Langford 2000) and Laplacian
eigenmaps (Belkin and Niyogi 2003), for point clouds and image libraries.

Isomap is classical MDS of the shortest-path distances of a k-nearest-neighbour graph: it
unrolls data that lie on a curved but flat (isometric to a convex planar domain) manifold.
Eigenmaps take the smallest non-trivial eigenvectors of a graph Laplacian, ``L y = l M y``:
local, cheaper, but not isometric. :func:`spectral_embedding` takes any Laplacian, e.g. the
cotangent Laplacian and mass matrix of a mesh (:mod:`geodesia.surface`).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import connected_components

from .._validate import as_positive
from .classical import as_dim, mds
from .distances import graph_distances, knn_graph
from .result import Embedding

__all__ = ["isomap", "laplacian_eigenmaps", "spectral_embedding"]


def isomap(X: object, n_neighbors: int, dim: int = 2) -> Embedding:
    """Isomap: classical MDS of the k-nearest-neighbour graph distances of ``X`` (n, d).

    Parameters
    ----------
    X : array_like, shape (n, d)
        The points (an image library: one flattened image per row).
    n_neighbors : int
        k of the graph; too small a k leaves it in pieces (``ValueError`` naming it).
    dim : int

    Returns
    -------
    Embedding
        ``method="isomap"``; ``stress`` against the graph distances.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 3 * np.pi, 200)
    >>> X = np.stack([t * np.cos(t), t * np.sin(t)], 1)    # a spiral: intrinsically a segment
    >>> arc = np.r_[0, np.cumsum(np.linalg.norm(np.diff(X, axis=0), axis=1))]
    >>> e = isomap(X, 5, dim=1)                             # unrolled: the arc length
    >>> bool(np.allclose(np.abs(e.coords[:, 0] - e.coords[0, 0]), arc, atol=1e-3 * arc[-1]))
    True
    """
    D = graph_distances(X, n_neighbors)
    e = mds(D, dim)
    return Embedding(coords=e.coords, method="isomap", stress=e.stress, eigenvalues=e.eigenvalues)


def spectral_embedding(L: object, M: object = None, dim: int = 2) -> Embedding:
    """The ``dim`` smallest non-constant eigenvectors of ``L y = l M y``.

    Parameters
    ----------
    L : sparse matrix, shape (n, n)
        A symmetric positive semi-definite Laplacian of a connected graph or mesh (its
        kernel: the constants).
    M : sparse matrix, shape (n, n), optional
        Symmetric positive definite mass (e.g. the degrees, or a mesh's vertex areas);
        default the identity.
    dim : int

    Returns
    -------
    Embedding
        ``method="eigenmaps"``, ``eigenvalues`` (the ``dim`` kept, ascending), each
        coordinate ``M``-normalised.

    Examples
    --------
    >>> import numpy as np, scipy.sparse as sp
    >>> n = 30
    >>> path = sp.diags([-np.ones(n - 1), -np.ones(n - 1)], [-1, 1])
    >>> L = sp.diags(-np.asarray(path.sum(axis=1)).ravel()) + path
    >>> e = spectral_embedding(L, dim=1)
    >>> bool(np.all(np.diff(e.coords[:, 0]) > 0) or np.all(np.diff(e.coords[:, 0]) < 0))  # the Fiedler vector: monotone
    True
    """
    if not sp.issparse(L):
        raise TypeError(f"L: expected a scipy.sparse matrix, got {type(L).__name__}")
    A = sp.csr_matrix(L, dtype=np.float64)
    n = A.shape[0]
    if A.shape != (n, n) or n < 3:
        raise ValueError(f"L: expected a square matrix of size at least 3, got {A.shape}")
    if abs(A - A.T).max() > 1e-10 * max(abs(A).max(), 1e-300):
        raise ValueError("L: not symmetric")
    B = sp.identity(n, format="csr") if M is None else sp.csr_matrix(M, dtype=np.float64)
    if B.shape != (n, n):
        raise ValueError(f"M: expected shape {(n, n)}, got {B.shape}")
    if not (B.diagonal() > 0).all() or abs(B - B.T).max() > 1e-10 * abs(B).max():
        raise ValueError("M: expected a symmetric mass matrix with a positive diagonal")
    n_parts, _ = connected_components(A != 0, directed=False)
    if n_parts > 1:
        raise ValueError(f"L: its graph has {n_parts} connected pieces (each adds a zero eigenvalue); embed each apart")
    dim = as_dim(dim, n)
    if dim > n - 2:
        raise ValueError(f"dim: expected at most n - 2 = {n - 2} (the constant is dropped), got {dim}")
    # shift-invert just below 0: the smallest eigenvalues first, L - sigma M positive definite
    sigma = -1e-8 * float(abs(A.diagonal()).mean() / max(abs(B.diagonal()).mean(), 1e-300))
    v0 = np.random.default_rng(0).standard_normal(n)
    w, V = spla.eigsh(A.tocsc(), k=dim + 1, M=B.tocsc(), sigma=sigma, which="LM", v0=v0)
    order = np.argsort(w)
    if w[order[0]] < -1e-6 * max(abs(float(w[order[-1]])), 1e-300):
        raise ValueError(f"L: negative eigenvalues ({w[order[0]]:.3g}): expected a positive semi-definite Laplacian (pass -L?)")
    w, V = w[order][1:], V[:, order][:, 1:]  # drop the constant
    V *= np.where(V[np.argmax(np.abs(V), axis=0), np.arange(dim)] < 0, -1.0, 1.0)  # a fixed sign
    return Embedding(coords=V, method="eigenmaps", eigenvalues=w)


def laplacian_eigenmaps(X: object, n_neighbors: int, dim: int = 2, *, sigma: float | None = None) -> Embedding:
    """Laplacian eigenmaps of the points ``X`` (n, d) on their k-nearest-neighbour graph.

    Parameters
    ----------
    X, n_neighbors, dim
        As for :func:`isomap`.
    sigma : float, optional
        Width of the heat-kernel weights ``exp(-|x_i - x_j|^2 / (2 sigma^2))`` on the
        graph's edges; default the median edge length. ``L = D - W``, ``M = D`` (the
        degrees): the random-walk normalisation of Belkin and Niyogi.

    Returns
    -------
    Embedding
        As :func:`spectral_embedding`'s.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 1, 100)
    >>> X = np.stack([np.cos(3 * t), np.sin(3 * t), t], 1)
    >>> e = laplacian_eigenmaps(X, 6, dim=1)
    >>> bool(abs(np.corrcoef(e.coords[:, 0], t)[0, 1]) > 0.95)
    True
    """
    G = knn_graph(X, n_neighbors)
    sigma = float(np.median(G.data)) if sigma is None else as_positive("sigma", sigma)
    if not sigma > 0:
        raise ValueError("X: the median neighbour distance is 0 (mostly duplicate points); give sigma")
    W = G.copy()
    W.data = np.exp(-(W.data**2) / (2.0 * sigma * sigma))
    degrees = np.asarray(W.sum(axis=1)).ravel()
    if not (degrees > 0).all():
        raise ValueError(f"sigma: {sigma:.3g} is too small, the weights of {int((degrees <= 0).sum())} point(s) underflow to 0")
    L = sp.diags(degrees) - W
    return spectral_embedding(L, sp.diags(degrees), dim)
