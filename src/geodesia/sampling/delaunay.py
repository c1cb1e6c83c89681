"""Geodesic Delaunay triangles: the duals of geodesic Voronoi cells that meet, on meshes
and 2-D grids, repaired into a consistently oriented manifold."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..mesh.metric import MeshMetric
from .sampling import Sampling

__all__ = ["geodesic_delaunay"]


def geodesic_delaunay(sampling: Sampling) -> np.ndarray:
    """Triangles (k, 3) of sample indices whose Voronoi cells meet at a point.

    Mesh: the faces whose three vertices lie in three different cells are grouped into
    Voronoi vertices (edge-connected clusters of such faces); a cluster where three cells
    meet gives one triangle, in the orientation of its faces; one where more cells meet
    (the discrete cells often meet four at a time) gives a fan over those cells in their
    order around the cluster, so that a quad is split along one diagonal only. 2-D grid:
    from 2 x 2 blocks of pixels (two triangles per block), oriented with a positive
    determinant of the samples' (row, column) coordinates.

    Parameters
    ----------
    sampling : Sampling
        Samples on a :class:`~geodesia.TriMesh` (or its metric) or a 2-D grid, with their
        Voronoi labels, as :func:`~geodesia.farthest_point_sampling` returns them.

    Returns
    -------
    ndarray of int, shape (k, 3)
        Indices into ``sampling.points``.

    Raises
    ------
    ValueError
        A grid sampling that is not 2-D.

    Examples
    --------
    >>> import geodesia as geo
    >>> samples = geo.farthest_point_sampling(geo.TriMesh.icosphere(3), 12)
    >>> triangles = geo.geodesic_delaunay(samples)
    >>> triangles.shape, bool(triangles.max() < 12)
    ((20, 3), True)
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
