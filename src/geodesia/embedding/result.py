"""The result of an embedding: coordinates and a report of how well they fit."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Embedding"]


@dataclass(frozen=True, eq=False, repr=False)
class Embedding:
    """Coordinates of ``n`` points in ``dim`` dimensions, with their fit.

    ``np.asarray(embedding)`` is a copy of :attr:`coords`.

    Attributes
    ----------
    coords : ndarray, shape (n, dim)
        The embedded points.
    method : str
        ``"mds"``, ``"landmark_mds"``, ``"smacof"``, ``"isomap"`` or ``"eigenmaps"``.
    stress : float
        Normalised stress ``sqrt(sum w (|x_i - x_j| - D_ij)^2 / sum w D_ij^2)`` over the
        pairs (Kruskal's stress-1) for the distance methods; NaN for eigenmaps.
    eigenvalues : ndarray or None
        The eigenvalues kept (MDS: of the double-centred Gram matrix, largest first;
        eigenmaps: of the Laplacian, smallest first), else None.
    iterations : int
        SMACOF's iterations (0 for the closed-form methods).
    converged : bool
        SMACOF: the stress decrease fell below the tolerance before ``max_iterations``.
    history : ndarray
        SMACOF: the normalised stress after each iteration (empty otherwise).

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import embedding
    >>> pts = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]])
    >>> e = embedding.mds(np.linalg.norm(pts[:, None] - pts[None], axis=-1), dim=2)
    >>> e.method, np.asarray(e).shape, bool(e.stress < 1e-12)
    ('mds', (3, 2), True)
    """

    coords: np.ndarray
    method: str
    stress: float = float("nan")
    eigenvalues: np.ndarray | None = None
    iterations: int = 0
    converged: bool = True
    history: np.ndarray = field(default_factory=lambda: np.empty(0))

    def __array__(self, dtype: object = None, copy: bool | None = None) -> np.ndarray:
        if copy is False:
            raise ValueError("copy=False: an Embedding's coordinates are copied (the result keeps its own)")
        return np.array(self.coords, dtype=dtype, copy=True)

    def __repr__(self) -> str:
        n, dim = self.coords.shape
        extra = f", iterations={self.iterations}, converged={self.converged}" if self.method == "smacof" else ""
        return f"Embedding({self.method}, n={n}, dim={dim}, stress={self.stress:.4g}{extra})"
