"""Farthest-point sampling on meshes and grids, in any geodesic metric.

Farthest-point sampling (Peyre and Cohen 2006) adds, one at a time, the point farthest
from the samples so far, in the geodesic distance of a metric: after ``n`` samples the
largest distance (the covering radius) is at most twice the best possible, and the samples
are at least that far apart. Each new sample updates the distance map by a march that only
visits the points it brings closer: on meshes a march bounded by the current map (in the
core), on grids a march stopped at the current covering radius (a new sample's cell lies
within it; for a 2-D RiemannianMetric the whole loop runs in the core, grid.riemann_fps). The labels of the map are the geodesic Voronoi cells; cells that meet at a
face (mesh) or at a 2 x 2 block of pixels (grid) give the geodesic Delaunay triangles.
"""

from __future__ import annotations

import math

import numpy as np

from .._result import State
from .._solve import MarchOptions
from .._validate import as_vertex_indices
from ..eikonal import march
from ..grid.march import grid_factoring
from ..grid.riemann_fps import riemann_fps
from ..grid.riemannian import RiemannianMetric
from ..mesh.march import march_bounded
from ..mesh.metric import MeshMetric, as_mesh_metric
from ..mesh.trimesh import TriMesh
from .sampling import Sampling, sample_count

__all__ = ["farthest_point_sampling", "grid_shape"]


def farthest_point_sampling(domain: object, n: int, *, start: object = None, **march_kwargs: object) -> Sampling:
    """Farthest-point sampling of a mesh or a grid in a geodesic metric.

    Parameters
    ----------
    domain : TriMesh, MeshMetric, or anything :func:`geodesia.march` accepts on grids
        (a cost array, an IsotropicMetric or a RiemannianMetric).
    n : int
        Number of samples (at most the number of reachable points).
    start : int or sequence of int, optional
        First sample: a vertex index (mesh) or grid index (grid). Default: vertex 0, or
        the grid point at the centre.
    **march_kwargs
        Grids only: passed to :func:`geodesia.march` (``spacing``, ``mask``, ``order``...).

    Returns
    -------
    Sampling

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> sphere = geodesia.TriMesh.icosphere(4)
    >>> s = geodesia.farthest_point_sampling(sphere, 12)
    >>> len(s.points), bool(0.6524 < s.covering_radius < 2 * 0.6524)  # optimum: the icosahedron
    (12, True)
    >>> g = geodesia.farthest_point_sampling(np.ones((64, 64)), 4, start=(0, 0))
    >>> g.points.tolist()
    [[0, 0], [63, 63], [0, 63], [63, 0]]
    """
    n = sample_count(n)
    if isinstance(domain, TriMesh | MeshMetric):
        if march_kwargs:
            raise ValueError(f"{next(iter(march_kwargs))}: not available for mesh sampling (use a MeshMetric)")
        return _fps_mesh(as_mesh_metric(domain), n, start)
    return _fps_grid(domain, n, start, march_kwargs)


def _fps_mesh(m: MeshMetric, n: int, start: object) -> Sampling:
    mesh = m.mesh
    nv = mesh.n_vertices
    if n > nv:
        raise ValueError(f"n: {n} samples requested from a mesh of {nv} vertices")
    first = 0 if start is None else as_vertex_indices("start", start, nv, allow_mask=False)
    if np.size(first) != 1:
        raise ValueError("start: expected one vertex index")
    s = int(np.ravel(first)[0])
    distance = np.full(nv, np.inf)
    labels = np.full(nv, -1, dtype=np.int32)
    state = np.empty(nv, dtype=np.uint8)
    points, radii = [], []
    for k in range(n):
        march_bounded(m, np.array([s]), np.array([k]), distance, labels, state)
        points.append(s)
        finite = np.where(np.isfinite(distance), distance, -1.0)
        s = int(np.argmax(finite))
        radii.append(float(finite[s]))
        if finite[s] <= 0 and k + 1 < n:
            raise ValueError(f"n: only {k + 1} vertices are reachable from the first sample")
    return Sampling(np.asarray(points, dtype=np.int64), distance, labels, np.asarray(radii), m)


def _fps_grid(domain: object, n: int, start: object, kwargs: dict) -> Sampling:
    for bad in ("seeds", "labels", "targets", "max_distance", "seed_values"):
        if bad in kwargs:
            raise ValueError(f"{bad}: set by farthest_point_sampling")
    shape = grid_shape(domain)
    if start is None:
        start = tuple(s // 2 for s in shape)
    s = np.asarray(start)
    if s.shape != (len(shape),) or not np.issubdtype(s.dtype, np.integer):
        raise ValueError(f"start: expected {len(shape)} integer grid indices, got {start!r}")
    if np.any(s < 0) or np.any(s >= np.asarray(shape)):
        raise ValueError(f"start: {tuple(s.tolist())} lies outside the grid of shape {shape}")
    if n > math.prod(shape):
        raise ValueError(f"n: {n} samples requested from a grid of {math.prod(shape)} points")
    front = march(domain, s[None].astype(float), **kwargs)
    distance = np.array(front.distance)
    labels = np.where(front.state == State.ACCEPTED, 0, -1).astype(np.int32)
    if isinstance(domain, RiemannianMetric) and domain.ndim == 2 and set(kwargs) <= {"order", "mask", "factoring"}:
        return _fps_core(domain, n, s, distance, labels, kwargs)
    points, radii = [s.astype(np.int64)], []
    for k in range(1, n + 1):
        finite = np.where(np.isfinite(distance), distance, -1.0)
        idx = int(np.argmax(finite))
        r = float(finite.flat[idx])
        radii.append(r)
        if k == n:
            break
        if r <= 0:
            raise ValueError(f"n: only {k} grid points are reachable from the first sample")
        p = np.array(np.unravel_index(idx, shape), dtype=np.int64)
        f = march(domain, p[None].astype(float), max_distance=r, **kwargs)
        closer = f.distance < distance
        distance[closer] = f.distance[closer]
        labels[closer] = k
        points.append(p)
    return Sampling(np.asarray(points), distance, labels, np.asarray(radii), domain)


def _fps_core(domain: RiemannianMetric, n: int, s: np.ndarray, distance: np.ndarray, labels: np.ndarray,
              kwargs: dict) -> Sampling:  # fmt: skip
    """The loop of :func:`_fps_grid` in the core (the same samples, map and labels)."""
    opts = MarchOptions(order=kwargs.get("order"), factoring=kwargs.get("factoring"))
    factoring = grid_factoring(opts, s[None].astype(float), np.zeros(1))
    points, distance, labels, radii = riemann_fps(
        domain, distance, labels, s[None].astype(np.int64), n, order=opts.order or 2, factoring=factoring,
        mask=kwargs.get("mask"), stop_unreachable=True,
    )
    if len(points) < n:
        raise ValueError(f"n: only {len(points)} grid points are reachable from the first sample")
    return Sampling(points, distance, labels, np.where(np.isfinite(radii), radii, -1.0), domain)


def grid_shape(domain: object) -> tuple[int, ...]:
    """The grid shape of a grid domain (a metric or a cost array)."""
    shape = getattr(domain, "shape", None)
    if shape is None:
        shape = np.shape(domain)
    return tuple(int(s) for s in shape)
