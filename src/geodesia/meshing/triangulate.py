"""Meshes of images: anisotropic farthest-point sampling of the pixel grid under a sizing
field, connected by the geodesic Delaunay triangulation, conformed to the square.

The samples start at the four corners and each new one is the grid point farthest from
the others in the geodesic distance of the metric (Peyre and Cohen 2006); the samples
along the border follow from it (the farthest points of a square lie on its sides first).
The geodesic Voronoi cells give the geodesic Delaunay edges; since those need not tile the
square, the triangulation is the Euclidean Delaunay triangulation of the samples (which
covers the square exactly: the corners are samples) with edges flipped towards the
geodesic Delaunay ones wherever the quad is convex.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._validate import as_int
from ..eikonal import march
from ..grid.riemann_fps import riemann_fps
from ..grid.riemannian import RiemannianMetric
from ..sampling.delaunay import geodesic_delaunay
from ..sampling.sampling import Sampling
from .flips import EdgeTable, flip_edges, l2_flips
from .imagemesh import ImageMesh
from .metrics import image_metric
from .raster import delaunay_faces, fit_p0, fit_p1, rasterize, render_p1
from .relocate import relocate_vertices

__all__ = ["MeshFit", "delaunay_faces", "fixed_connectivity", "image_samples", "insert_vertices", "mesh_image"]


def image_samples(metric: object, n: int) -> Sampling:
    """Farthest-point sampling of a 2-D grid from its four corners.

    Parameters
    ----------
    metric : RiemannianMetric, array (h, w, 2, 2) of tensors, or a cost array (h, w)
    n : int
        Number of samples, >= 4 (the corners are the first four).

    Returns
    -------
    Sampling
        Points ``(n, 2)`` in grid indices, in the order chosen (any prefix of length
        ``k >= 4`` is the sampling of ``k`` points), labels (Voronoi cells), radii.

    Examples
    --------
    >>> import numpy as np
    >>> s = image_samples(np.ones((9, 9)), 5)
    >>> s.points.tolist()
    [[0, 0], [0, 8], [8, 0], [8, 8], [4, 4]]
    """
    m = np.asarray(metric) if not hasattr(metric, "shape") or isinstance(metric, np.ndarray) else metric
    if isinstance(m, np.ndarray) and m.ndim == 4:
        m = RiemannianMetric(m, max_anisotropy=1e3)
    shape = tuple(int(s) for s in m.shape[:2])
    n = as_int("n", n, low=4, high=shape[0] * shape[1])
    corners = np.array([[0, 0], [0, shape[1] - 1], [shape[0] - 1, 0], [shape[0] - 1, shape[1] - 1]], dtype=np.int64)
    front = march(m, corners.astype(float), labels=True)
    if isinstance(m, RiemannianMetric) and m.ndim == 2:  # the whole loop in the core, same samples
        points, distance, labels, radii = riemann_fps(m, front.distance, front.labels, corners, n)
        return Sampling(points, distance, labels, np.r_[[np.inf] * 3, radii[3:]], m)
    distance = np.array(front.distance)
    labels = np.asarray(front.labels, dtype=np.int32).copy()
    points, radii = list(corners), []
    for k in range(4, n + 1):
        idx = int(np.argmax(np.where(np.isfinite(distance), distance, -1.0)))
        r = float(distance.flat[idx])
        radii.append(r)
        if k == n:
            break
        p = np.array(np.unravel_index(idx, shape), dtype=np.int64)
        f = march(m, p[None].astype(float), max_distance=r)
        closer = f.distance < distance
        distance[closer] = f.distance[closer]
        labels[closer] = k
        points.append(p)
    return Sampling(np.asarray(points), distance, labels, np.r_[[np.inf] * 3, radii], m)


def _towards(faces: np.ndarray, points: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Flip edges that are not in ``target`` (triangles) into ones that are."""
    n = len(points)
    t = np.sort(np.asarray(target, dtype=np.int64), axis=1)
    keys = np.unique(np.concatenate([t[:, 0] * n + t[:, 1], t[:, 1] * n + t[:, 2], t[:, 0] * n + t[:, 2]]))

    def gain(f: np.ndarray, e: EdgeTable, ok: np.ndarray) -> np.ndarray:
        new = np.minimum(e.c, e.d) * n + np.maximum(e.c, e.d)
        return np.isin(new, keys).astype(float) - np.isin(e.key, keys)

    return flip_edges(points, faces, gain, max_rounds=20)


def mesh_image(image: object, n: int, *, metric: object = None, approximation: str = "P1",
               connectivity: str = "geodesic", optimize: int = 0,
               progress: Callable[[float], None] | None = None) -> ImageMesh:  # fmt: skip
    """Mesh an image with ``n`` vertices and approximate it on the mesh (L2-optimal).

    Parameters
    ----------
    image : array_like (h, w)
    n : int
        Number of vertices (>= 4).
    metric : array (h, w, 2, 2), RiemannianMetric or cost array, optional
        The sizing field (default :func:`~geodesia.meshing.image_metric`).
    approximation : {"P1", "P0"}
        Vertex values (continuous, piecewise linear) or face values (piecewise constant).
    connectivity : {"geodesic", "delaunay"}
        Triangles: the geodesic Delaunay ones (conformed to the square), or the
        Euclidean Delaunay triangulation of the samples.
    optimize : int
        Rounds of mesh optimisation (P1): vertex relocation on the pixel grid
        (:func:`~geodesia.meshing.relocate.relocate_vertices`) and the edge flips that
        lower the L2 error, each followed by a refit; a round is kept only if the error
        went down.
    progress : callable, optional
        Called with the share of the optimisation rounds done (it may raise to stop).

    Returns
    -------
    ImageMesh

    Examples
    --------
    >>> import numpy as np
    >>> r, c = np.mgrid[:32, :32]
    >>> img = 200.0 * (np.hypot(r - 16, c - 12) < 9)
    >>> m = mesh_image(img, 80)
    >>> m.n_vertices, m.raster.covered, m.psnr(img) > 15
    (80, True, True)
    """
    f = np.asarray(image, dtype=np.float64)
    if f.ndim != 2:
        raise ValueError(f"image: expected a 2-D array, got shape {f.shape}")
    if approximation not in ("P1", "P0"):
        raise ValueError(f"approximation: expected 'P1' or 'P0', got {approximation!r}")
    if connectivity not in ("geodesic", "delaunay"):
        raise ValueError(f"connectivity: expected 'geodesic' or 'delaunay', got {connectivity!r}")
    optimize = as_int("optimize", optimize, low=0)
    s = image_samples(image_metric(f, n) if metric is None else metric, n)
    pts = s.points.astype(np.float64)
    faces = delaunay_faces(pts)
    if connectivity == "geodesic":
        faces = _towards(faces, pts, geodesic_delaunay(s))
    r = rasterize(pts, faces, f.shape)
    if approximation == "P0":
        return ImageMesh(pts, faces, fit_p0(r, f), f.shape, "P0")
    if optimize == 0:
        return ImageMesh(pts, faces, fit_p1(r, f), f.shape, "P1")
    evaluate = fixed_connectivity(f)
    fit = relocate_vertices(pts, f, evaluate, state=evaluate(pts, faces), rounds=optimize, progress=progress).state
    return ImageMesh(fit.points, fit.faces, fit.values, f.shape, "P1")


class MeshFit:
    """A mesh with its L2-optimal P1 values and their squared error on the image."""

    __slots__ = ("error", "faces", "points", "values")

    def __init__(self, points: np.ndarray, faces: np.ndarray, values: np.ndarray, error: float) -> None:
        self.points, self.faces, self.values, self.error = points, faces, values, error

    def __repr__(self) -> str:
        return f"MeshFit({len(self.points)} vertices, {len(self.faces)} triangles, error {self.error:.6g})"


def fixed_connectivity(image: object, flip_rounds: int = 2) -> Callable[..., MeshFit]:
    """The evaluation of moved points that keeps the mesh: refit, ``flip_rounds`` rounds
    of the flips that lower the L2 error (:func:`~geodesia.meshing.flips.l2_flips`), refit.

    Examples
    --------
    >>> import numpy as np
    >>> ev = fixed_connectivity(np.add.outer(np.arange(5.0), np.arange(5.0)) ** 2)
    >>> pts = np.array([[0, 0], [0, 4], [4, 0], [4, 4], [2, 2]], float)
    >>> ev(pts, delaunay_faces(pts))
    MeshFit(5 vertices, 4 triangles, error 55.7143)
    """
    f = np.asarray(image, dtype=np.float64)

    def evaluate(points: np.ndarray, faces: np.ndarray) -> MeshFit:
        r = rasterize(points, faces, f.shape)
        if flip_rounds:
            faces = l2_flips(points, faces, fit_p1(r, f), f, max_rounds=flip_rounds)
            r = rasterize(points, faces, f.shape)
        values = fit_p1(r, f)
        return MeshFit(points, faces, values, float(np.sum((render_p1(r, values) - f) ** 2)))

    return evaluate


def insert_vertices(points: np.ndarray, faces: np.ndarray, new: np.ndarray, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Insert grid points into a triangulation of the grid by splitting the triangle that
    holds each in three; a point on a side, or a second point in a triangle, is left out.

    Examples
    --------
    >>> import numpy as np
    >>> pts = np.array([[0, 0], [0, 4], [4, 0], [4, 4]], float)
    >>> p, f = insert_vertices(pts, delaunay_faces(pts), np.array([[1, 2], [3, 2]]), (5, 5))
    >>> len(p), len(f)
    (6, 6)
    """
    r = rasterize(points, faces, shape)
    owner = np.full(shape[0] * shape[1], -1, dtype=np.int64)
    owner[r.pixel] = r.face
    weights = np.zeros((shape[0] * shape[1], 3))
    weights[r.pixel] = r.weights
    flat = new[:, 0] * shape[1] + new[:, 1]
    tri = owner[flat]
    inside = (tri >= 0) & (weights[flat].min(axis=1) > 1e-9)
    keep = np.flatnonzero(inside)
    keep = keep[np.unique(tri[keep], return_index=True)[1]]  # the first point of each triangle
    keep.sort()
    t = tri[keep]
    ids = len(points) + np.arange(len(keep))
    a, b, c = faces[t, 0], faces[t, 1], faces[t, 2]
    out = np.array(faces, dtype=np.int64)
    out[t] = np.stack([a, b, ids], axis=1)
    out = np.vstack([out, np.stack([b, c, ids], axis=1), np.stack([c, a, ids], axis=1)])
    return np.vstack([points, new[keep].astype(np.float64)]), out
