"""Rasterisation of planar triangle meshes on the pixel grid, and the L2-optimal P1 and P0
approximations of an image on them.

Vertices are in index coordinates ``(row, col)`` and pixels are the grid points
``(i, j)``: a mesh whose vertices include the four corners of the grid and whose triangles
tile its bounding square covers every pixel. The rasterisation runs by scanlines in the
core (``src/cpp/raster.hpp``): each triangle's rows, the columns between its sides on each
row, and the barycentric coordinates of those pixels.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.linalg import spsolve
from scipy.spatial import Delaunay

from .. import _core

__all__ = ["Raster", "as_mesh_grid", "barycentric", "delaunay_faces", "fit_p0", "fit_p1", "orient_ccw", "rasterize", "render_p1",
           "scan_pixels", "signed_areas"]


class Raster:
    """Which triangle holds each pixel, and the pixel's barycentric coordinates in it.

    Attributes
    ----------
    shape : tuple of int
        The pixel grid.
    pixel : ndarray of int64 (k,)
        Flat indices of the covered pixels (each once).
    face : ndarray of int64 (k,)
        The triangle that holds each of them.
    weights : ndarray (k, 3)
        Barycentric coordinates of the pixel in its triangle (sum 1, >= -1e-9).
    """

    __slots__ = ("face", "faces", "n_vertices", "pixel", "shape", "weights")

    def __init__(self, shape: tuple[int, int], pixel: np.ndarray, face: np.ndarray, weights: np.ndarray,
                 faces: np.ndarray, n_vertices: int) -> None:  # fmt: skip
        self.shape, self.pixel, self.face, self.weights = shape, pixel, face, weights
        self.faces, self.n_vertices = faces, n_vertices

    @property
    def covered(self) -> bool:
        """True when every pixel of the grid lies in a triangle."""
        return len(self.pixel) == self.shape[0] * self.shape[1]

    def matrix(self) -> csr_matrix:
        """The P1 interpolation matrix ``A`` (pixels x vertices): ``A @ values`` is the
        rendered image, flattened (rows of uncovered pixels are zero)."""
        n = self.shape[0] * self.shape[1]
        cols = self.faces[self.face]
        rows = np.repeat(self.pixel, 3)
        return csr_matrix((self.weights.ravel(), (rows, cols.ravel())), shape=(n, self.n_vertices))

    def __repr__(self) -> str:
        return f"Raster({len(self.faces)} triangles on a {self.shape[0]}x{self.shape[1]} grid, covered={self.covered})"


def signed_areas(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Twice the signed area of each triangle, in ``(row, col)`` coordinates."""
    p = np.asarray(points, dtype=np.float64)
    a, b, c = p[faces[:, 0]], p[faces[:, 1]], p[faces[:, 2]]
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def orient_ccw(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The faces, reordered where needed so that every signed area is positive."""
    f = np.array(faces, dtype=np.int64)
    neg = signed_areas(points, f) < 0
    f[neg] = f[neg][:, [0, 2, 1]]
    return f


def delaunay_faces(points: object) -> np.ndarray:
    """The Euclidean Delaunay triangles of 2-D points, counter-clockwise in ``(row, col)``
    (Qhull, deterministic for a given input).

    Examples
    --------
    >>> delaunay_faces([[0, 0], [0, 4], [4, 0]]).shape
    (1, 3)
    """
    p = np.asarray(points, dtype=np.float64)
    return orient_ccw(p, Delaunay(p).simplices)


def rasterize(points: object, faces: object, shape: tuple[int, int]) -> Raster:
    """Rasterise a planar triangle mesh on a pixel grid.

    Parameters
    ----------
    points : array_like (n, 2)
        Vertex positions ``(row, col)`` in pixel units.
    faces : array_like of int (m, 3)
        Triangles (any orientation; degenerate ones hold no pixel).
    shape : (int, int)
        The pixel grid.

    Returns
    -------
    Raster
        A pixel on a side shared by two triangles is held by one of them.

    Examples
    --------
    >>> import numpy as np
    >>> r = rasterize([[0, 0], [0, 7], [5, 0], [5, 7]], [[0, 2, 1], [1, 2, 3]], (6, 8))
    >>> r.covered, float(r.weights.sum(axis=1).round(12).min())
    (True, 1.0)
    """
    p, f, (h, w) = as_mesh_grid(points, faces, shape)
    pixel, face, weights = _core.raster_cover(p, f, h, w)  # one triangle per pixel: the last that holds it
    return Raster((h, w), pixel, face, weights, f, len(p))


def as_mesh_grid(points: object, faces: object, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, tuple[int, int]]:
    """Points ``(n, 2)`` (finite, float64), faces ``(m, 3)`` (int64 indices into them) and
    a grid shape ``(h, w)`` (>= 1 each), checked and contiguous."""
    p = np.ascontiguousarray(points, dtype=np.float64)
    f = np.ascontiguousarray(faces, dtype=np.int64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points: expected shape (n, 2), got {p.shape}")
    if not np.isfinite(p).all():
        raise ValueError("points: NaN or infinite coordinates")
    if f.ndim != 2 or f.shape[1] != 3 or (f.size and (f.min() < 0 or f.max() >= len(p))):
        raise ValueError(f"faces: expected (m, 3) indices into {len(p)} points")
    if len(shape) != 2 or not all(isinstance(s, int | np.integer) and 1 <= s < 2**31 for s in shape):
        raise ValueError(f"shape: expected two sizes in [1, 2**31), got {shape!r}")
    return p, f, (int(shape[0]), int(shape[1]))


def barycentric(tri: np.ndarray, r: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Barycentric coordinates ``(k, 3)`` of points ``(r, q)`` in triangles ``tri (k, 3, 2)``."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    d = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        l1 = ((r - a[:, 0]) * (c[:, 1] - a[:, 1]) - (q - a[:, 1]) * (c[:, 0] - a[:, 0])) / d
        l2 = ((b[:, 0] - a[:, 0]) * (q - a[:, 1]) - (b[:, 1] - a[:, 1]) * (r - a[:, 0])) / d
    return np.stack([1.0 - l1 - l2, l1, l2], axis=1)


def scan_pixels(points: np.ndarray, faces: np.ndarray, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every (pixel, triangle) pair with the pixel in the closed triangle (a pixel on a
    shared side comes once per triangle), by scanlines: each triangle's rows, and on each
    row the columns between its sides (in the core, ``src/cpp/raster.hpp``). Returns flat
    pixel indices, triangle indices and barycentric coordinates, triangle by triangle, row
    by row.

    Examples
    --------
    >>> pix, tri, bary = scan_pixels([[0, 0], [0, 2], [2, 0]], [[0, 2, 1]], (3, 3))
    >>> pix.tolist(), tri.tolist(), bary[1].tolist()
    ([0, 1, 2, 3, 4, 6], [0, 0, 0, 0, 0, 0], [0.5, 0.0, 0.5])
    """
    p, f, (h, w) = as_mesh_grid(points, faces, shape)
    return _core.raster_scan(p, f, h, w)


def render_p1(raster: Raster, values: object) -> np.ndarray:
    """The P1 (piecewise linear) image of vertex values on a rasterised mesh; pixels
    outside the mesh are NaN.

    Examples
    --------
    >>> r = rasterize([[0, 0], [0, 4], [4, 0], [4, 4]], [[0, 2, 1], [1, 2, 3]], (5, 5))
    >>> render_p1(r, [0.0, 4.0, 0.0, 4.0])[2].tolist()        # the column index
    [0.0, 1.0, 2.0, 3.0, 4.0]
    """
    v = np.ascontiguousarray(values, dtype=np.float64)
    if v.shape != (raster.n_vertices,):
        raise ValueError(f"values: expected one value per vertex ({raster.n_vertices}), got shape {v.shape}")
    out = np.full(raster.shape[0] * raster.shape[1], np.nan)
    at = np.empty(len(raster.pixel))
    _core.raster_render(raster.pixel, raster.face, raster.weights, raster.faces, v, at)
    out[raster.pixel] = at
    return out.reshape(raster.shape)


def fit_p1(raster: Raster, image: object) -> np.ndarray:
    """The L2-optimal vertex values: ``argmin_v ||A v - f||^2`` over the covered pixels
    (normal equations, assembled in the core, sparse LU). A vertex no pixel sees gets the
    mean of the image.

    Examples
    --------
    >>> import numpy as np
    >>> r = rasterize([[0, 0], [0, 4], [4, 0], [4, 4]], [[0, 2, 1], [1, 2, 3]], (5, 5))
    >>> fit_p1(r, np.add.outer(np.arange(5.0), 2 * np.arange(5.0))).round(6).tolist()  # linear: exact
    [0.0, 8.0, 4.0, 12.0]
    """
    f = np.ascontiguousarray(image, dtype=np.float64).ravel()
    if f.size != raster.shape[0] * raster.shape[1]:
        raise ValueError(f"image: expected {raster.shape[0]} x {raster.shape[1]} pixels, got {f.size}")
    nv = raster.n_vertices
    indptr, indices, data, rhs = _core.raster_normal_equations(raster.pixel, raster.face, raster.weights, raster.faces, nv, f)
    ata = csr_matrix((data, indices, indptr), shape=(nv, nv)).tocsc()  # A^T A, summed as scipy's product sums it
    diag = ata.diagonal()
    blind = diag <= 0
    reg = 1e-12 * max(float(diag.max(initial=0.0)), 1.0)  # keeps the system definite
    ata = ata + csr_matrix((np.where(blind, 1.0, reg), (np.arange(len(diag)),) * 2), shape=ata.shape).tocsc()
    rhs = np.where(blind, float(f.mean()), rhs)
    return np.asarray(spsolve(ata, rhs), dtype=np.float64)


def fit_p0(raster: Raster, image: object) -> np.ndarray:
    """The L2-optimal piecewise constant values: the mean of the image on each triangle
    (NaN for a triangle that holds no pixel).

    Examples
    --------
    >>> import numpy as np
    >>> r = rasterize([[0, 0], [0, 4], [4, 0], [4, 4]], [[0, 2, 1], [1, 2, 3]], (5, 5))
    >>> fit_p0(r, np.ones((5, 5))).tolist()
    [1.0, 1.0]
    """
    f = np.asarray(image, dtype=np.float64).ravel()
    m = len(raster.faces)
    s = np.bincount(raster.face, weights=f[raster.pixel], minlength=m)
    n = np.bincount(raster.face, minlength=m)
    with np.errstate(invalid="ignore", divide="ignore"):
        return s / n
