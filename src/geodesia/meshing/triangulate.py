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

import numpy as np
from scipy.spatial import Delaunay

from .._validate import as_int
from ..eikonal import march
from ..grid.riemann_fps import riemann_fps
from ..grid.riemannian import RiemannianMetric
from ..sampling.delaunay import geodesic_delaunay
from ..sampling.sampling import Sampling
from .flips import EdgeTable, flip_edges, l2_flips
from .imagemesh import ImageMesh
from .metrics import image_metric
from .raster import fit_p0, fit_p1, orient_ccw, rasterize

__all__ = ["delaunay_faces", "image_samples", "mesh_image"]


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


def delaunay_faces(points: object) -> np.ndarray:
    """The Euclidean Delaunay triangles of 2-D points, counter-clockwise in ``(row, col)``
    (Qhull, deterministic for a given input)."""
    p = np.asarray(points, dtype=np.float64)
    return orient_ccw(p, Delaunay(p).simplices)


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
               connectivity: str = "geodesic", optimize: int = 0) -> ImageMesh:  # fmt: skip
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
        Rounds of mesh optimisation (P1): edge flips that lower the L2 error, then a
        refit; a round is kept only if the error went down.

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
    values = fit_p1(r, f)
    err = _sq_error(r, values, f)
    for _ in range(optimize):
        nf = l2_flips(pts, faces, values, f)
        nr = rasterize(pts, nf, f.shape)
        nv = fit_p1(nr, f)
        ne = _sq_error(nr, nv, f)
        if ne >= err:
            break
        faces, values, err = nf, nv, ne
    return ImageMesh(pts, faces, values, f.shape, "P1")


def _sq_error(r: object, values: np.ndarray, f: np.ndarray) -> float:
    a = r.matrix()
    return float(np.sum((a @ values - f.ravel()) ** 2))
