"""A path on a triangle mesh (surface points: a face and barycentric coordinates each),
and the check of surface points given by a caller."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._result import PathBase
from .trimesh import TriMesh

__all__ = ["MeshPath", "as_surface_points"]


@dataclass(frozen=True, eq=False, repr=False)
class MeshPath(PathBase):
    """A polyline on a triangle mesh, from a start point down to a seed.

    Attributes
    ----------
    faces : ndarray (k,) of int64
        Face holding each point (a point on an edge or a vertex lies in several: one is
        given).
    barycentric : ndarray (k, 3)
        Barycentric coordinates of each point in its face.
    points : ndarray (k, 3)
        3-D positions.
    seed : int
        The seed vertex the path ends at (-1 when it could not get there).
    geodesic_length : float
        Geodesic distance of the start point (the march's value there) minus its seed's
        value: the path's length in the metric.
    """

    faces: np.ndarray
    barycentric: np.ndarray
    points: np.ndarray
    seed: int
    geodesic_length: float

    @property
    def complete(self) -> bool:
        """True when the path reached its seed."""
        return self.seed >= 0

    def __repr__(self) -> str:
        return f"MeshPath(points={len(self)}, seed={self.seed}, length={self.length:.6g}, geodesic_length={self.geodesic_length:.6g})"


def as_surface_points(mesh: TriMesh, faces: object, barycentric: object) -> tuple[np.ndarray, np.ndarray]:
    """Validate surface points: face indices (k,) and barycentric coordinates (k, 3).

    Parameters
    ----------
    mesh : TriMesh
    faces : array_like of int, shape (k,)
        Face indices.
    barycentric : array_like, shape (k, 3)
        Barycentric coordinates in each face: non-negative, summing to 1.

    Returns
    -------
    faces : ndarray of int64, shape (k,)
    barycentric : ndarray of float64, shape (k, 3)

    Raises
    ------
    TypeError, ValueError
        Naming the argument and the first bad entry.

    Examples
    --------
    >>> import geodesia as geo
    >>> faces, weights = geo.mesh.as_surface_points(geo.TriMesh.icosphere(1), 3, [0.2, 0.3, 0.5])
    >>> faces.tolist(), weights.shape
    ([3], (1, 3))
    """
    f = np.atleast_1d(np.asarray(faces))
    if f.dtype == bool or not np.issubdtype(f.dtype, np.integer):
        raise TypeError(f"faces: expected face indices (integers), got dtype {f.dtype}")
    f = f.astype(np.int64)
    if f.ndim != 1:
        raise ValueError(f"faces: expected a 1-D array of face indices, got shape {f.shape}")
    bad = (f < 0) | (f >= mesh.n_faces)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"faces: {int(bad.sum())} index(es) out of range [0, {mesh.n_faces}), the first is faces[{i}] = {int(f[i])}")
    try:
        b = np.asarray(barycentric, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError("barycentric: expected real numbers") from None
    b = np.atleast_2d(b)
    if b.shape != (len(f), 3):
        raise ValueError(f"barycentric: expected shape ({len(f)}, 3), one row per face, got {b.shape}")
    bad = ~np.isfinite(b).all(axis=1) | (b < -1e-9).any(axis=1) | (np.abs(b.sum(axis=1) - 1) > 1e-6)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"barycentric: {int(bad.sum())} row(s) are not barycentric coordinates (finite, >= 0, sum 1), "
            f"the first is barycentric[{i}] = {b[i].tolist()}"
        )
    b = np.clip(b, 0.0, None)
    return f, b / b.sum(axis=1, keepdims=True)
