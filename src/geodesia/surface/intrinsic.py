"""The intrinsic Delaunay triangulation of a mesh, and its cotangent Laplacian.

Sharp and Crane's robust Laplacian ("A Laplacian for Nonmanifold Triangle Meshes",
2020; "Navigating Intrinsic Triangulations", 2019), after Bobenko and Springborn (2007):
the triangulation keeps the vertices and the metric of the surface (the edge lengths)
and only flips edges. An interior edge is flipped while the two angles facing it sum
above pi; the new edge's length is read on the two triangles unfolded into the plane.
The flips end in the intrinsic Delaunay triangulation, whose cotangent weights are
non-negative on every interior edge; its Laplacian does not depend on which diagonal
cocircular quads get, and it minimises the Dirichlet energy over all triangulations of
the surface with the same vertices (Rippa's theorem, intrinsically).

Only the lengths change, so the same formulas as the extrinsic Laplacian apply
(:func:`~geodesia.surface.operators.cotan_weights_from_lengths`). A boundary edge has
one triangle and cannot be flipped; as in robust-laplacian, a mesh with a boundary (or
not consistently oriented) is flipped as its *tufted cover*: each face and its reverse,
two sheets glued along the boundary, a closed surface whose every edge can flip; its
Laplacian and areas, halved, are the mesh's. Flips may make parallel edges, self-edges
and vertices of degree 1 or 2: intrinsic triangulations allow them.

The flip loop runs in Python on lists: about 20 microseconds per flip, 0.3 s for the
13,004 flips of camelhead's tufted cover (22,704 faces), 1 s for an 82k-face perturbed
sphere; robust-laplacian's C++ is 3 to 7 times faster (benchmarks/RESULTS_surface.md).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp

from ..mesh.trimesh import TriMesh
from .operators import (
    check_mesh,
    cotan_weights_from_lengths,
    triangle_areas_from_lengths,
    vertex_areas_from_lengths,
)

__all__ = ["IntrinsicTriangulation", "intrinsic_delaunay", "intrinsic_delaunay_laplacian"]

#: An edge is flipped while the sum of the cotangents facing it is below ``-TOLERANCE``
#: (cocircular quads, sum 0, are left alone).
TOLERANCE = 1e-12


@dataclass(frozen=True, eq=False)
class IntrinsicTriangulation:
    """A triangulation of a mesh's vertices with its own edge lengths (the same surface).

    Attributes
    ----------
    faces : ndarray of int64, shape (m, 3)
        Intrinsic triangles (the vertices of the mesh; as many faces as the mesh). Two
        edges may join the same two vertices.
    corner_lengths : ndarray of float64, shape (m, 3)
        Length of the edge opposite each corner (as :attr:`TriMesh.corner_lengths`).
    opposite : ndarray of int64, shape (m, 3)
        The corner ``3 g + j`` across the edge opposite each corner, ``-1`` on the
        boundary.
    n_vertices : int
    sheets : int
        1, or 2 for a tufted cover (the faces ``m..2m-1`` are then the reversed copies;
        the triangles cover the surface twice, and the matrices below are halved).
    n_flips : int
        Edge flips made.
    delaunay : bool
        Every interior edge satisfies the Delaunay condition (to :data:`TOLERANCE`).
    """

    faces: np.ndarray
    corner_lengths: np.ndarray
    opposite: np.ndarray
    n_vertices: int
    sheets: int
    n_flips: int
    delaunay: bool

    def __repr__(self) -> str:
        return (f"IntrinsicTriangulation(n_vertices={self.n_vertices}, n_faces={len(self.faces)}, "
                f"sheets={self.sheets}, n_flips={self.n_flips}, delaunay={self.delaunay})")  # fmt: skip

    @property
    def n_faces(self) -> int:
        """Number of triangles."""
        return len(self.faces)

    @property
    def edge_corners(self) -> np.ndarray:
        """One corner per edge (the edge opposite it): interior edges once, boundary edges too."""
        corners = np.arange(3 * len(self.faces))
        opp = self.opposite.reshape(-1)
        return corners[(opp < 0) | (corners < opp)]

    @property
    def edges(self) -> np.ndarray:
        """The edges' end points (e, 2), in the order of :attr:`edge_corners`."""
        c = self.edge_corners
        f, k = c // 3, c % 3
        return np.stack([self.faces[f, (k + 1) % 3], self.faces[f, (k + 2) % 3]], axis=1)

    @property
    def edge_lengths(self) -> np.ndarray:
        """The edges' intrinsic lengths (e,), in the order of :attr:`edge_corners`."""
        return self.corner_lengths.reshape(-1)[self.edge_corners]

    @property
    def face_areas(self) -> np.ndarray:
        """Area of each intrinsic triangle (they sum to ``sheets`` times the mesh's area)."""
        return triangle_areas_from_lengths(self.corner_lengths)

    def adjacency_weights(self) -> sp.csr_matrix:
        """Cotangent weights of the intrinsic triangulation, over the sheets (non-negative
        when :attr:`delaunay`, on a boundary too when ``sheets == 2``)."""
        return cotan_weights_from_lengths(self.faces, self.corner_lengths, self.n_vertices) / self.sheets

    def laplacian(self) -> sp.csr_matrix:
        """The cotangent Laplacian ``L = D - W`` (positive semi-definite)."""
        W = self.adjacency_weights()
        return (sp.diags(np.asarray(W.sum(axis=1)).ravel()) - W).tocsr()

    def vertex_areas(self, kind: Literal["barycentric", "mixed"] = "mixed") -> np.ndarray:
        """Vertex areas of the intrinsic triangles (see :func:`~geodesia.surface.operators.vertex_areas`)."""
        return vertex_areas_from_lengths(self.faces, self.corner_lengths, self.n_vertices, kind) / self.sheets

    def mass_matrix(self, kind: Literal["barycentric", "mixed"] = "mixed") -> sp.csr_matrix:
        """The diagonal mass matrix of :meth:`vertex_areas`."""
        return sp.diags(self.vertex_areas(kind), format="csr")


def _edge_pairs(faces: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The corners facing each edge: ``single`` (boundary edges), ``first``/``second``
    (interior edges) and whether the two faces run the interior edge the same way."""
    tail = faces[:, [1, 2, 0]].reshape(-1)
    head = faces[:, [2, 0, 1]].reshape(-1)
    key = np.minimum(tail, head) * np.int64(n) + np.maximum(tail, head)
    order = np.argsort(key, kind="stable")
    k = key[order]
    starts = np.flatnonzero(np.r_[True, k[1:] != k[:-1]])
    size = np.diff(np.r_[starts, len(k)])
    single = order[starts[size == 1]]
    first, second = order[starts[size == 2]], order[starts[size == 2] + 1]
    return single, first, second, tail[first] == tail[second]


def _corner_tables(faces: np.ndarray, n: int, tufted: bool) -> tuple[np.ndarray, np.ndarray]:
    """Faces and opposite corners of the mesh (one sheet) or of its tufted cover (two sheets:
    each face and its reverse, glued along the boundary)."""
    single, first, second, same = _edge_pairs(faces, n)
    if not tufted:
        opposite = np.full(faces.size, -1, dtype=np.int64)
        opposite[first], opposite[second] = second, first
        return faces, opposite
    m3 = faces.size
    back = 3 * (np.arange(m3) // 3) + np.array([0, 2, 1])[np.arange(m3) % 3] + m3  # corner k -> its reverse's
    opposite = np.empty(2 * m3, dtype=np.int64)
    opposite[single], opposite[back[single]] = back[single], single
    b1 = np.where(same, back[second], second)  # front meets front where the faces agree, else back
    opposite[first], opposite[b1] = b1, first
    b2 = np.where(same, second, back[second])
    opposite[back[first]], opposite[b2] = b2, back[first]
    return np.vstack([faces, faces[:, [0, 2, 1]]]), opposite


def _cot(opp: float, b: float, c: float) -> float:
    """cot of the angle facing side ``opp`` in the triangle of sides opp, b, c."""
    x, y, z = sorted((opp, b, c), reverse=True)
    q = (x + (y + z)) * (z - (x - y)) * (z + (x - y)) * (x + (y - z))
    return (b * b + c * c - opp * opp) / math.sqrt(q) if q > 0 else -math.inf  # 4 area = sqrt(q)


def _flipped_length(lab: float, lbc: float, lca: float, lad: float, ldb: float) -> float:
    """|cd| in the quad a d b c unfolded in the plane: a = (0, 0), b = (lab, 0), c above, d below."""
    xc = (lab * lab + lca * lca - lbc * lbc) / (2 * lab)
    xd = (lab * lab + lad * lad - ldb * ldb) / (2 * lab)
    yc = math.sqrt(max(lca * lca - xc * xc, 0.0))
    yd = -math.sqrt(max(lad * lad - xd * xd, 0.0))
    return math.hypot(xc - xd, yc - yd)


def _flip_if_needed(c0: int, F: list[int], Lc: list[float], O: list[int]) -> tuple[int, ...]:
    """Flip the edge opposite corner c0 when it is not Delaunay (the lists change in place);
    the corners facing the four edges around the flipped one, or () when not flipped.

    Face f = (c, a, b) with c at c0, face g = (d, b, a) with d at the opposite corner:
    they become (c, d, b) and (d, c, a).
    """
    o = O[c0]
    if o < 0:
        return ()
    f, k = divmod(c0, 3)
    g, j = divmod(o, 3)
    f1, f2, g1, g2 = 3 * f + (k + 1) % 3, 3 * f + (k + 2) % 3, 3 * g + (j + 1) % 3, 3 * g + (j + 2) % 3
    lab, lbc, lca, lad, ldb = Lc[c0], Lc[f1], Lc[f2], Lc[g1], Lc[g2]
    if _cot(lab, lbc, lca) + _cot(lab, lad, ldb) >= -TOLERANCE:
        return ()
    if f == g:
        return ()  # an end point of degree 1: not flippable
    moved = {f1: f1, f2: o, g1: g1, g2: c0}  # where the four outer edges go
    o_bc, o_ca, o_ad, o_db = (moved.get(x, x) for x in (O[f1], O[f2], O[g1], O[g2]))
    c, b, d, a = F[c0], F[f2], F[o], F[g2]
    lcd = _flipped_length(lab, lbc, lca, lad, ldb)
    F[c0], F[f1], F[f2] = c, d, b
    F[o], F[g1], F[g2] = d, c, a
    Lc[c0], Lc[f1], Lc[f2] = ldb, lbc, lcd
    Lc[o], Lc[g1], Lc[g2] = lca, lad, lcd
    for corner, across in ((c0, o_db), (f1, o_bc), (o, o_ca), (g1, o_ad)):
        O[corner] = across
        if across >= 0:
            O[across] = corner
    O[f2], O[g2] = g2, f2
    return c0, f1, o, g1


def _non_delaunay(lengths: np.ndarray, opposite: np.ndarray) -> np.ndarray:
    """Corners whose opposite interior edge has a cotangent sum below ``-TOLERANCE`` (one per edge)."""
    c = np.asarray(lengths)
    sq = c * c
    cot = (sq[:, [1, 2, 0]] + sq[:, [2, 0, 1]] - sq) / (4 * triangle_areas_from_lengths(c)[:, None])
    cot = cot.reshape(-1)
    opp = opposite.reshape(-1)
    corners = np.arange(len(opp))
    inner = (opp >= 0) & (corners < opp)
    s = np.full(len(opp), np.inf)
    s[inner] = cot[inner] + cot[opp[inner]]
    return np.flatnonzero(s < -TOLERANCE)


def intrinsic_delaunay(mesh: TriMesh, *, tufted: bool | None = None, max_flips: int | None = None) -> IntrinsicTriangulation:
    """Flip a mesh's edges, on lengths only, into its intrinsic Delaunay triangulation.

    Parameters
    ----------
    mesh : TriMesh
        Any manifold mesh (with or without boundary, oriented or not).
    tufted : bool, optional
        Flip the tufted cover (two sheets glued along the boundary) rather than the mesh:
        by default, when the mesh has a boundary or is not consistently oriented. With
        ``tufted=False`` the boundary edges keep their (possibly negative) weights.
    max_flips : int, optional
        Stop after this many flips (default: 100 per edge, never reached in practice);
        :attr:`IntrinsicTriangulation.delaunay` then tells whether it finished.

    Returns
    -------
    IntrinsicTriangulation

    Raises
    ------
    ValueError
        ``tufted=False`` on a mesh that is not consistently oriented.

    Examples
    --------
    Two triangles whose shared edge faces two 120-degree angles: one flip (in each sheet
    of the tufted cover, the kite having a boundary).

    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> kite = TriMesh([[-1, 0, 0], [1, 0, 0], [0, 0.577, 0], [0, -0.577, 0]], [[0, 1, 2], [1, 0, 3]])
    >>> intrinsic_delaunay(kite, tufted=False)
    IntrinsicTriangulation(n_vertices=4, n_faces=2, sheets=1, n_flips=1, delaunay=True)
    >>> tri = intrinsic_delaunay(kite)
    >>> tri
    IntrinsicTriangulation(n_vertices=4, n_faces=4, sheets=2, n_flips=2, delaunay=True)
    >>> round(float(tri.edge_lengths.max()), 3)  # the new diagonal joins (0, 0.577) and (0, -0.577)
    1.155
    >>> bool(tri.adjacency_weights().min() >= 0)
    True
    """
    check_mesh(mesh)
    if max_flips is None:
        max_flips = 100 * len(mesh.edges)
    elif isinstance(max_flips, bool) or not isinstance(max_flips, int | np.integer) or max_flips < 0:
        raise ValueError(f"max_flips: expected an integer >= 0, got {max_flips!r}")
    if tufted is None:
        tufted = not (mesh.is_closed and mesh.is_oriented)
    elif not isinstance(tufted, bool | np.bool_):
        raise TypeError(f"tufted: expected a bool or None, got {type(tufted).__name__}")
    elif not tufted and not mesh.is_oriented:
        raise ValueError("tufted: False needs a consistently oriented mesh (leave it None to flip the tufted cover)")
    faces, opposite = _corner_tables(np.asarray(mesh.faces, dtype=np.int64), mesh.n_vertices, bool(tufted))
    cl = mesh.corner_lengths
    lengths = np.vstack([cl, cl[:, [0, 2, 1]]]) if tufted else cl
    queue = deque(_non_delaunay(lengths, opposite).tolist())
    F, Lc, O = faces.reshape(-1).tolist(), lengths.reshape(-1).tolist(), opposite.tolist()
    flips = 0
    while queue and flips < max_flips:
        around = _flip_if_needed(queue.popleft(), F, Lc, O)
        if around:
            flips += 1
            queue.extend(around)
    out_lengths = np.asarray(Lc, dtype=np.float64).reshape(-1, 3)
    out_opposite = np.asarray(O, dtype=np.int64).reshape(-1, 3)
    done = len(_non_delaunay(out_lengths, out_opposite)) == 0
    return IntrinsicTriangulation(np.asarray(F, dtype=np.int64).reshape(-1, 3), out_lengths, out_opposite,
                                  mesh.n_vertices, 2 if tufted else 1, flips, done)  # fmt: skip


def intrinsic_delaunay_laplacian(
    mesh: TriMesh, *, mass: Literal["barycentric", "mixed"] = "mixed"
) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """The cotangent Laplacian and mass matrix of the intrinsic Delaunay triangulation.

    A drop-in for :func:`~geodesia.surface.operators.laplacian` and
    :func:`~geodesia.surface.operators.mass_matrix` whose weights are non-negative on
    every interior edge, whatever the mesh's angles (obtuse faces, slivers): a maximum
    principle holds, and heat flow and harmonic maps behave. The same surface, so the
    same convergence as the mesh's own cotangent Laplacian where that one is fine.

    Parameters
    ----------
    mesh : TriMesh
    mass : {"barycentric", "mixed"}
        Vertex areas of the intrinsic triangles (robust-laplacian uses
        ``"barycentric"``).

    Returns
    -------
    L : scipy.sparse.csr_matrix, shape (n, n)
        ``D - W``, positive semi-definite.
    M : scipy.sparse.csr_matrix, shape (n, n)
        Diagonal; sums to the mesh's area.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> from geodesia.surface.operators import laplacian
    >>> rng = np.random.default_rng(0)
    >>> sphere = TriMesh.icosphere(3)
    >>> v = sphere.vertices + 0.02 * rng.normal(size=sphere.vertices.shape)
    >>> bumpy = TriMesh(v / np.linalg.norm(v, axis=1, keepdims=True), sphere.faces)
    >>> L, M = intrinsic_delaunay_laplacian(bumpy)
    >>> off = lambda A: A[~np.eye(A.shape[0], dtype=bool)]
    >>> bool(off(laplacian(bumpy).toarray()).max() > 0), bool(off(L.toarray()).max() <= 0)
    (True, True)
    >>> bool(abs(M.sum() - bumpy.face_areas.sum()) < 1e-12)
    True
    """
    tri = intrinsic_delaunay(mesh)
    return tri.laplacian(), tri.mass_matrix(mass)
