"""How much a map of a surface into the plane distorts it: per-face singular values, flips,
conformal and area distortion (:func:`distortion`); the MIPS energy that the
``"conformal"`` parameterization lowers is in :mod:`geodesia.surface.mips`.

Each face is laid out isometrically in its plane (:func:`face_frames`); the map sends it
to its image in ``uv``, an affine map of Jacobian ``J`` (2 x 2) with singular values
``sigma1 >= sigma2``. The face is *flipped* when ``det J <= 0`` (its image turns the other
way, or collapses). Its *conformal distortion* is ``sigma1 / sigma2`` (1 for a similarity:
angles are kept) and its *area distortion* ``sigma1 sigma2`` relative to the ratio of the
total areas (1 when the face keeps its share of the area). The summaries are area-weighted
means over the 3-D faces, the measure of libigl's figures ("area-weighted mean
sigma1/sigma2").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_numeric
from ..mesh.trimesh import TriMesh

__all__ = ["Distortion", "as_uv", "distortion", "face_frames", "signed_areas"]


def face_frames(mesh: TriMesh) -> np.ndarray:
    """Each face's corners in an orthonormal frame of its plane, shape (m, 3, 2).

    Corner 0 at the origin, corner 1 on the positive x axis, corner 2 above it: the
    layout keeps the edge lengths and the face's orientation.

    Examples
    --------
    >>> from geodesia import TriMesh
    >>> m = TriMesh([[0, 0, 0], [0, 0, 2], [0, 1, 0]], [[0, 1, 2]])
    >>> face_frames(m).round(12).tolist()
    [[[0.0, 0.0], [2.0, 0.0], [0.0, 1.0]]]
    """
    v, f = mesh.vertices, mesh.faces
    e1, e2 = v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]
    length = np.linalg.norm(e1, axis=1)
    p = np.zeros((mesh.n_faces, 3, 2))
    p[:, 1, 0] = length
    p[:, 2, 0] = np.einsum("ij,ij->i", e1, e2) / length
    p[:, 2, 1] = 2 * mesh.face_areas / length
    return p


def as_uv(uv: object, n: int) -> np.ndarray:
    """``uv`` checked as one finite 2-D point per vertex of an ``n``-vertex mesh: an
    ``(n, 2)`` C-contiguous float64 array (``ValueError`` naming ``uv`` otherwise).

    Examples
    --------
    >>> as_uv([[0, 0], [1, 0], [0, 1]], 3).dtype
    dtype('float64')
    """
    x = as_numeric("uv", uv)
    if x.shape != (n, 2):
        raise ValueError(f"uv: expected shape ({n}, 2) (one 2-D point per vertex), got {x.shape}")
    x = np.ascontiguousarray(x, dtype=np.float64)
    if not np.isfinite(x).all():
        raise ValueError(f"uv: {int((~np.isfinite(x).all(axis=1)).sum())} point(s) are not finite")
    return x


def signed_areas(uv: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Signed area of each face's image in the plane (positive counter-clockwise).

    Examples
    --------
    >>> import numpy as np
    >>> signed_areas(np.array([[0.0, 0], [1, 0], [0, 1]]), np.array([[0, 1, 2], [0, 2, 1]])).tolist()
    [0.5, -0.5]
    """
    a, b, c = uv[faces[:, 0]], uv[faces[:, 1]], uv[faces[:, 2]]
    e1, e2 = b - a, c - a
    return 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])


@dataclass(frozen=True, eq=False)
class Distortion:
    """The distortion of a map of a mesh into the plane, per face and on average.

    Attributes
    ----------
    flipped : ndarray of int64
        Faces whose image is inverted or collapsed (``det J <= 0``).
    sigma : ndarray, shape (m, 2)
        Singular values ``sigma1 >= sigma2 >= 0`` of each face's Jacobian.
    conformal : ndarray, shape (m,)
        ``sigma1 / sigma2`` (``inf`` for a collapsed face).
    area : ndarray, shape (m,)
        ``sigma1 sigma2`` divided by the ratio of the total image area to the total 3-D
        area (1 where a face keeps its share of the area).
    mean_conformal : float
        Area-weighted mean of ``conformal`` (1 for a conformal map).
    mean_area : float
        Area-weighted mean of ``max(area, 1 / area)`` (1 for an equiareal map, up to scale).
    """

    flipped: np.ndarray
    sigma: np.ndarray
    conformal: np.ndarray
    area: np.ndarray
    mean_conformal: float
    mean_area: float

    @property
    def n_flipped(self) -> int:
        """Number of flipped faces."""
        return len(self.flipped)

    def __repr__(self) -> str:
        return (
            f"Distortion(faces={len(self.conformal)}, flipped={self.n_flipped}, "
            f"mean_conformal={self.mean_conformal:.6g}, mean_area={self.mean_area:.6g})"
        )


def distortion(mesh: TriMesh, uv: object) -> Distortion:
    """Per-face singular values, flips, conformal and area distortion of ``uv`` on ``mesh``.

    Parameters
    ----------
    mesh : TriMesh
        The surface.
    uv : array_like, shape (n, 2)
        A point of the plane per vertex.

    Returns
    -------
    Distortion

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> m = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> d = distortion(m, 3 * m.vertices[:, :2])  # a similarity: no distortion
    >>> d
    Distortion(faces=2, flipped=0, mean_conformal=1, mean_area=1)
    >>> d.sigma.round(12).tolist()
    [[3.0, 3.0], [3.0, 3.0]]
    >>> distortion(m, m.vertices[:, :2] * [2, 1]).conformal.round(12).tolist()  # stretched twice along x
    [2.0, 2.0]
    >>> distortion(m, m.vertices[:, :2] * [-1, 1]).flipped.tolist()  # a mirror image
    [0, 1]
    """
    if not isinstance(mesh, TriMesh):
        raise TypeError(f"mesh: expected a geodesia.TriMesh, got {type(mesh).__name__}")
    x = as_uv(uv, mesh.n_vertices)
    p = face_frames(mesh)
    q = x[mesh.faces]
    # J = Q P^-1 with P, Q the columns (corner 1 - corner 0, corner 2 - corner 0)
    p11, p12, p22 = p[:, 1, 0], p[:, 2, 0], p[:, 2, 1]  # P is upper triangular
    q1, q2 = q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]
    col1 = q1 / p11[:, None]
    col2 = (q2 - col1 * p12[:, None]) / p22[:, None]
    a, c, b, d = col1[:, 0], col1[:, 1], col2[:, 0], col2[:, 1]
    big = np.hypot(0.5 * (a + d), 0.5 * (c - b))
    small = np.hypot(0.5 * (a - d), 0.5 * (c + b))
    det = a * d - b * c
    s1, s2 = big + small, np.abs(big - small)
    with np.errstate(divide="ignore", invalid="ignore"):
        conformal = np.where(s2 > 0, s1 / np.where(s2 > 0, s2, 1.0), np.inf)
    area3 = mesh.face_areas
    w = area3 / area3.sum()
    ratio = float(np.sum(np.abs(det) * area3)) / float(area3.sum())  # total image area / total 3-D area
    with np.errstate(divide="ignore"):
        rel = np.abs(det) / ratio if ratio > 0 else np.zeros_like(det)
        both = np.where(rel > 0, np.maximum(rel, 1.0 / np.where(rel > 0, rel, 1.0)), np.inf)
    return Distortion(
        flipped=np.flatnonzero(det <= 0),
        sigma=np.stack([s1, s2], axis=1),
        conformal=conformal,
        area=rel,
        mean_conformal=float(np.sum(w * conformal)),
        mean_area=float(np.sum(w * both)),
    )
