"""Geodesic flattening: a surface mapped to the plane so that planar distances match its
geodesic distances (MDS or SMACOF of the fast-marching distances, Zigelman, Kimmel and
Kiryati 2002), with the distortion measured as for :func:`~geodesia.surface.parameterize`.

Unlike the parameterizations, this needs no disk topology and no boundary: any connected
mesh is flattened, and a developable one (a rolled sheet) is recovered up to a rigid motion.
Triangles may flip where the surface is far from developable (a closed one always folds).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np

from ..embedding.result import Embedding
from ..mesh.trimesh import TriMesh
from .isometric import geodesic_embedding
from .measures import Distortion, distortion, signed_areas

__all__ = ["Flattening", "flatten"]


@dataclass(frozen=True, eq=False, repr=False)
class Flattening:
    """A mesh's geodesic flattening.

    Attributes
    ----------
    mesh : TriMesh
    uv : ndarray, shape (n_vertices, 2)
        Planar positions, in the mesh's units, centred, oriented so that most of the area
        keeps its orientation.
    embedding : Embedding
        The fit: ``stress`` (normalised, against the geodesic distances measured),
        SMACOF's ``iterations`` and ``history``.
    landmarks : ndarray or None
        The vertices the distances were measured from (None: every vertex).
    """

    mesh: TriMesh
    uv: np.ndarray
    embedding: Embedding
    landmarks: np.ndarray | None

    @property
    def stress(self) -> float:
        """Normalised stress of the planar distances against the geodesic ones."""
        return self.embedding.stress

    @cached_property
    def distortion(self) -> Distortion:
        """:func:`~geodesia.surface.measures.distortion` of the map (flips, sigma1/sigma2, area)."""
        return distortion(self.mesh, self.uv)

    def __repr__(self) -> str:
        k = "all" if self.landmarks is None else str(len(self.landmarks))
        return (f"Flattening({self.embedding.method}, {self.mesh.n_vertices} vertices, landmarks={k}, "
                f"stress={self.stress:.4g}, flipped={self.distortion.n_flipped})")  # fmt: skip


def flatten(
    mesh: TriMesh,
    method: Literal["smacof", "mds"] = "smacof",
    *,
    n_landmarks: int | None = None,
    max_iterations: int = 300,
    tolerance: float = 1e-6,
    workers: int | None = None,
    progress: Callable[[str, int, int], object] | None = None,
) -> Flattening:
    """Flatten a connected mesh by MDS of its geodesic distances.

    Parameters
    ----------
    mesh : TriMesh
    method : {"smacof", "mds"}
        SMACOF started from classical MDS (default: lower stress), or classical MDS alone.
    n_landmarks : int, optional
        Geodesic distances from this many farthest-point landmarks instead of every vertex
        (default: every vertex up to 2000 vertices, else 600 landmarks).
    max_iterations, tolerance
        SMACOF's stopping rule (:func:`geodesia.embedding.smacof`).
    workers : int, optional
        Marches at once (default: the CPU count).
    progress : callable, optional
        ``progress(stage, done, total)``, stage ``"distances"`` then ``"smacof"``.

    Returns
    -------
    Flattening

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia.data import swiss_roll
    >>> mesh, sheet = swiss_roll(40, 8)
    >>> f = flatten(mesh)
    >>> bool(f.stress < 1e-9), f.distortion.n_flipped     # the roll unrolled, no fold
    (True, 0)
    """
    e, lm = geodesic_embedding(mesh, 2, method, n_landmarks=n_landmarks, max_iterations=max_iterations,
                               tolerance=tolerance, workers=workers, progress=progress)  # fmt: skip
    uv = np.ascontiguousarray(e.coords)
    area = signed_areas(uv, mesh.faces)
    if float(area[area < 0].sum()) < -float(area[area > 0].sum()):  # MDS's sign is arbitrary: keep most faces positive
        uv[:, 0] = -uv[:, 0]
    return Flattening(mesh=mesh, uv=uv, embedding=e, landmarks=lm)
