"""Triangulations of binary shapes: boundary samples on the contour, interior samples by
geodesic farthest points inside the shape, a constrained Delaunay triangulation (Triangle)
that keeps the contour, and the quality of the result beside Triangle's own quality mesh
with the same vertex count."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..eikonal import march

__all__ = ["DomainMesh", "mesh_domain", "triangle_quality", "triangle_reference"]


def triangle_quality(points: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per triangle: the smallest angle (degrees) and the radius ratio ``2 r_in / r_out``
    (1 for an equilateral triangle, 0 for a degenerate one).

    Examples
    --------
    >>> import numpy as np
    >>> a, r = triangle_quality(np.array([[0, 0], [1, 0], [0.5, np.sqrt(3) / 2]]), np.array([[0, 1, 2]]))
    >>> round(float(a[0]), 6), round(float(r[0]), 6)
    (60.0, 1.0)
    """
    p = np.asarray(points, dtype=np.float64)[np.asarray(faces)]
    la = np.linalg.norm(p[:, 1] - p[:, 2], axis=1)
    lb = np.linalg.norm(p[:, 2] - p[:, 0], axis=1)
    lc = np.linalg.norm(p[:, 0] - p[:, 1], axis=1)
    s = 0.5 * (la + lb + lc)
    area = np.sqrt(np.maximum(s * (s - la) * (s - lb) * (s - lc), 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.nan_to_num(2 * (area / s) / (la * lb * lc / (4 * area)))
        cos = np.stack([(lb**2 + lc**2 - la**2) / (2 * lb * lc), (la**2 + lc**2 - lb**2) / (2 * la * lc),
                        (la**2 + lb**2 - lc**2) / (2 * la * lb)], axis=1)  # fmt: skip
    return np.degrees(np.arccos(np.clip(np.nan_to_num(cos, nan=1.0), -1, 1))).min(axis=1), ratio


@dataclass(frozen=True, repr=False)
class DomainMesh:
    """A triangulation of a binary shape.

    Attributes
    ----------
    points : ndarray (n, 2)
        ``(row, col)``, pixel units.
    faces : ndarray of int (m, 3)
    n_boundary : int
        The first ``n_boundary`` points are the contour samples.
    min_angle, mean_radius_ratio : float
        Quality: the smallest angle (degrees) and the mean of ``2 r_in / r_out``.
    """

    points: np.ndarray
    faces: np.ndarray
    n_boundary: int
    min_angle: float
    mean_radius_ratio: float

    def __repr__(self) -> str:
        return (f"DomainMesh({len(self.points)} vertices ({self.n_boundary} on the contour), {len(self.faces)} "
                f"triangles, min angle {self.min_angle:.1f} deg, radius ratio {self.mean_radius_ratio:.3f})")  # fmt: skip


def _contours(mask: np.ndarray, size: float) -> list[np.ndarray]:
    try:
        from skimage.measure import find_contours
    except ImportError:  # pragma: no cover - the `mesh` extra
        raise ImportError("mesh_domain needs scikit-image (pip install 'geodesia[mesh]')") from None

    out = []
    for c in find_contours(np.pad(mask.astype(float), 1), 0.5):
        c = c[:-1] - 1.0  # closed: the last point repeats the first
        seg = np.linalg.norm(np.diff(np.vstack([c, c[:1]]), axis=0), axis=1)
        length = float(seg.sum())
        k = round(length / size)
        if k < 3:
            continue
        t = np.concatenate([[0.0], np.cumsum(seg)])
        closed = np.vstack([c, c[:1]])
        at = np.arange(k) * (length / k)
        out.append(np.stack([np.interp(at, t, closed[:, 0]), np.interp(at, t, closed[:, 1])], axis=1))
    return out


def mesh_domain(mask: object, size: float = 8.0, *, metric: object = None) -> DomainMesh:
    """Triangulate a binary shape with edges of about ``size`` pixels.

    The contour (marching squares, every component and hole) is sampled by arclength every
    ``size`` pixels; interior samples are farthest points of the geodesic distance inside
    the shape (in ``metric``: a cost array or any metric :func:`geodesia.march` takes;
    default 1), added until the covering radius falls below ``0.7 size``; Triangle's
    constrained Delaunay triangulation keeps the contour's segments, and triangles outside
    the shape are dropped.

    Examples
    --------
    >>> import numpy as np
    >>> r, c = np.mgrid[:64, :64]
    >>> m = mesh_domain(np.hypot(r - 32, c - 32) < 25, size=6.0)
    >>> 60 < len(m.points) < 140, m.min_angle > 15
    (True, True)
    """
    import triangle  # a dependency; loaded on use

    shape_mask = np.asarray(mask, dtype=bool)
    if shape_mask.ndim != 2 or not shape_mask.any():
        raise ValueError("mask: expected a 2-D boolean image with at least one True pixel")
    if not size >= 1:
        raise ValueError(f"size: expected >= 1 pixel, got {size!r}")
    loops = _contours(shape_mask, float(size))
    if not loops:
        raise ValueError(f"mask: the shape is too small for edges of {size:g} pixels")
    boundary = np.vstack(loops)
    segments, start = [], 0
    for loop in loops:
        idx = np.arange(start, start + len(loop))
        segments.append(np.stack([idx, np.roll(idx, -1)], axis=1))
        start += len(loop)
    interior = _interior(shape_mask, float(size), metric)
    pts = np.vstack([boundary, interior])
    t = triangle.triangulate({"vertices": pts[:, ::-1], "segments": np.vstack(segments)}, "pQ")
    pts2 = t["vertices"][:, ::-1]
    faces = _inside(t["triangles"], pts2, shape_mask)
    ang, rr = triangle_quality(pts2, faces)
    return DomainMesh(pts2, faces, len(boundary), float(ang.min()), float(rr.mean()))


def _interior(mask: np.ndarray, size: float, metric: object) -> np.ndarray:
    from scipy.ndimage import binary_erosion

    cost = np.ones(mask.shape) if metric is None else metric
    edge = mask & ~binary_erosion(mask, border_value=0)  # the shape's border pixels: the contour's side
    distance = np.array(march(cost, edge, mask=mask).distance)
    points = []
    for _ in range(int(mask.sum())):
        d = np.where(np.isfinite(distance) & mask, distance, -1.0)
        i = int(np.argmax(d))
        r = float(d.flat[i])
        if r < 0.7 * size:
            break
        p = np.array(np.unravel_index(i, mask.shape), dtype=float)
        points.append(p)
        f = march(cost, p[None], mask=mask, max_distance=r)
        distance = np.minimum(distance, f.distance)
    return np.asarray(points).reshape(-1, 2)


def _inside(faces: np.ndarray, pts: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The triangles whose centroid lies in the shape (drops holes and concavities)."""
    c = np.round(pts[faces].mean(axis=1)).astype(int)
    c = np.clip(c, 0, np.array(mask.shape) - 1)
    return faces[mask[c[:, 0], c[:, 1]]]


def triangle_reference(mask: object, size: float, n_vertices: int, *, min_angle: float = 30.0) -> DomainMesh:
    """Triangle's quality mesh (``q`` min angle, an area bound tuned to about ``n_vertices``)
    on the same contour samples: the peer of :func:`mesh_domain`.

    Examples
    --------
    >>> import numpy as np
    >>> r, c = np.mgrid[:64, :64]
    >>> disk = np.hypot(r - 32, c - 32) < 25
    >>> ref = triangle_reference(disk, 6.0, 100)
    >>> abs(len(ref.points) - 100) <= 10, ref.min_angle >= 30
    (True, True)
    """
    import triangle  # a dependency; loaded on use

    shape_mask = np.asarray(mask, dtype=bool)
    loops = _contours(shape_mask, float(size))
    boundary = np.vstack(loops)
    segments, start = [], 0
    for loop in loops:
        idx = np.arange(start, start + len(loop))
        segments.append(np.stack([idx, np.roll(idx, -1)], axis=1))
        start += len(loop)
    area = float(shape_mask.sum()) / max(n_vertices, 1) * 2.0
    for _ in range(12):
        t = triangle.triangulate({"vertices": boundary[:, ::-1], "segments": np.vstack(segments)}, f"pq{min_angle:g}a{area:.6g}Q")
        n = len(t["vertices"])
        if abs(n - n_vertices) <= 0.02 * n_vertices:
            break
        area *= (n / n_vertices) ** 1.0
    pts = t["vertices"][:, ::-1]
    faces = _inside(t["triangles"], pts, shape_mask)
    ang, rr = triangle_quality(pts, faces)
    return DomainMesh(pts, faces, len(boundary), float(ang.min()), float(rr.mean()))
