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

from ..embedding.classical import landmark_mds, mds
from ..embedding.distances import distances_from
from ..embedding.majorization import smacof
from ..embedding.result import Embedding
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
    k = len(Y)
    sy, ybar = np.einsum("ij,ij->i", Y, Y), Y.mean(axis=0)
    for _ in range(_PLACE_STEPS):
        d2 = sy[:, None] + np.einsum("ij,ij->i", X, X)[None, :] - 2.0 * (Y @ X.T)
        dist = np.sqrt(np.maximum(d2, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(dist > 0, Dk / dist, 0.0)
        X = ybar + ratio.mean(axis=0)[:, None] * X - (ratio.T @ Y) / k
    return X


def _landmarks(mesh: TriMesh, n_landmarks: object) -> np.ndarray | None:
    n = mesh.n_vertices
    if n_landmarks is None:
        return None if n <= ALL_PAIRS_MAX else farthest_point_sampling(mesh, _DEFAULT_LANDMARKS).points
    if isinstance(n_landmarks, bool) or not isinstance(n_landmarks, int | np.integer):
        raise TypeError(f"n_landmarks: expected an int or None, got {type(n_landmarks).__name__}")
    if not 4 <= n_landmarks <= n:
        raise ValueError(f"n_landmarks: expected 4 <= n_landmarks <= {n} (the vertices), got {n_landmarks}")
    return None if n_landmarks == n else farthest_point_sampling(mesh, int(n_landmarks)).points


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
    mesh = check_mesh(mesh)
    if method not in ("smacof", "mds"):
        raise ValueError(f"method: expected 'smacof' or 'mds', got {method!r}")
    if progress is not None and not callable(progress):
        raise TypeError(f"progress: expected a callable, got {type(progress).__name__}")
    lm = _landmarks(mesh, n_landmarks)
    sources = np.arange(mesh.n_vertices) if lm is None else lm
    report = None if progress is None else (lambda done, total: progress("distances", done, total))
    Dk = distances_from(mesh, sources, workers=workers, progress=report)
    if not np.isfinite(Dk).all():
        raise ValueError("mesh: not connected (some vertices are unreachable from others); embed each piece apart")
    smacof_report = None if progress is None else (lambda it, _s: progress("smacof", it, max_iterations))
    if lm is None:
        D = 0.5 * (Dk + Dk.T)
        np.fill_diagonal(D, 0.0)
        if method == "mds":
            return mds(D, dim), None
        return smacof(D, dim, max_iterations=max_iterations, tolerance=tolerance, progress=smacof_report), None
    start = landmark_mds(Dk, lm, dim)
    if method == "mds":
        return start, lm
    Dl = 0.5 * (Dk[:, lm] + Dk[:, lm].T)
    np.fill_diagonal(Dl, 0.0)
    fit = smacof(Dl, dim, init=start.coords[lm], max_iterations=max_iterations, tolerance=tolerance, progress=smacof_report)
    s, R, t = _similarity(start.coords[lm], fit.coords)
    X = _place(fit.coords, Dk, s * start.coords @ R + t)
    X[lm] = fit.coords
    dl = np.linalg.norm(X[lm][:, None, :] - X[None, :, :], axis=-1)
    stress = float(np.sqrt(np.sum((dl - Dk) ** 2) / np.sum(Dk * Dk)))
    return Embedding(coords=X, method="smacof", stress=stress, iterations=fit.iterations, converged=fit.converged,
                     history=fit.history), lm  # fmt: skip
