"""Geodesic distance matrices: from sources on a mesh or a grid (one march per source, on
all cores), and shortest paths on a k-nearest-neighbour graph for point clouds and
high-dimensional data (Isomap's distances).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, dijkstra
from scipy.spatial import cKDTree

from .._validate import as_int, as_numeric, as_vertex_indices
from ..eikonal import march
from ..mesh.metric import MeshMetric, as_mesh_metric
from ..mesh.trimesh import TriMesh
from ..sampling.fps import grid_shape
from .stress import symmetrized

__all__ = ["distance_matrix", "distances_from", "graph_distances", "knn_graph"]

Progress = Callable[[int, int], object] | bool | None


def _n_vertices(domain: TriMesh | MeshMetric) -> int:
    return (domain.mesh if isinstance(domain, MeshMetric) else domain).n_vertices


def _sources(domain: object, sources: object) -> tuple[np.ndarray, bool]:
    """(sources, on_mesh): vertex indices (k,) on a mesh, integer grid points (k, ndim) on a grid."""
    if isinstance(domain, TriMesh | MeshMetric):
        return as_vertex_indices("sources", sources, _n_vertices(domain), allow_mask=True), True
    shape = grid_shape(domain)
    pts = as_numeric("sources", sources)
    if pts.ndim == 1 and len(shape) == 1:
        pts = pts[:, None]
    if pts.ndim != 2 or pts.shape[1] != len(shape) or not np.issubdtype(pts.dtype, np.integer):
        raise ValueError(f"sources: expected integer grid points of shape (k, {len(shape)}), got {pts.dtype} {pts.shape}")
    if (pts < 0).any() or (pts >= np.asarray(shape)).any():
        raise ValueError(f"sources: grid points outside the grid of shape {shape}")
    return pts.astype(np.int64), False


def _report(progress: Progress) -> Callable[[int, int], object] | None:
    if progress is True:
        return lambda done, total: print(f"\rgeodesia.embedding: {done}/{total} sources", end="" if done < total else "\n",
                                         file=sys.stderr, flush=True)  # fmt: skip
    if progress is None or progress is False:
        return None
    if not callable(progress):
        raise TypeError(f"progress: expected True, a callable (done, total) or None, got {type(progress).__name__}")
    return progress


def distances_from(
    domain: object,
    sources: object,
    *,
    dtype: type = np.float64,
    workers: int | None = None,
    progress: Progress = None,
    **march_kwargs: object,
) -> np.ndarray:
    """Geodesic distances from each source to every point, one march per source.

    Parameters
    ----------
    domain : TriMesh, MeshMetric, or anything :func:`geodesia.march` accepts on grids
    sources : array_like
        Mesh: vertex indices (k,). Grid: integer grid points (k, ndim).
    dtype : {numpy.float64, numpy.float32}
        Of the result (float32 halves the memory of large matrices).
    workers : int, optional
        Marches run at once (default: the CPU count). Each releases the GIL.
    progress : True or callable, optional
        ``True`` prints a counter; a callable is called as ``progress(done, total)`` after
        each batch of finished sources (an exception raised by it stops the run: the
        marches already running finish, the others are not started). Ctrl-C stops the run too.
    **march_kwargs
        Passed to :func:`geodesia.march` (``spacing``, ``mask``, ``order``...).

    Returns
    -------
    ndarray, shape (k, n_vertices) or (k,) + grid_shape
        ``inf`` where a point is unreachable.

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> sphere = geodesia.TriMesh.icosphere(3)
    >>> D = distances_from(sphere, [0, 5])
    >>> D.shape, bool(abs(D[0, 0]) < 1e-12)
    ((2, 642), True)
    """
    src, on_mesh = _sources(domain, sources)
    if dtype not in (np.float64, np.float32):
        raise TypeError(f"dtype: expected numpy.float64 or numpy.float32, got {dtype!r}")
    workers = (os.cpu_count() or 1) if workers is None else as_int("workers", workers, low=1)
    if "progress" in march_kwargs:
        raise TypeError("progress: this function's progress counts sources; the marches take none")
    report = _report(progress)
    shape = (_n_vertices(domain),) if on_mesh else grid_shape(domain)
    out = np.empty((len(src), *shape), dtype=dtype)
    if len(src) == 0:
        return out
    if on_mesh and "mask" not in march_kwargs:  # built once here, not by each worker thread
        domain = as_mesh_metric(domain).precompute()

    def one(i: int) -> None:
        seed = [int(src[i])] if on_mesh else src[i : i + 1]
        out[i] = march(domain, seed, **march_kwargs).distance

    with ThreadPoolExecutor(max_workers=int(workers), thread_name_prefix="geodesia-distances") as pool:
        pending = {pool.submit(one, i) for i in range(len(src))}
        done = 0
        try:
            while pending:
                finished, pending = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
                for f in finished:
                    f.result()
                done += len(finished)
                if report and finished:
                    report(done, len(src))
        except BaseException:
            for f in pending:
                f.cancel()
            raise
    return out


def distance_matrix(
    domain: object, points: object, *, dtype: type = np.float64, workers: int | None = None, progress: Progress = None,
    **march_kwargs: object,
) -> np.ndarray:
    """Geodesic distances between the given points of a mesh or a grid, (k, k), symmetric.

    One march per point (:func:`distances_from`), read at the other points; the matrix is
    symmetrised (fast marching's ``d(a, b)`` and ``d(b, a)`` differ by its
    discretisation error).

    Parameters
    ----------
    domain, dtype, workers, progress, **march_kwargs
        As for :func:`distances_from`.
    points : array_like
        Mesh: vertex indices (k,). Grid: integer grid points (k, ndim).

    Returns
    -------
    ndarray, shape (k, k)

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> D = distance_matrix(np.ones((50, 50)), [[0, 0], [0, 30], [40, 0]])
    >>> np.round(D, 2).tolist()
    [[0.0, 30.0, 40.0], [30.0, 0.0, 50.0], [40.0, 50.0, 0.0]]
    """
    src, on_mesh = _sources(domain, points)
    rows = distances_from(domain, src, dtype=dtype, workers=workers, progress=progress, **march_kwargs)
    return symmetrized(rows[:, src] if on_mesh else rows[(slice(None), *src.T)])


def knn_graph(X: object, n_neighbors: int) -> sp.csr_matrix:
    """The symmetric k-nearest-neighbour graph of the rows of ``X``, edges weighted by
    their Euclidean length (an edge where either point is among the other's neighbours).

    Parameters
    ----------
    X : array_like, shape (n, d)
        Finite points (an image library: one flattened image per row).
    n_neighbors : int
        k, in ``[1, n - 1]``.

    Returns
    -------
    scipy.sparse.csr_matrix, shape (n, n)
        Zero-length edges (duplicate points) are stored explicitly, so that
        ``scipy.sparse.csgraph`` sees them.

    Examples
    --------
    >>> import numpy as np
    >>> G = knn_graph(np.array([[0.0], [1.0], [3.0]]), 1)
    >>> G.toarray().tolist()
    [[0.0, 1.0, 0.0], [1.0, 0.0, 2.0], [0.0, 2.0, 0.0]]
    >>> knn_graph(np.array([[0.0], [0.0], [5.0]]), 1).nnz   # a duplicate keeps its zero-length edge
    4
    """
    x = as_numeric("X", X).astype(np.float64)
    if x.ndim != 2 or len(x) < 2:
        raise ValueError(f"X: expected points of shape (n, d) with n >= 2, got {x.shape}")
    if not np.isfinite(x).all():
        raise ValueError("X: non-finite coordinates")
    n = len(x)
    k = as_int("n_neighbors", n_neighbors, low=1, high=n - 1)
    dist, idx = cKDTree(x).query(x, k=k + 1)
    rows = np.repeat(np.arange(n), k + 1)
    cols, lengths = idx.ravel(), dist.ravel()
    other = cols != rows  # a duplicate point may come before the point itself
    rows, cols, lengths = rows[other], cols[other], lengths[other]
    # both directions, each edge once; duplicates keep their zero-length edge (stored explicitly)
    keys, first = np.unique(np.concatenate([rows * n + cols, cols * n + rows]), return_index=True)
    values = np.concatenate([lengths, lengths])[first]
    indptr = np.searchsorted(keys // n, np.arange(n + 1))
    return sp.csr_matrix((values, keys % n, indptr), shape=(n, n))


def graph_distances(X: object, n_neighbors: int) -> np.ndarray:
    """Shortest-path distances on the k-nearest-neighbour graph of ``X`` (Dijkstra), (n, n).

    Parameters
    ----------
    X, n_neighbors
        As for :func:`knn_graph`.

    Returns
    -------
    ndarray, shape (n, n)
        Symmetric; ``ValueError`` naming ``n_neighbors`` when the graph is not connected.

    Examples
    --------
    >>> import numpy as np
    >>> graph_distances(np.array([[0.0], [1.0], [3.0]]), 1).tolist()
    [[0.0, 1.0, 3.0], [1.0, 0.0, 2.0], [3.0, 2.0, 0.0]]
    """
    G = knn_graph(X, n_neighbors)
    n_parts, _ = connected_components(G, directed=False)
    if n_parts > 1:
        raise ValueError(f"n_neighbors: the {n_neighbors}-nearest-neighbour graph has {n_parts} connected pieces; raise it")
    return symmetrized(dijkstra(G, directed=False))
