"""Cage-based warping of points, meshes and images (Floater 2003; Hormann and Floater
2006; Joshi et al. 2007; Ju, Schaefer and Warren 2005 for 3-D cages).

A point ``x`` with coordinates ``w`` (:mod:`geodesia.surface.coordinates`) with respect to
a cage goes to ``w @ new_cage`` when the cage's vertices move to ``new_cage``. The
coordinates reproduce affine maps: when ``new_cage`` is an affine image of ``cage``, the
warp is that affine map (exactly for mean value coordinates, to rounding for the P1
harmonic coordinates).

Coordinates follow numpy's ``(row, col)`` order, as the rest of geodesia: for images, a
cage vertex ``(r, c)`` is the pixel centre at row ``r`` and column ``c`` (index
coordinates, pixel centres at integers). Points and meshes may use any order, as long as
the cages use the same one (the coordinates are invariant under a swap of the axes).

``method="mean_value"`` warps the whole plane (the coordinates are defined everywhere);
``method="harmonic"`` only the inside of the cage, with non-negative coordinates that
follow the cage's shape better when it is far from convex.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .._validate import as_numeric
from ..mesh.trimesh import TriMesh
from .coordinates import (
    HarmonicCoordinates,
    as_cage,
    cage_contains,
    mean_value_coordinates,
    mean_value_coordinates_3d,
)

__all__ = ["warp_image", "warp_mesh", "warp_points"]

Method = Literal["mean_value", "harmonic"]


def _cages(cage: object, new_cage: object, *, simple: str = "cage") -> tuple[np.ndarray, np.ndarray]:
    """Both cages as (k, 2) float64: the one named ``simple`` (where the coordinates are
    taken) must be a simple polygon, the other any finite positions, one per vertex."""
    names = ("cage", "new_cage") if simple == "cage" else ("new_cage", "cage")
    first = as_cage(names[0], cage if simple == "cage" else new_cage)
    other = as_numeric(names[1], new_cage if simple == "cage" else cage).astype(np.float64)
    if other.shape != first.shape:
        raise ValueError(f"{names[1]}: expected shape {first.shape} (one position per cage vertex), got {other.shape}")
    if not np.isfinite(other).all():
        raise ValueError(f"{names[1]}: positions must be finite")
    return (first, other) if simple == "cage" else (other, first)


def _coordinates(method: object, cage: np.ndarray, points: np.ndarray, max_area: float | None) -> np.ndarray:
    if method == "mean_value":
        return mean_value_coordinates(cage, points)
    if method == "harmonic":
        return HarmonicCoordinates(cage, max_area=max_area)(points)
    raise ValueError(f"method: expected 'mean_value' or 'harmonic', got {method!r}")


def warp_points(
    points: object, cage: object, new_cage: object, *, method: Method = "mean_value", max_area: float | None = None
) -> np.ndarray:
    """Move points with a cage: ``coordinates(cage, points) @ new_cage``.

    Parameters
    ----------
    points : array_like, shape (p, 2)
        Points to move, in the cages' coordinate order (``(row, col)`` in geodesia).
    cage : array_like, shape (k, 2)
        The rest cage, a simple polygon (either orientation, convex or not).
    new_cage : array_like, shape (k, 2)
        Where each cage vertex goes (any positions).
    method : {"mean_value", "harmonic"}
        The coordinates (see the module's notes). Harmonic coordinates need the points
        inside ``cage`` (``ValueError`` naming ``points`` otherwise).
    max_area : float, optional
        Harmonic coordinates only: the triangulation's largest triangle
        (:class:`~geodesia.surface.coordinates.HarmonicCoordinates`).

    Returns
    -------
    ndarray, shape (p, 2)

    Examples
    --------
    >>> import numpy as np
    >>> cage = np.array([[0, 0], [2, 0], [2, 2], [1, 1], [0, 2]], dtype=float)
    >>> moved = cage * 3 + [1, -1]  # an affine move of the cage: the same affine map
    >>> warp_points([[1.0, 0.5], [5.0, 5.0]], cage, moved).round(12).tolist()
    [[4.0, 0.5], [16.0, 14.0]]
    """
    c, n = _cages(cage, new_cage)
    x = as_numeric("points", points).astype(np.float64)
    return _coordinates(method, c, x, max_area) @ n


def warp_mesh(
    mesh: TriMesh | object,
    cage: object,
    new_cage: object,
    *,
    method: Method = "mean_value",
    max_area: float | None = None,
) -> TriMesh | np.ndarray:
    """Move a mesh (or vertex array) with a 2-D polygon cage or a 3-D triangle cage.

    - A polygon ``cage`` (k, 2) lives in the plane of the vertices' first two coordinates:
      those are warped (:func:`warp_points`), a third coordinate is kept as it is (a
      planar mesh in that plane, or a height field over it, keeps its heights).
    - A closed triangle mesh ``cage`` (a :class:`TriMesh` with k vertices) warps all
      three coordinates with its 3-D mean value coordinates
      (:func:`~geodesia.surface.coordinates.mean_value_coordinates_3d`, Ju et al. 2005);
      ``new_cage`` (k, 3) are its moved vertices, the faces are the cage's. Only
      ``method="mean_value"`` exists in 3-D.

    Parameters
    ----------
    mesh : TriMesh or array_like, shape (n, 2) or (n, 3)
        The mesh (its faces are kept) or its vertices ((n, 3) for a 3-D cage).
    cage : array_like (k, 2) or TriMesh
        The rest cage.
    new_cage : array_like, shape (k, 2) or (k, 3)
        The moved cage vertices.
    method, max_area
        As in :func:`warp_points` (2-D cages).

    Returns
    -------
    TriMesh or ndarray
        A :class:`TriMesh` with the same faces for a mesh (``ValueError`` naming
        ``faces`` if the warp collapses a face), else the moved vertices, the input's
        shape.

    Examples
    --------
    >>> from geodesia import TriMesh
    >>> square = TriMesh([[0, 0, 5], [1, 0, 5], [1, 1, 5], [0, 1, 5]], [[0, 1, 2], [0, 2, 3]])
    >>> cage = [[-1, -1], [2, -1], [2, 2], [-1, 2]]
    >>> moved = warp_mesh(square, cage, [[-2, -1], [4, -1], [4, 2], [-2, 2]])  # stretch x by 2
    >>> (moved.vertices.round(12) + 0.0).tolist()
    [[0.0, 0.0, 5.0], [2.0, 0.0, 5.0], [2.0, 1.0, 5.0], [0.0, 1.0, 5.0]]
    >>> ball = TriMesh.icosphere(1, radius=3.0)  # a 3-D cage around the square, stretched along z
    >>> float(warp_mesh(square, ball, ball.vertices * [1, 1, 2]).vertices[:, 2].round(9).max())
    10.0
    """
    if isinstance(mesh, TriMesh):
        v = mesh.vertices
    else:
        v = as_numeric("mesh", mesh).astype(np.float64)
        if v.ndim != 2 or v.shape[1] not in (2, 3):
            raise ValueError(f"mesh: expected a TriMesh or vertices of shape (n, 2) or (n, 3), got shape {v.shape}")
    out = np.array(v, dtype=np.float64)
    if isinstance(cage, TriMesh):
        if method != "mean_value":
            raise ValueError(f"method: a 3-D cage (a TriMesh) warps with 'mean_value' coordinates only, got {method!r}")
        moved = as_numeric("new_cage", new_cage).astype(np.float64)
        if moved.shape != cage.vertices.shape or not np.isfinite(moved).all():
            raise ValueError(f"new_cage: expected finite positions of shape {cage.vertices.shape} (one per cage vertex), got {moved.shape}")
        if v.shape[1] != 3:
            raise ValueError(f"mesh: a 3-D cage needs 3-D vertices, got shape {v.shape}")
        out = mean_value_coordinates_3d(cage, v) @ moved
    else:
        out[:, :2] = warp_points(v[:, :2], cage, new_cage, method=method, max_area=max_area)
    return TriMesh(out, mesh.faces) if isinstance(mesh, TriMesh) else out


def _as_image(image: object) -> np.ndarray:
    img = as_numeric("image", image)
    if img.ndim not in (2, 3) or img.shape[0] < 1 or img.shape[1] < 1:
        raise ValueError(f"image: expected shape (H, W) or (H, W, C), got {img.shape}")
    return img


def _cast(values: np.ndarray, dtype: np.dtype) -> np.ndarray:
    """Float samples in the image's dtype (integers rounded and clipped to their range)."""
    if np.issubdtype(dtype, np.integer):
        info = np.iinfo(dtype)
        return np.clip(np.rint(values), info.min, info.max).astype(dtype)
    return values.astype(dtype)


def warp_image(
    image: object,
    cage: object,
    new_cage: object,
    *,
    method: Method = "mean_value",
    order: int = 1,
    fill: float = 0.0,
    max_area: float | None = None,
) -> np.ndarray:
    """Warp an image with a cage moved from ``cage`` to ``new_cage`` (backward mapping).

    Each output pixel ``q`` inside ``new_cage`` (or on its boundary) takes the value of
    the input at ``coordinates(new_cage, q) @ cage``, interpolated by a spline of order
    ``order`` (``scipy.ndimage.map_coordinates``): the content of ``cage`` is carried into
    ``new_cage``. Output pixels outside ``new_cage``, and pixels whose source lies outside
    the input, get ``fill``. The warp is thus the inverse of the one :func:`warp_points`
    applies with ``(new_cage, cage)`` swapped, which is what backward mapping needs: no
    holes, every output pixel sampled once.

    Parameters
    ----------
    image : array_like, shape (H, W) or (H, W, C)
        The input (channels last); any real dtype.
    cage : array_like, shape (k, 2)
        Where the cage sits on the input, in ``(row, col)`` pixel coordinates (pixel
        centres at integers).
    new_cage : array_like, shape (k, 2)
        Where it goes on the output, the same coordinates; a simple polygon (the
        coordinates are computed with respect to it).
    method : {"mean_value", "harmonic"}
        The coordinates (see the module's notes).
    order : int
        Spline order, 0 (nearest) to 5; 1 is bilinear.
    fill : float
        Value outside ``new_cage`` (and where the source is off the input).
    max_area : float, optional
        Harmonic coordinates only: the triangulation's largest triangle, in pixels
        squared (default: the new cage's area / 4000).

    Returns
    -------
    ndarray
        The input's shape and dtype (integer images are rounded and clipped).

    Examples
    --------
    A cage moved down by two rows carries the picture with it:

    >>> import numpy as np
    >>> image = np.zeros((8, 8), dtype=np.uint8)
    >>> image[2, 3] = 200
    >>> cage = np.array([[1, 1], [1, 6], [4, 6], [4, 1]], dtype=float)
    >>> out = warp_image(image, cage, cage + [2, 0])
    >>> [(int(r), int(c)) for r, c in np.argwhere(out)], int(out[4, 3])
    ([(4, 3)], 200)
    """
    from scipy.ndimage import map_coordinates

    img = _as_image(image)
    old, new = _cages(cage, new_cage, simple="new_cage")  # the coordinates are taken in new_cage
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or not 0 <= order <= 5:
        raise ValueError(f"order: expected a spline order in 0..5, got {order!r}")
    fill = float(fill)
    h, w = img.shape[:2]
    lo = np.maximum(np.floor(new.min(axis=0)), 0).astype(int)
    hi = np.minimum(np.ceil(new.max(axis=0)), [h - 1, w - 1]).astype(int)
    out = np.full(img.shape, fill, dtype=np.float64)
    if np.any(hi < lo):
        return _cast(out, img.dtype)
    rows, cols = np.mgrid[lo[0] : hi[0] + 1, lo[1] : hi[1] + 1]
    q = np.stack([rows.ravel(), cols.ravel()], axis=1).astype(np.float64)
    q = q[cage_contains(new, q)]
    src = _coordinates(method, new, q, max_area) @ old
    inside = np.clip(src, 0, [h - 1, w - 1])
    src = np.where(np.abs(src - inside) <= 1e-9, inside, src)  # rounding off the image's edge is not off it
    r, c = q[:, 0].astype(np.intp), q[:, 1].astype(np.intp)
    data = img.astype(np.float64)
    channels = [data] if img.ndim == 2 else [data[..., j] for j in range(img.shape[2])]
    for j, channel in enumerate(channels):
        vals = map_coordinates(channel, src.T, order=order, mode="constant", cval=fill, prefilter=order > 1)
        if img.ndim == 2:
            out[r, c] = vals
        else:
            out[r, c, j] = vals
    return _cast(out, img.dtype)
