"""Farthest-point sampling, geodesic Voronoi cells and Delaunay triangulations, remeshing.

Farthest-point sampling (Peyre and Cohen 2006) adds, one at a time, the point farthest
from the samples so far, in the geodesic distance of a metric: after ``n`` samples the
largest distance (the covering radius) is at most twice the best possible, and the samples
are at least that far apart. Each new sample updates the distance map by a march that only
visits the points it brings closer: on meshes a march bounded by the current map (in the
core), on grids a march stopped at the current covering radius (a new sample's cell lies
within it). The labels of the map are the geodesic Voronoi cells; cells that meet at a
face (mesh) or at a 2 x 2 block of pixels (grid) give the geodesic Delaunay triangles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from .front import State
from .mesh_march import MeshMetric, _as_metric, _vertex_indices, march_bounded
from .trimesh import TriMesh

__all__ = ["Sampling", "farthest_point_sampling", "geodesic_delaunay", "geodesic_lloyd", "geodesic_remesh", "hausdorff_distance"]


@dataclass(frozen=True, eq=False)
class Sampling:
    """Samples of a farthest-point sampling, with their distance map and Voronoi cells.

    Attributes
    ----------
    points : ndarray
        Mesh: vertex indices (n,). Grid: index coordinates (n, ndim), integers.
    distance : ndarray
        Geodesic distance to the nearest sample (per vertex, or the grid's shape).
    labels : ndarray of int32
        Index of the nearest sample: the geodesic Voronoi cells (-1: unreached).
    radii : ndarray (n,)
        Covering radius after each sample: ``radii[k]`` is the largest finite distance to
        samples ``0..k``. Non-increasing; sample ``k + 1`` sits at distance ``radii[k]``
        from the earlier ones.
    domain : TriMesh, MeshMetric or the grid metric
    """

    points: np.ndarray
    distance: np.ndarray
    labels: np.ndarray
    radii: np.ndarray
    domain: object

    @property
    def covering_radius(self) -> float:
        """Largest finite distance to the samples."""
        return float(self.radii[-1])

    @property
    def separation(self) -> float:
        """A lower bound of the smallest distance between two samples (``radii[-2]``)."""
        return float(self.radii[-2]) if len(self.radii) > 1 else math.inf


def _count(n: object) -> int:
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise ValueError(f"n: expected an integer >= 1 (the number of samples), got {n!r}")
    return int(n)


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
    n = _count(n)
    if isinstance(domain, TriMesh | MeshMetric):
        if march_kwargs:
            raise ValueError(f"{next(iter(march_kwargs))}: not available for mesh sampling (use a MeshMetric)")
        return _fps_mesh(_as_metric(domain), n, start)
    return _fps_grid(domain, n, start, march_kwargs)


def _fps_mesh(m: MeshMetric, n: int, start: object) -> Sampling:
    mesh = m.mesh
    nv = mesh.n_vertices
    if n > nv:
        raise ValueError(f"n: {n} samples requested from a mesh of {nv} vertices")
    first = 0 if start is None else _vertex_indices("start", start, nv, allow_mask=False)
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
    from .eikonal import march

    for bad in ("seeds", "labels", "targets", "max_distance", "seed_values"):
        if bad in kwargs:
            raise ValueError(f"{bad}: set by farthest_point_sampling")
    shape = _grid_shape(domain)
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


def geodesic_lloyd(
    sampling: Sampling, iterations: int = 5, *, centre: str = "centroid", **march_kwargs: object
) -> Sampling:
    """Relax samples towards the centres of their geodesic Voronoi cells.

    Each iteration moves every sample to the point of its cell nearest to the cell's
    centre and recomputes the cells with one multi-seed march. ``centre="centroid"`` is
    Lloyd's method (the area-weighted centroid on meshes, the mean position on grids): it
    evens out the cells. ``centre="minimax"`` takes the centre of the smallest ball around
    the cell's points (Badoiu and Clarkson's iteration), which targets the covering radius
    itself; as the covering radius does not decrease at every iteration, the best
    configuration met is returned. Farthest-point samples are well spread but irregular:
    on the sphere their covering radius is 1.25-1.35 times Fejes Toth's lower bound of the
    optimum, and 10 minimax iterations bring it to 1.1-1.2 (``benchmarks/RESULTS_mesh.md``).

    Parameters
    ----------
    sampling : Sampling
    iterations : int
    centre : {"centroid", "minimax"}
    **march_kwargs
        Grids: the arguments the sampling's marches used (``spacing``, ``mask``...).

    Examples
    --------
    >>> import geodesia
    >>> sphere = geodesia.TriMesh.icosphere(4)
    >>> s = geodesia.farthest_point_sampling(sphere, 50)
    >>> bool(geodesia.geodesic_lloyd(s, 5, centre="minimax").covering_radius < s.covering_radius)
    True
    """
    from .eikonal import march

    if isinstance(iterations, bool) or not isinstance(iterations, int | np.integer) or iterations < 0:
        raise ValueError(f"iterations: expected an integer >= 0, got {iterations!r}")
    if not isinstance(sampling, Sampling):
        raise TypeError(f"sampling: expected a Sampling, got {type(sampling).__name__}")
    if centre not in ("centroid", "minimax"):
        raise ValueError(f"centre: expected 'centroid' or 'minimax', got {centre!r}")
    domain, points, labels = sampling.domain, sampling.points.copy(), sampling.labels
    mesh_case = isinstance(domain, MeshMetric)
    if mesh_case:
        mesh = domain.mesh
        weight = np.zeros(mesh.n_vertices)
        for k in range(3):
            np.add.at(weight, mesh.faces[:, k], mesh.face_areas / 3)
        coords = mesh.vertices
    else:
        spacing = march_kwargs.get("spacing", getattr(domain, "spacing", None))
        scale = np.ones(labels.ndim) if spacing is None else np.broadcast_to(np.asarray(spacing, float), (labels.ndim,))
        coords = np.indices(labels.shape).reshape(labels.ndim, -1).T * scale
        weight = np.ones(len(coords))
    n = len(points)
    front = None
    best = (sampling.covering_radius, sampling)
    for _ in range(int(iterations)):
        lab = labels.reshape(-1)
        idx = np.flatnonzero(lab >= 0)
        li = lab[idx]
        if centre == "centroid":
            w = weight[idx]
            total = np.bincount(li, weights=w, minlength=n)
            c = np.stack([np.bincount(li, weights=w * coords[idx, d], minlength=n) for d in range(coords.shape[1])], 1)
            c /= np.maximum(total, 1e-300)[:, None]
        else:
            seed_flat = points if mesh_case else np.ravel_multi_index(tuple(points.T), labels.shape)
            c = coords[seed_flat].astype(float)
            order = np.argsort(li, kind="stable")
            ls, ps = li[order], coords[idx[order]]
            starts = np.flatnonzero(np.r_[True, ls[1:] != ls[:-1]])
            owner = ls[starts]
            pos = np.arange(len(ls))
            for t in range(1, 41):  # Badoiu-Clarkson: step towards the farthest point of the cell
                gap = np.linalg.norm(ps - c[ls], axis=1)
                top = np.repeat(np.maximum.reduceat(gap, starts), np.diff(np.r_[starts, len(ls)]))
                far = np.minimum.reduceat(np.where(gap == top, pos, len(ls)), starts)
                c[owner] += (ps[far] - c[owner]) / (t + 1)
        gap = np.linalg.norm(coords[idx] - c[li], axis=1)
        first = _first_per_label(li, gap)
        moved = points.copy()
        cells = li[first]
        if mesh_case:
            moved[cells] = idx[first]
            front = march(domain, moved, labels=True)
        else:
            moved[cells] = np.array(np.unravel_index(idx[first], labels.shape)).T
            front = march(domain, moved.astype(float), labels=True, **march_kwargs)
        points, labels = moved, front.labels
        radius = float(np.max(np.where(np.isfinite(front.distance), front.distance, -1.0)))
        if centre == "minimax" and radius < best[0]:
            best = (radius, (points, front))
    if front is None:
        return sampling
    if centre == "minimax":  # the best configuration met (the covering radius is not monotone)
        if best[1] is sampling:
            return sampling
        points, front = best[1]
    radius = float(np.max(np.where(np.isfinite(front.distance), front.distance, -1.0)))
    radii = np.append(sampling.radii[:-1], radius)
    return Sampling(points, np.asarray(front.distance), front.labels, radii, domain)


def _first_per_label(labels: np.ndarray, key: np.ndarray) -> np.ndarray:
    """Position of the smallest key of each label present."""
    order = np.lexsort((key, labels))
    return order[np.r_[True, labels[order][1:] != labels[order][:-1]]]


def _grid_shape(domain: object) -> tuple[int, ...]:
    shape = getattr(domain, "shape", None)
    if shape is None:
        shape = np.shape(domain)
    return tuple(int(s) for s in shape)


def geodesic_delaunay(sampling: Sampling) -> np.ndarray:
    """Triangles (k, 3) of sample indices whose Voronoi cells meet at a point.

    Mesh: the faces whose three vertices lie in three different cells are grouped into
    Voronoi vertices (edge-connected clusters of such faces); a cluster where three cells
    meet gives one triangle, in the orientation of its faces; one where more cells meet
    (the discrete cells often meet four at a time) gives a fan over those cells in their
    order around the cluster, so that a quad is split along one diagonal only. 2-D grid:
    from 2 x 2 blocks of pixels (two triangles per block), oriented with a positive
    determinant of the samples' (row, column) coordinates.
    """
    lab = sampling.labels
    if isinstance(sampling.domain, MeshMetric):
        return _mesh_delaunay(sampling)
    if lab.ndim != 2:
        raise ValueError(f"sampling: Delaunay triangles are computed on meshes and 2-D grids, got a {lab.ndim}-D grid")
    a, b, c, d = lab[:-1, :-1].ravel(), lab[:-1, 1:].ravel(), lab[1:, :-1].ravel(), lab[1:, 1:].ravel()
    t = np.concatenate([np.stack([a, c, b], 1), np.stack([b, c, d], 1)])
    t = t[_distinct(t)]
    if len(t) == 0:
        return np.empty((0, 3), dtype=np.int64)
    _, first = np.unique(np.sort(t, axis=1), axis=0, return_index=True)
    tri = t[np.sort(first)].astype(np.int64)
    p = sampling.points.astype(float)
    e1, e2 = p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]]
    flip = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] < 0
    tri[flip] = tri[flip][:, [0, 2, 1]]
    return tri


def _distinct(t: np.ndarray) -> np.ndarray:
    return (t >= 0).all(axis=1) & (t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 0] != t[:, 2])


def _mesh_delaunay(sampling: Sampling) -> np.ndarray:
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    mesh = sampling.domain.mesh
    t = sampling.labels[mesh.faces]
    triple = np.flatnonzero(_distinct(t))
    if len(triple) == 0:
        return np.empty((0, 3), dtype=np.int64)
    # clusters: triple faces that share a vertex (the cells around a discrete Voronoi
    # vertex often meet over a few faces around one mesh vertex)
    fv = mesh.faces[triple].ravel()
    owner = np.repeat(np.arange(len(triple)), 3)
    graph = coo_matrix((np.ones(len(fv)), (owner, fv)), shape=(len(triple), mesh.n_vertices)).tocsr()
    _, cluster = connected_components(graph @ graph.T, directed=False)
    out = []
    order = np.argsort(cluster, kind="stable")
    bounds = np.flatnonzero(np.r_[True, np.diff(cluster[order]) != 0, True])
    centre_of = mesh.vertices[mesh.faces].mean(axis=1)
    for lo, hi in pairwise(bounds):
        faces = triple[order[lo:hi]]
        cells = np.unique(t[faces])
        if len(cells) == 3:
            out.append(t[faces[0]])
            continue
        # several cells meet: order them around the cluster, in the faces' orientation
        centre = centre_of[faces].mean(axis=0)
        normal = mesh.face_normals[faces].sum(axis=0)
        normal /= np.linalg.norm(normal)
        vs = mesh.faces[faces].ravel()
        ls = t[faces].ravel()
        pos = np.stack([mesh.vertices[vs[ls == c]].mean(axis=0) for c in cells]) - centre
        e1 = pos[0] - (pos[0] @ normal) * normal
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(normal, e1)
        ring = cells[np.argsort(np.arctan2(pos @ e2, pos @ e1))]
        out.extend([ring[0], ring[i], ring[i + 1]] for i in range(1, len(ring) - 1))
    tri = np.asarray(out, dtype=np.int64)
    _, first = np.unique(np.sort(tri, axis=1), axis=0, return_index=True)
    return _manifold_repair(tri[np.sort(first)], len(sampling.points))


def _edge_counts(tri: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    key = np.minimum(e[:, 0], e[:, 1]) * n + np.maximum(e[:, 0], e[:, 1])
    _, inv, counts = np.unique(key, return_inverse=True, return_counts=True)
    return counts[inv].reshape(3, -1).T, key.reshape(3, -1).T


def _manifold_repair(tri: np.ndarray, n: int) -> np.ndarray:
    """Drop the few triangles that put an edge in more than two (spurious triple points on
    ragged discrete cell boundaries), then close the small holes left with fans."""
    for _ in range(len(tri)):
        per_tri, _ = _edge_counts(tri, n)
        excess = np.maximum(per_tri - 2, 0).sum(axis=1)
        if excess.max() == 0:
            break
        tri = np.delete(tri, int(np.argmax(excess)), axis=0)
    per_tri, _ = _edge_counts(tri, n)
    if (per_tri == 1).any():
        he = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
        border = he[np.concatenate([per_tri[:, 0], per_tri[:, 1], per_tri[:, 2]]) == 1]
        nxt = {}
        for a, b in border.tolist():
            nxt.setdefault(a, []).append(b)
        if all(len(v) == 1 for v in nxt.values()):  # simple loops: fill each (reversed: a hole)
            seen, fill = set(), []
            for start in list(nxt):
                if start in seen:
                    continue
                loop, v = [], start
                while v not in seen:
                    seen.add(v)
                    loop.append(v)
                    v = nxt[v][0]
                if len(loop) <= 6:
                    loop = loop[::-1]
                    fill.extend([loop[0], loop[i], loop[i + 1]] for i in range(1, len(loop) - 1))
            if fill:
                tri = np.vstack([tri, np.asarray(fill, dtype=np.int64)])
    return _orient(tri)


def _orient(tri: np.ndarray) -> np.ndarray:
    """Make neighbouring triangles agree on their orientation (breadth-first over edges);
    each connected piece keeps the orientation of the majority of its triangles."""
    tri = tri.copy()
    edges: dict[tuple[int, int], list[int]] = {}
    for i, (a, b, c) in enumerate(tri.tolist()):
        for p, q in ((a, b), (b, c), (c, a)):
            edges.setdefault((min(p, q), max(p, q)), []).append(i)
    done = np.zeros(len(tri), dtype=bool)
    flipped = np.zeros(len(tri), dtype=bool)
    for root in range(len(tri)):
        if done[root]:
            continue
        piece, queue = [root], [root]
        done[root] = True
        while queue:
            i = queue.pop()
            a, b, c = tri[i].tolist()
            for p, q in ((a, b), (b, c), (c, a)):
                for j in edges[(min(p, q), max(p, q))]:
                    if done[j]:
                        continue
                    x, y, z = tri[j].tolist()
                    if (p, q) in ((x, y), (y, z), (z, x)):  # same direction: flip j
                        tri[j] = tri[j][[0, 2, 1]]
                        flipped[j] = True
                    done[j] = True
                    piece.append(j)
                    queue.append(j)
        if flipped[piece].sum() * 2 > len(piece):
            tri[piece] = tri[piece][:, [0, 2, 1]]
    return tri


def geodesic_remesh(
    mesh: TriMesh | MeshMetric, n: int, *, start: object = None, relax: int = 3, min_cell: int = 30
) -> TriMesh:
    """Remesh a surface into ``n`` vertices: farthest points and their geodesic Delaunay faces.

    The vertices are ``n`` farthest-point samples (in the metric, when ``mesh`` is a
    :class:`MeshMetric`: a finer mesh where the cost is high), moved by ``relax``
    iterations of :func:`geodesic_lloyd`; the faces are the geodesic Delaunay triangles.
    Discrete Voronoi cells of a few vertices are ragged, and their dual is then not a
    manifold: a unit-metric mesh with fewer than ``min_cell`` vertices per sample is first
    subdivided (flat 1-to-4 splits, up to three times; the surface does not change).

    The result is checked as any :class:`TriMesh` (a manifold), for a consistent
    orientation and, on a closed surface, for no holes and the input's Euler
    characteristic. When a sampling fails these checks, two others are tried (without
    relaxation, and from another first sample); when all fail (too few samples for the
    surface's features: cells that are not discs, around thin handles) it raises a
    ``ValueError`` that says so.

    Examples
    --------
    >>> import geodesia
    >>> coarse = geodesia.geodesic_remesh(geodesia.TriMesh.icosphere(4), 100)
    >>> coarse.n_vertices, coarse.is_closed, coarse.euler_characteristic
    (100, True, 2)
    """
    if not isinstance(mesh, TriMesh | MeshMetric):
        raise TypeError(f"mesh: expected a TriMesh or a MeshMetric, got {type(mesh).__name__}")
    n = _count(n)
    if isinstance(mesh, TriMesh):
        levels = 0
        while mesh.n_vertices * 4**levels < min_cell * n and levels < 3:
            levels += 1
        mesh = mesh.subdivide(levels) if levels else mesh
    base = mesh.mesh if isinstance(mesh, MeshMetric) else mesh
    first = farthest_point_sampling(mesh, n, start=start)
    attempts = [(first, relax), (first, 0), (farthest_point_sampling(mesh, n, start=int(first.points[1])), relax)]
    problem = ""
    for s, iterations in attempts:
        if iterations:
            s = geodesic_lloyd(s, iterations)
        problem = _remesh_problem(base, s)
        if isinstance(problem, TriMesh):
            return problem
    raise ValueError(f"n: the geodesic Delaunay triangulation of {n} samples {problem}; use more samples")


def _remesh_problem(base: TriMesh, s: Sampling) -> TriMesh | str:
    """The remeshed surface, or what is wrong with it."""
    try:
        out = TriMesh(base.vertices[s.points], geodesic_delaunay(s))
    except ValueError as exc:
        return f"is not a valid manifold mesh ({exc})"
    if not out.is_oriented:
        return "is not consistently oriented"
    if base.is_closed and not out.is_closed:
        return "has holes (cells that are not discs)"
    if base.is_closed and len(np.unique(base.components[base.faces])) == 1 and out.euler_characteristic != base.euler_characteristic:
        return f"has Euler characteristic {out.euler_characteristic}, not the surface's {base.euler_characteristic}"
    return out


def _surface_samples(mesh: TriMesh, per_face: int) -> np.ndarray:
    """Points on every face: a barycentric lattice with ``per_face`` points per side."""
    k = max(int(per_face), 1)
    i, j = np.meshgrid(np.arange(k + 1), np.arange(k + 1), indexing="ij")
    keep = i + j <= k
    b = np.stack([i[keep], j[keep], k - i[keep] - j[keep]], axis=1) / k
    tri = mesh.vertices[mesh.faces]  # (m, 3, 3)
    return np.einsum("sb,mbd->msd", b, tri).reshape(-1, 3)


def _point_triangle_distance(p: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Distance from points p (k, 3) to triangles tri (k, 3, 3), exactly (Ericson's method)."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = np.einsum("ij,ij->i", ab, ap), np.einsum("ij,ij->i", ac, ap)
    bp = p - b
    d3, d4 = np.einsum("ij,ij->i", ab, bp), np.einsum("ij,ij->i", ac, bp)
    cp = p - c
    d5, d6 = np.einsum("ij,ij->i", ab, cp), np.einsum("ij,ij->i", ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(invalid="ignore", divide="ignore"):
        denom = va + vb + vc
        v, w = vb / denom, vc / denom
        q = a + ab * v[:, None] + ac * w[:, None]  # inside the face
        t_ab = d1 / (d1 - d3)
        t_ac = d2 / (d2 - d6)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
    out = q
    cases = [
        ((d1 <= 0) & (d2 <= 0), a),
        ((d3 >= 0) & (d4 <= d3), b),
        ((d6 >= 0) & (d5 <= d6), c),
        ((vc <= 0) & (d1 >= 0) & (d3 <= 0), a + ab * t_ab[:, None]),
        ((vb <= 0) & (d2 >= 0) & (d6 <= 0), a + ac * t_ac[:, None]),
        ((va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0), b + (c - b) * t_bc[:, None]),
    ]
    done = np.zeros(len(p), dtype=bool)
    for cond, point in cases:
        use = cond & ~done
        out = np.where(use[:, None], point, out)
        done |= use
    return np.linalg.norm(p - out, axis=1)


def _one_sided(points: np.ndarray, mesh: TriMesh, k: int = 8) -> np.ndarray:
    """Distance from points to the surface of mesh: exact distance to the faces around the
    k nearest face centroids (enough for meshes without thin features below that scale)."""
    from scipy.spatial import cKDTree

    tri = mesh.vertices[mesh.faces]
    tree = cKDTree(tri.mean(axis=1))
    k = min(k, mesh.n_faces)
    _, near = tree.query(points, k=k)
    near = near.reshape(len(points), k)
    best = np.full(len(points), np.inf)
    for j in range(k):
        best = np.minimum(best, _point_triangle_distance(points, tri[near[:, j]]))
    return best


def hausdorff_distance(a: TriMesh, b: TriMesh, *, per_face: int = 4) -> float:
    """Symmetric Hausdorff distance between two surfaces (sampled on a lattice per face).

    Each surface is sampled with ``per_face`` points per face side; each sample's exact
    distance to the other surface is taken to the faces around its nearest face centroids.

    Examples
    --------
    >>> import geodesia
    >>> s = geodesia.TriMesh.icosphere(3)
    >>> round(geodesia.hausdorff_distance(s, s), 12)
    0.0
    """
    for name, m in (("a", a), ("b", b)):
        if not isinstance(m, TriMesh):
            raise TypeError(f"{name}: expected a TriMesh, got {type(m).__name__}")
    pa, pb = _surface_samples(a, per_face), _surface_samples(b, per_face)
    return float(max(_one_sided(pa, b).max(), _one_sided(pb, a).max()))
