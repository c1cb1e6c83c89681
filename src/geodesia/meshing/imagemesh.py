"""ImageMesh: a planar triangle mesh of an image with its P1 (or P0) values."""

from __future__ import annotations

from functools import cached_property

import numpy as np

from ..mesh.trimesh import TriMesh
from .raster import Raster, rasterize, render_p1, signed_areas

__all__ = ["ImageMesh", "psnr"]


def psnr(a: object, b: object, peak: float = 255.0) -> float:
    """Peak signal-to-noise ratio (dB) between two images of the same shape.

    Examples
    --------
    >>> import numpy as np
    >>> round(psnr(np.zeros((4, 4)), np.full((4, 4), 25.5)), 6)   # 20 log10(255 / 25.5)
    20.0
    """
    x, y = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if x.shape != y.shape:
        raise ValueError(f"b: shape {y.shape} differs from a's {x.shape}")
    mse = float(np.mean((x - y) ** 2))
    return float("inf") if mse == 0 else float(10 * np.log10(peak**2 / mse))


class ImageMesh:
    """A triangulation of the pixel grid with values: a P1 (per vertex) or P0 (per face)
    approximation of an image.

    Attributes
    ----------
    points : ndarray (n, 2)
        Vertex positions ``(row, col)``, pixel units.
    faces : ndarray of int (m, 3)
        Counter-clockwise triangles (positive area in ``(row, col)``).
    values : ndarray
        ``(n,)`` per vertex (``kind == "P1"``) or ``(m,)`` per face (``"P0"``).
    shape : tuple of int
        The image's pixel grid.
    kind : {"P1", "P0"}

    Examples
    --------
    >>> import numpy as np
    >>> m = ImageMesh([[0, 0], [0, 7], [7, 0], [7, 7]], [[0, 2, 1], [1, 2, 3]], [0, 1, 2, 3], (8, 8))
    >>> m
    ImageMesh(4 vertices, 2 triangles on 8x8, P1)
    >>> float(m.render()[7, 7]), m.lift().n_vertices
    (3.0, 4)
    """

    __slots__ = ("__dict__", "faces", "kind", "points", "shape", "values")

    def __init__(self, points: object, faces: object, values: object, shape: tuple[int, int], kind: str = "P1") -> None:
        p = np.asarray(points, dtype=np.float64)
        f = np.asarray(faces, dtype=np.int64)
        if p.ndim != 2 or p.shape[1] != 2:
            raise ValueError(f"points: expected shape (n, 2), got {p.shape}")
        if f.ndim != 2 or f.shape[1] != 3 or (f.size and (f.min() < 0 or f.max() >= len(p))):
            raise ValueError(f"faces: expected (m, 3) indices into {len(p)} points")
        if kind not in ("P1", "P0"):
            raise ValueError(f"kind: expected 'P1' or 'P0', got {kind!r}")
        v = np.asarray(values, dtype=np.float64)
        want = len(p) if kind == "P1" else len(f)
        if v.shape != (want,):
            raise ValueError(f"values: expected shape ({want},) for {kind}, got {v.shape}")
        neg = signed_areas(p, f) < 0
        if neg.any():
            f = f.copy()
            f[neg] = f[neg][:, [0, 2, 1]]
        self.points, self.faces, self.values, self.kind = p, f, v, kind
        self.shape = (int(shape[0]), int(shape[1]))

    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return len(self.points)

    @property
    def n_faces(self) -> int:
        """Number of triangles."""
        return len(self.faces)

    @cached_property
    def raster(self) -> Raster:
        """The rasterisation on :attr:`shape` (computed once)."""
        return rasterize(self.points, self.faces, self.shape)

    def render(self, shape: tuple[int, int] | None = None) -> np.ndarray:
        """The approximation as an image (default: on :attr:`shape`; another shape
        resamples the mesh, scaled to it). Pixels outside the mesh are NaN."""
        if shape is None or tuple(shape) == self.shape:
            r = self.raster
            pts = self.points
        else:
            sy = (shape[0] - 1) / max(self.shape[0] - 1, 1)
            sx = (shape[1] - 1) / max(self.shape[1] - 1, 1)
            pts = self.points * [sy, sx]
            r = rasterize(pts, self.faces, (int(shape[0]), int(shape[1])))
        if self.kind == "P1":
            return render_p1(r, self.values)
        out = np.full(r.shape[0] * r.shape[1], np.nan)
        out[r.pixel] = self.values[r.face]
        return out.reshape(r.shape)

    @property
    def mesh(self) -> TriMesh:
        """The planar mesh as a :class:`TriMesh` (``z = 0``; x = column, y = row)."""
        return TriMesh(np.c_[self.points[:, 1], self.points[:, 0], np.zeros(len(self.points))], self.faces)

    def lift(self, scale: float = 1.0) -> TriMesh:
        """The height field ``z = scale * value`` as a 3-D :class:`TriMesh` (P1 only), so
        it feeds the surface modules."""
        if self.kind != "P1":
            raise ValueError("kind: lift() needs vertex values (a P1 mesh)")
        return TriMesh(np.c_[self.points[:, 1], self.points[:, 0], scale * self.values], self.faces)

    def psnr(self, image: object, peak: float = 255.0) -> float:
        """PSNR (dB) of the approximation against ``image``."""
        return psnr(self.render(), image, peak)

    def __repr__(self) -> str:
        return f"ImageMesh({self.n_vertices} vertices, {self.n_faces} triangles on {self.shape[0]}x{self.shape[1]}, {self.kind})"
