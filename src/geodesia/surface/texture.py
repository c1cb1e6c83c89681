"""Pictures of a parameterization: a checkerboard texture on the surface, and geometry images.

:func:`checkerboard` renders a mesh with the checkerboard of its ``uv`` coordinates as a
texture (the classic picture of a parameterization: squares that stay square where the
map is conformal, and keep their size where it preserves area), shaded, seen from a given
direction. :func:`geometry_image` resamples the surface's positions on a regular grid over
the uv square (Gu, Gortler and Hoppe 2002). Both rasterize triangles with numpy alone (no
OpenGL, no display: the same pixels here, in CI and headless), through
:func:`rasterize`: per pixel, the face that covers it (the nearest, given depths) and its
barycentric coordinates there.
"""

from __future__ import annotations

import numpy as np

from .._validate import as_numeric
from ..mesh.trimesh import TriMesh

__all__ = ["checker_pattern", "checkerboard", "geometry_image", "rasterize"]

_BLOCK = 1 << 22  # candidate (face, pixel) pairs handled at once


def _covering(points: np.ndarray, faces: np.ndarray, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every (face, pixel, barycentric) with the pixel centre inside the face, in blocks."""
    h, w = shape
    tri = points[faces]  # (m, 3, 2), x = column, y = row
    lo = np.clip(np.ceil(tri.min(axis=1) - 0.5), 0, [w, h]).astype(np.int64)
    hi = np.clip(np.floor(tri.max(axis=1) - 0.5), -1, [w - 1, h - 1]).astype(np.int64)
    span = np.maximum(hi - lo + 1, 0)
    counts = span[:, 0] * span[:, 1]
    out_f, out_p, out_b = [], [], []
    ends = np.cumsum(counts)
    start = 0
    while start < len(faces):
        base = ends[start - 1] if start else 0
        stop = max(int(np.searchsorted(ends, base + _BLOCK, side="right")), start + 1)
        f = np.repeat(np.arange(start, stop), counts[start:stop])
        k = np.arange(len(f)) - np.repeat(ends[start:stop] - counts[start:stop] - base, counts[start:stop])
        col = lo[f, 0] + k % span[f, 0]
        row = lo[f, 1] + k // span[f, 0]
        a, b, c = tri[f, 0], tri[f, 1], tri[f, 2]
        px, py = col + 0.5, row + 0.5
        det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
        with np.errstate(divide="ignore", invalid="ignore"):
            l1 = ((px - a[:, 0]) * (c[:, 1] - a[:, 1]) - (py - a[:, 1]) * (c[:, 0] - a[:, 0])) / det
            l2 = ((b[:, 0] - a[:, 0]) * (py - a[:, 1]) - (b[:, 1] - a[:, 1]) * (px - a[:, 0])) / det
        bary = np.stack([1 - l1 - l2, l1, l2], axis=1)
        inside = (det != 0) & (bary >= -1e-12).all(axis=1)
        out_f.append(f[inside])
        out_p.append((row * w + col)[inside])
        out_b.append(bary[inside])
        start = stop
    return np.concatenate(out_f), np.concatenate(out_p), np.concatenate(out_b)


def rasterize(
    points: object, faces: object, shape: tuple[int, int], depth: object = None
) -> tuple[np.ndarray, np.ndarray]:
    """The face covering each pixel of an image, and the pixel's barycentric coordinates.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Vertex positions in pixel units: ``(column, row)``, pixel ``(i, j)`` covering
        ``[j, j + 1] x [i, i + 1]`` (its centre is sampled).
    faces : array_like of int, shape (m, 3)
        Triangles, either orientation.
    shape : (int, int)
        Image height and width.
    depth : array_like, shape (n,), optional
        Per-vertex depth; where faces overlap, the smallest interpolated depth wins
        (else the last face listed).

    Returns
    -------
    face : ndarray of int64, shape (h, w)
        The covering face, ``-1`` where none.
    barycentric : ndarray, shape (h, w, 3)
        Weights of the face's three corners at the pixel centre (0 where no face).

    Examples
    --------
    >>> import numpy as np
    >>> face, bary = rasterize(np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]), np.array([[0, 1, 2]]), (4, 4))
    >>> (face + 1).tolist()  # the lower-left half of a 4 x 4 image (rows down)
    [[1, 1, 1, 1], [1, 1, 1, 0], [1, 1, 0, 0], [1, 0, 0, 0]]
    >>> bary[0, 0].tolist()
    [0.75, 0.125, 0.125]
    """
    pts = as_numeric("points", points).astype(np.float64)
    tri = np.asarray(faces)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"points: expected shape (n, 2), got {pts.shape}")
    if tri.ndim != 2 or tri.shape[1] != 3 or not np.issubdtype(tri.dtype, np.integer):
        raise ValueError(f"faces: expected an integer array of shape (m, 3), got {tri.dtype} {tri.shape}")
    h, w = (int(shape[0]), int(shape[1]))
    if h < 1 or w < 1:
        raise ValueError(f"shape: expected a positive height and width, got {shape}")
    f, p, b = _covering(pts, tri.astype(np.int64), (h, w))
    if depth is not None:
        z = as_numeric("depth", depth).astype(np.float64)
        if z.shape != (len(pts),):
            raise ValueError(f"depth: expected shape ({len(pts)},), got {z.shape}")
        order = np.lexsort((-np.einsum("ij,ij->i", b, z[tri[f]]), p))  # per pixel, the nearest last
        f, p, b = f[order], p[order], b[order]
    face = np.full(h * w, -1, dtype=np.int64)
    bary = np.zeros((h * w, 3))
    face[p] = f  # with repeated pixels, the last assignment wins
    bary[p] = b
    return face.reshape(h, w), bary.reshape(h, w, 3)


def _as_uv(mesh: TriMesh, uv: object) -> np.ndarray:
    x = as_numeric("uv", uv).astype(np.float64)
    if x.shape != (mesh.n_vertices, 2):
        raise ValueError(f"uv: expected shape ({mesh.n_vertices}, 2), got {x.shape}")
    if not np.isfinite(x).all():
        raise ValueError("uv: the coordinates must be finite")
    return x


def _unit_square(uv: np.ndarray) -> np.ndarray:
    """``uv`` moved and scaled uniformly (aspect kept) into [0, 1]^2, touching 0 and 1."""
    lo = uv.min(axis=0)
    extent = float((uv.max(axis=0) - lo).max())
    if extent <= 0:
        raise ValueError("uv: all points coincide")
    return (uv - lo) / extent


def checker_pattern(uv: object, squares: int = 8) -> np.ndarray:
    """0 or 1 per point: the colour of the checkerboard of ``squares`` per unit of ``uv``.

    Examples
    --------
    >>> checker_pattern([[0.05, 0.05], [0.2, 0.05], [0.2, 0.2]], squares=8).tolist()
    [0, 1, 0]
    """
    x = as_numeric("uv", uv).astype(np.float64)
    if isinstance(squares, bool) or not isinstance(squares, int | np.integer) or squares < 1:
        raise ValueError(f"squares: expected a positive integer, got {squares!r}")
    k = np.floor(x * squares).astype(np.int64)
    return ((k[..., 0] + k[..., 1]) % 2).astype(np.int64)


def _view_rotation(azimuth: float, elevation: float) -> np.ndarray:
    """Rows: the screen's right, up and towards-the-viewer axes in mesh coordinates."""
    a, e = np.radians(azimuth), np.radians(elevation)
    toward = np.array([np.cos(e) * np.sin(a), np.sin(e), np.cos(e) * np.cos(a)])  # y is up
    right = np.cross([0.0, 1.0, 0.0], toward)
    right = right / np.linalg.norm(right) if np.linalg.norm(right) > 1e-12 else np.array([1.0, 0.0, 0.0])
    return np.stack([right, np.cross(toward, right), toward])


def checkerboard(
    mesh: TriMesh,
    uv: object,
    *,
    size: int = 512,
    squares: int = 12,
    azimuth: float = 0.0,
    elevation: float = 0.0,
    colors: tuple[tuple[int, int, int], tuple[int, int, int]] = ((235, 235, 225), (200, 60, 40)),
    background: tuple[int, int, int] = (255, 255, 255),
) -> np.ndarray:
    """An RGB picture (size, size, 3) of the mesh textured by the checkerboard of ``uv``.

    Orthographic view along ``-toward`` (``azimuth`` about the y axis from +z,
    ``elevation`` above the x-z plane, degrees; y up on the screen), the mesh fitted to the
    picture. ``uv`` is scaled uniformly into the unit square (the squares stay square) and
    cut into ``squares`` per side; each pixel is shaded by the interpolated vertex normal
    under a light at the viewer (both sides of the surface lit alike).

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> m = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> rgb = checkerboard(m, m.vertices[:, :2], size=64, squares=2)
    >>> rgb.shape, rgb.dtype.name
    ((64, 64, 3), 'uint8')
    >>> len(np.unique(rgb.reshape(-1, 3), axis=0))  # background and the two colours (flat, lit face on)
    3
    """
    if not isinstance(mesh, TriMesh):
        raise TypeError(f"mesh: expected a geodesia.TriMesh, got {type(mesh).__name__}")
    tex = _unit_square(_as_uv(mesh, uv))
    if isinstance(size, bool) or not isinstance(size, int | np.integer) or size < 8:
        raise ValueError(f"size: expected an integer of at least 8, got {size!r}")
    R = _view_rotation(azimuth, elevation)
    p = mesh.vertices @ R.T  # screen right, up, toward
    centre = 0.5 * (p.max(axis=0) + p.min(axis=0))
    scale = 0.92 * size / float((p.max(axis=0) - p.min(axis=0))[:2].max())
    pix = np.stack([(p[:, 0] - centre[0]) * scale + size / 2, size / 2 - (p[:, 1] - centre[1]) * scale], axis=1)
    face, bary = rasterize(pix, mesh.faces, (size, size), depth=-p[:, 2])
    hit = face >= 0
    corners = mesh.faces[face[hit]]
    w = bary[hit]
    at = np.einsum("pk,pkd->pd", w, tex[corners])
    normal = np.einsum("pk,pkd->pd", w, mesh.vertex_normals[corners] @ R.T)
    light = np.abs(normal[:, 2]) / np.maximum(np.linalg.norm(normal, axis=1), 1e-300)
    shade = 0.3 + 0.7 * light
    palette = np.asarray(colors, dtype=np.float64)
    rgb = np.empty((size, size, 3))
    rgb[:] = np.asarray(background, dtype=np.float64)
    rgb[hit] = palette[checker_pattern(at, squares)] * shade[:, None]
    return np.clip(np.rint(rgb), 0, 255).astype(np.uint8)


def geometry_image(mesh: TriMesh, uv: object, size: int = 64) -> np.ndarray:
    """The surface positions resampled on a ``size`` x ``size`` grid over the uv square.

    ``uv`` is moved and scaled uniformly into the unit square; pixel ``(i, j)`` samples
    the point ``((j + 0.5) / size, 1 - (i + 0.5) / size)`` (row 0 at the top, v up),
    interpolating the 3-D positions barycentrically in the uv triangle that contains it.
    Pixels outside the map's image are NaN. For an injective map (no flipped face) each
    pixel lies in one triangle.

    Returns
    -------
    ndarray, shape (size, size, 3)

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> m = TriMesh([[0, 0, 0], [2, 0, 0], [2, 2, 1], [0, 2, 1]], [[0, 1, 2], [0, 2, 3]])
    >>> g = geometry_image(m, m.vertices[:, :2] / 2, size=4)
    >>> g.shape
    (4, 4, 3)
    >>> g[3, 0].round(12).tolist(), g[0, 3].round(12).tolist()  # bottom left and top right pixels
    ([0.25, 0.25, 0.125], [1.75, 1.75, 0.875])
    """
    if not isinstance(mesh, TriMesh):
        raise TypeError(f"mesh: expected a geodesia.TriMesh, got {type(mesh).__name__}")
    tex = _unit_square(_as_uv(mesh, uv))
    if isinstance(size, bool) or not isinstance(size, int | np.integer) or size < 1:
        raise ValueError(f"size: expected a positive integer, got {size!r}")
    pix = np.stack([tex[:, 0] * size, (1 - tex[:, 1]) * size], axis=1)
    face, bary = rasterize(pix, mesh.faces, (size, size))
    out = np.full((size, size, 3), np.nan)
    hit = face >= 0
    out[hit] = np.einsum("pk,pkd->pd", bary[hit], mesh.vertices[mesh.faces[face[hit]]])
    return out
