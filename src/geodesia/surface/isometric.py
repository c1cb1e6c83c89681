"""A mesh's vertices placed in R^dim so that Euclidean distances match geodesic ones: the
common step of geodesic flattening (dim 2) and of bending-invariant canonical forms (dim 3).

Geodesic distances come from fast marching on the mesh (:mod:`geodesia.embedding.distances`):
all pairs for small meshes, else from ``k`` farthest-point landmarks. The landmarks are
embedded by SMACOF (started from classical MDS) or by classical MDS alone; every other
vertex is placed from its distances to them: landmark MDS, moved onto the SMACOF landmarks
by a least-squares similarity, then a few per-point stress-majorisation steps against the
fixed landmarks (each point's own Guttman transform).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

import numpy as np

from .._validate import as_int
from ..embedding.classical import as_dim, landmark_mds, mds
from ..embedding.distances import distances_from
from ..embedding.majorization import check_options, smacof
from ..embedding.result import Embedding
from ..embedding.stress import cross_distances, landmark_stress, symmetrized
from ..mesh.trimesh import TriMesh
from ..sampling.fps import farthest_point_sampling
from .operators import check_mesh

__all__ = ["ALL_PAIRS_MAX", "geodesic_embedding"]

ALL_PAIRS_MAX = 2000  # up to this many vertices, every pair by default; above, landmarks
_DEFAULT_LANDMARKS = 600
_PLACE_STEPS = 30


def _similarity(src: np.ndarray, dst: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """(scale s, rotation/reflection R, translation t) minimising |s src R + t - dst|."""
    ms, md = src.mean(axis=0), dst.mean(axis=0)
    a, b = src - ms, dst - md
    U, S, Vt = np.linalg.svd(a.T @ b)
    R = U @ Vt
    s = float(S.sum() / max(np.sum(a * a), 1e-300))
    return s, R, md - s * ms @ R


def _place(Y: np.ndarray, Dk: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Each column point of ``Dk`` (k, n) moved by stress majorisation against the fixed
    landmark coordinates ``Y`` (k, dim), from ``X`` (n, dim): ``x <- mean_l (y_l + D_l
    (x - y_l) / |x - y_l|)``, written with (k, n) matrices only."""
    k, ybar = len(Y), Y.mean(axis=0)
    scale = max(float(np.abs(Y).max()), 1e-300)
    for _ in range(_PLACE_STEPS):
        dist = cross_distances(Y, X)
        with np.errstate(divide="ignore", invalid="ignore"):  # at a landmark (cancellation): no pull from it
            ratio = np.where(dist > 1e-7 * scale, Dk / dist, 0.0)
        X = ybar + ratio.mean(axis=0)[:, None] * X - (ratio.T @ Y) / k
    return X


def _landmark_count(mesh: TriMesh, n_landmarks: object) -> int | None:
    """How many landmarks (None: every vertex), checked."""
    n = mesh.n_vertices
    if n_landmarks is None:
        return None if n <= ALL_PAIRS_MAX else min(_DEFAULT_LANDMARKS, n)
    count = as_int("n_landmarks", n_landmarks, low=4, high=n)
    return None if count == n else count


def geodesic_embedding(
    mesh: TriMesh,
    dim: int,
    method: Literal["smacof", "mds"] = "smacof",
    *,
    n_landmarks: int | None = None,
    max_iterations: int = 300,
    tolerance: float = 1e-6,
    workers: int | None = None,
    progress: Callable[[str, int, int], object] | None = None,
) -> tuple[Embedding, np.ndarray | None]:
    """The vertices of ``mesh`` embedded in R^dim from their geodesic distances.

    Parameters
    ----------
    mesh : TriMesh
        A connected mesh (every vertex reachable from every other).
    dim : int
    method : {"smacof", "mds"}
        Stress majorisation started from classical MDS, or classical MDS alone.
    n_landmarks : int, optional
        Sources of the geodesic distances: default every vertex up to
        ``ALL_PAIRS_MAX`` vertices, else 600 farthest-point samples.
    max_iterations, tolerance
        SMACOF's (see :func:`geodesia.embedding.smacof`).
    workers : int, optional
        Marches at once (default: the CPU count).
    progress : callable, optional
        ``progress(stage, done, total)``, stage ``"distances"`` or ``"smacof"``.

    Returns
    -------
    (Embedding, landmarks)
        The embedding of all vertices (``stress`` over the pairs measured) and the
        landmark vertices (None when every pair was measured).

    Examples
    --------
    >>> import geodesia
    >>> e, lm = geodesic_embedding(geodesia.TriMesh.icosphere(2), 3, "mds")
    >>> e.coords.shape, lm is None
    ((162, 3), True)
    """
    mesh = check_mesh(mesh)  # every argument checked before the marches
    if method not in ("smacof", "mds"):
        raise ValueError(f"method: expected 'smacof' or 'mds', got {method!r}")
    max_iterations, tolerance = check_options(max_iterations, tolerance, progress)
    count = _landmark_count(mesh, n_landmarks)
    dim = as_dim(dim, mesh.n_vertices if count is None else count)
    lm = None if count is None else farthest_point_sampling(mesh, count).points
    sources = np.arange(mesh.n_vertices) if lm is None else lm
    report = None if progress is None else (lambda done, total: progress("distances", done, total))
    Dk = distances_from(mesh, sources, workers=workers, progress=report)
    if not np.isfinite(Dk).all():
        raise ValueError("mesh: not connected (some vertices are unreachable from others); embed each piece apart")
    smacof_report = None if progress is None else (lambda it, _s: progress("smacof", it, max_iterations))
    if lm is None:
        D = symmetrized(Dk)
        if method == "mds":
            return mds(D, dim), None
        return smacof(D, dim, max_iterations=max_iterations, tolerance=tolerance, progress=smacof_report), None
    start = landmark_mds(Dk, lm, dim)
    if method == "mds":
        return start, lm
    fit = smacof(symmetrized(Dk[:, lm]), dim, init=start.coords[lm], max_iterations=max_iterations, tolerance=tolerance, progress=smacof_report)
    s, R, t = _similarity(start.coords[lm], fit.coords)
    X = _place(fit.coords, Dk, s * start.coords @ R + t)
    X[lm] = fit.coords
    X -= X.mean(axis=0)
    return Embedding(coords=X, method="smacof", stress=landmark_stress(X, lm, Dk), iterations=fit.iterations,
                     converged=fit.converged, history=fit.history), lm  # fmt: skip
