"""SMACOF: metric MDS by stress majorisation (de Leeuw 1977; Borg and Groenen, "Modern
Multidimensional Scaling", ch. 8).

The raw stress ``sum_{i<j} w_ij (|x_i - x_j| - D_ij)^2`` is majorised at the current
points by a quadratic whose minimum is the Guttman transform ``X <- V^+ B(X) X``
(``V = diag(W 1) - W``, ``B_ij = -w_ij D_ij / |x_i - x_j|``): every step lowers the stress,
and with unit weights ``V^+ = J / n``. The start is classical MDS (of the known pairs, the
others filled by shortest paths through the known ones), which is usually close: a few
tens of steps reach a stress that random starts (scikit-learn's) reach in hundreds, if
at all.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, shortest_path

from .._validate import as_int, as_numeric
from .classical import as_dim, classical_mds
from .result import Embedding
from .stress import as_distance_matrix, as_weights, pairwise, stress_from_distances

__all__ = ["check_options", "smacof"]


def _start(D: np.ndarray, W: np.ndarray, dim: int, init: object) -> np.ndarray:
    n = len(D)
    if init is not None:
        x = as_numeric("init", init).astype(np.float64)
        if x.shape != (n, dim) or not np.isfinite(x).all():
            raise ValueError(f"init: expected finite coordinates of shape ({n}, {dim}), got {x.shape}")
        return x.copy()
    known = W > 0
    full = D
    if not known[~np.eye(n, dtype=bool)].all():  # the unknown pairs filled by paths through the known ones
        rows, cols = np.nonzero(known)
        graph = sp.csr_matrix((D[rows, cols], (rows, cols)), shape=(n, n))  # explicit zeros stay edges
        full = np.where(known, D, shortest_path(graph, method="D", directed=False))
    return classical_mds(full * full, dim)[0]


def check_options(max_iterations: object, tolerance: object, progress: object) -> tuple[int, float]:
    """SMACOF's ``max_iterations`` (an int >= 0), ``tolerance`` (in [0, 1)) and ``progress``
    (None or a callable), checked.

    Examples
    --------
    >>> check_options(300, 1e-6, None)
    (300, 1e-06)
    """
    iterations = as_int("max_iterations", max_iterations, low=0)
    if isinstance(tolerance, bool) or not isinstance(tolerance, float | int) or not 0 <= tolerance < 1:
        raise ValueError(f"tolerance: expected a number in [0, 1), got {tolerance!r}")
    if progress is not None and not callable(progress):
        raise TypeError(f"progress: expected a callable, got {type(progress).__name__}")
    return iterations, float(tolerance)


def _guttman(W: np.ndarray | None, D: np.ndarray) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """``(X, d) -> V^+ B(X) X`` for the weights ``W`` (None: all ones)."""
    n = len(D)
    if W is None:

        def step(x: np.ndarray, d: np.ndarray) -> np.ndarray:
            with np.errstate(divide="ignore", invalid="ignore"):
                B = -np.where(d > 0, D / d, 0.0)
            B[np.diag_indices(n)] = -B.sum(axis=1)
            return (B @ x) / n

        return step
    V = -W.copy()
    V[np.diag_indices(n)] = W.sum(axis=1)
    try:
        factor = sla.cho_factor(V + 1.0 / n, check_finite=False)  # V + 11^T / n: V^+ on centred vectors
    except np.linalg.LinAlgError:
        raise ValueError("weights: the pairs with weight > 0 do not connect all the points") from None
    WD = W * D

    def wstep(x: np.ndarray, d: np.ndarray) -> np.ndarray:
        with np.errstate(divide="ignore", invalid="ignore"):
            B = -np.where(d > 0, WD / d, 0.0)
        B[np.diag_indices(n)] = -B.sum(axis=1)
        return sla.cho_solve(factor, B @ x, check_finite=False)

    return wstep


def smacof(
    D: object,
    dim: int = 2,
    *,
    weights: object = None,
    init: object = None,
    max_iterations: int = 300,
    tolerance: float = 1e-6,
    progress: Callable[[int, float], object] | None = None,
) -> Embedding:
    """Metric MDS of a distance matrix by SMACOF.

    Parameters
    ----------
    D : array_like, shape (n, n)
        Symmetric distances, zero diagonal; ``inf`` where a distance is unknown (weight 0).
    dim : int
        Dimension of the embedding.
    weights : array_like, shape (n, n), optional
        Non-negative symmetric pair weights (default: 1 for every known pair), e.g.
        ``D ** -2`` to weigh local distances more (Sammon-like).
    init : array_like, shape (n, dim), optional
        Starting points; default: classical MDS.
    max_iterations : int
        At most this many Guttman transforms.
    tolerance : float
        Stop when an iteration lowers the normalised stress by less than this fraction.
    progress : callable, optional
        Called as ``progress(iteration, stress)`` after each iteration; an exception
        raised by it stops the run and propagates (a widget's Cancel).

    Returns
    -------
    Embedding
        ``coords``, ``stress`` (normalised, Kruskal's stress-1), ``iterations``,
        ``converged`` and the stress ``history``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    >>> gap = np.abs(t[:, None] - t[None])
    >>> D = np.minimum(gap, 2 * np.pi - gap)                 # geodesic distances on a circle
    >>> e = smacof(D, 2)
    >>> from geodesia.embedding import mds
    >>> e.stress < mds(D, 2).stress, e.converged
    (True, True)
    """
    Dm = as_distance_matrix(D)
    n = len(Dm)
    dim = as_dim(dim, n)
    W = as_weights(weights, Dm)
    max_iterations, tolerance = check_options(max_iterations, tolerance, progress)
    if connected_components(sp.csr_matrix(W > 0), directed=False)[0] > 1:
        raise ValueError("weights: the pairs with weight > 0 do not connect all the points")
    off = ~np.eye(n, dtype=bool)
    unit = bool((W[off] == 1).all())
    Dk = np.where(W > 0, Dm, 0.0)
    x = _start(Dk, W, dim, init)
    step = _guttman(None if unit else W, Dk)
    d = pairwise(x)
    stress = stress_from_distances(d, Dk, W)
    history, it, converged = [], 0, stress == 0
    while it < max_iterations and not converged:
        x = step(x, d)
        d = pairwise(x)
        new = stress_from_distances(d, Dk, W)
        it += 1
        history.append(new)
        if progress is not None:
            progress(it, new)
        converged = stress - new <= tolerance * stress or new == 0
        stress = new
    return Embedding(
        coords=x - x.mean(axis=0), method="smacof", stress=stress, iterations=it, converged=bool(converged),
        history=np.asarray(history),
    )
