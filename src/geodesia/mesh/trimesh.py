"""Triangle meshes: :class:`TriMesh`, checked once, with the geometry the solvers need.

A mesh is ``vertices`` (n, 3) float64 and ``faces`` (m, 3) integer indices, as in
potpourri3d and libigl. A :class:`TriMesh` is checked when it is made: indices in range,
no degenerate face (a repeated index or zero area), no duplicate face, every edge in at
most two faces and every vertex's faces forming one fan (a manifold, possibly with
boundary). ``repair=True`` drops degenerate and duplicate faces instead of raising;
non-manifold meshes always raise, with the count and the first offending edge or vertex.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from .. import _core
from .._validate import as_spacing, first_index

__all__ = ["TriMesh"]


def _as_vertices(vertices: object) -> np.ndarray:
    try:
        v = np.asarray(vertices)
    except (TypeError, ValueError) as exc:  # ragged lists and the like
        raise TypeError(f"vertices: cannot be converted to an array ({exc})") from None
    if v.dtype == object or v.dtype == bool or not (np.issubdtype(v.dtype, np.floating) or np.issubdtype(v.dtype, np.integer)):
        raise TypeError(f"vertices: expected a real numeric array, got dtype {v.dtype}")
    if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] < 3:
        raise ValueError(f"vertices: expected shape (n, 3) with n >= 3, got {v.shape}")
    v = np.ascontiguousarray(v, dtype=np.float64)
    bad = ~np.isfinite(v).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"vertices: {int(bad.sum())} vertex(es) are not finite, the first is vertices[{i}] = {v[i].tolist()}")
    _check_scale(v)
    return v


#: The coordinates' range in which the products of lengths that the checks and solvers form
#: (areas squared: 4th powers; the mesh march: up to 6th powers, wrong from about 1e51
#: and 1e-45 on) stay normal float64 numbers: |x| <= 1e40, and a mesh at least 1e-40 across.
COORDINATE_RANGE = (1e-40, 1e40)


def _check_scale(v: np.ndarray) -> None:
    """Refuse coordinates whose lengths' 4th powers overflow or underflow, naming a vertex."""
    lo, hi = COORDINATE_RANGE
    big = np.abs(v).max(axis=1)
    if big.max() > hi:
        i = int(np.argmax(big))
        raise ValueError(f"vertices: coordinates up to {big[i]:.3g} in magnitude (vertices[{i}] = {v[i].tolist()}), beyond "
                         f"{hi:g}, where products of lengths overflow: rescale the mesh (divide the vertices by a unit of its size)")  # fmt: skip
    extent = float(np.max(v.max(axis=0) - v.min(axis=0)))
    if extent < lo:
        raise ValueError(f"vertices: the mesh is {extent:.3g} across (vertices[0] = {v[0].tolist()}), below {lo:g}, where "
                         "products of lengths underflow: rescale the mesh (multiply the vertices by a unit of its size)")  # fmt: skip


def _as_faces(faces: object, n: int) -> np.ndarray:
    try:
        f = np.asarray(faces)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"faces: cannot be converted to an array ({exc})") from None
    if f.dtype == bool or not np.issubdtype(f.dtype, np.integer):
        raise TypeError(f"faces: expected an integer array of vertex indices, got dtype {f.dtype}")
    if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] < 1:
        raise ValueError(f"faces: expected shape (m, 3) with m >= 1 (triangles), got {f.shape}")
    f = f.astype(np.int64)
    bad = ((f < 0) | (f >= n)).any(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"faces: {int(bad.sum())} face(s) index vertices out of range [0, {n}), the first is faces[{i}] = {f[i].tolist()}"
        )
    if n >= 2**31 - 1 or len(f) >= 2**29:
        raise ValueError(f"faces: meshes up to 2**31 - 2 vertices and 2**29 faces are supported, got {n} and {len(f)}")
    return f


class TriMesh:
    """A manifold triangle mesh (with or without boundary).

    Parameters
    ----------
    vertices : array_like, shape (n, 3)
        Vertex positions (physical units), finite, within :data:`COORDINATE_RANGE` (at most
        1e40 in magnitude, at least 1e-40 across: rescale others).
    faces : array_like of int, shape (m, 3)
        Vertex indices of each triangle. The orientation is kept as given (it matters
        for normals and for :meth:`to_pyvista`, not for distances).
    repair : bool
        Drop degenerate faces (a repeated index, or an area below ``1e-14`` times the
        squared bounding-box diagonal) and duplicate faces instead of raising. The
        dropped faces are listed in :attr:`dropped_faces`. Non-manifold edges and
        vertices are not repaired: they always raise.

    Raises
    ------
    TypeError
        Non-numeric vertices, non-integer faces.
    ValueError
        Bad shapes, NaN or infinite vertices, indices out of range, degenerate or
        duplicate faces (without ``repair``), non-manifold edges or vertices. The message
        gives the count and the first offender.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> square = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> square.n_vertices, square.n_faces, float(square.face_areas.sum())
    (4, 2, 1.0)
    >>> [loop.tolist() for loop in square.boundary_loops]
    [[0, 1, 2, 3]]
    >>> TriMesh([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]])
    Traceback (most recent call last):
    ...
    ValueError: faces: 1 degenerate face(s) (zero area or a repeated vertex), the first is faces[0] = [0, 1, 2]; pass repair=True to drop them
    """

    def __init__(self, vertices: object, faces: object, *, repair: bool = False) -> None:
        v = _as_vertices(vertices)
        f = _as_faces(faces, len(v))
        dropped = np.zeros(len(f), dtype=bool)
        u = v / float(np.max(v.max(axis=0) - v.min(axis=0)))  # unit size: the test below neither overflows nor underflows
        diag2 = float(np.sum((u.max(axis=0) - u.min(axis=0)) ** 2))
        cross = np.cross(u[f[:, 1]] - u[f[:, 0]], u[f[:, 2]] - u[f[:, 0]])
        area2 = np.einsum("ij,ij->i", cross, cross)
        degenerate = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2]) | (area2 <= (1e-14 * diag2) ** 2 * 4)
        if degenerate.any():
            if not repair:
                i = first_index(degenerate)
                raise ValueError(
                    f"faces: {int(degenerate.sum())} degenerate face(s) (zero area or a repeated vertex), "
                    f"the first is faces[{i}] = {f[i].tolist()}; pass repair=True to drop them"
                )
            dropped |= degenerate
        if dropped.all():
            raise ValueError("faces: no valid face left after dropping degenerate faces")
        f = f[~dropped]
        kept = np.flatnonzero(~dropped)
        topology = _core.mesh_topology(np.ascontiguousarray(f, dtype=np.int32), len(v))
        report = topology.check()
        dup = report["duplicate"].astype(bool)
        if dup.any():
            if not repair:
                i = int(kept[first_index(dup)])
                raise ValueError(
                    f"faces: {int(dup.sum())} duplicate face(s), the first is faces[{i}] = {f[first_index(dup)].tolist()}; "
                    "pass repair=True to drop them"
                )
            dropped[kept[dup]] = True
            f = f[~dup]
            kept = kept[~dup]
            topology = _core.mesh_topology(np.ascontiguousarray(f, dtype=np.int32), len(v))
            report = topology.check()
        if report["bad_edges"]:
            fi = report["bad_edge_face"]
            raise ValueError(
                f"faces: {report['bad_edges']} non-manifold edge(s) (in more than two faces), the first is edge "
                f"{list(report['bad_edge'])} of faces[{int(kept[fi])}] = {f[fi].tolist()}; "
                "geodesia needs a manifold mesh (split such edges first)"
            )
        if report["bad_vertices"]:
            raise ValueError(
                f"faces: {report['bad_vertices']} non-manifold vertex(es) (faces meeting at the vertex only, in "
                f"{report['fans']} separate fans), the first is vertex {report['bad_vertex']}; geodesia needs a manifold mesh"
            )
        self._vertices = v
        self._faces = np.ascontiguousarray(f)
        self._vertices.setflags(write=False)
        self._faces.setflags(write=False)
        self.dropped_faces: np.ndarray = np.flatnonzero(dropped)
        self._topology = topology

    # ---- data -------------------------------------------------------------------------
    @property
    def vertices(self) -> np.ndarray:
        """Vertex positions (n, 3), float64, read-only."""
        return self._vertices

    @property
    def faces(self) -> np.ndarray:
        """Triangles (m, 3), int64 vertex indices, read-only."""
        return self._faces

    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return len(self._vertices)

    @property
    def n_faces(self) -> int:
        """Number of faces."""
        return len(self._faces)

    def __repr__(self) -> str:
        return f"TriMesh(n_vertices={self.n_vertices}, n_faces={self.n_faces})"

    @property
    def topology(self) -> object:
        """The core's corner and edge adjacency (``_core.MeshTopology``)."""
        return self._topology

    @cached_property
    def unit_geometry(self) -> object:
        """The solver's geometry of the unit metric (edge lengths, obtuse-corner splits),
        built once and shared by every unit :class:`~geodesia.MeshMetric` of this mesh."""
        return _core.mesh_geometry(self._topology, np.ascontiguousarray(self.corner_lengths), True)

    @cached_property
    def vertex_corners(self) -> tuple[np.ndarray, np.ndarray]:
        """The corners around each vertex: ``(start, corners)``, the corners (3 f + k) of
        vertex v being ``corners[start[v]:start[v + 1]]``."""
        corners = np.argsort(self._faces.reshape(-1), kind="stable")
        start = np.searchsorted(self._faces.reshape(-1)[corners], np.arange(self.n_vertices + 1))
        return start, corners

    @cached_property
    def _half_edges(self) -> np.ndarray:
        """(3m, 2): the edge opposite corner k of face f, row 3 f + k, in face order."""
        f = self._faces
        return np.stack([f[:, [1, 2, 0]].reshape(-1), f[:, [2, 0, 1]].reshape(-1)], axis=1)

    @cached_property
    def corner_lengths(self) -> np.ndarray:
        """Euclidean length of the edge opposite each corner, shape (m, 3)."""
        v, f = self._vertices, self._faces
        e = v[f[:, [2, 0, 1]]] - v[f[:, [1, 2, 0]]]
        return np.sqrt(np.einsum("fkd,fkd->fk", e, e))

    @cached_property
    def _edge_keys(self) -> np.ndarray:
        """Per half-edge (3m,): the key min * n + max of its edge."""
        he = self._half_edges
        return np.minimum(he[:, 0], he[:, 1]) * np.int64(self.n_vertices) + np.maximum(he[:, 0], he[:, 1])

    @cached_property
    def edges(self) -> np.ndarray:
        """Unique edges (e, 2), sorted vertex pairs."""
        keys = np.unique(self._edge_keys)
        n = np.int64(self.n_vertices)
        return np.stack([keys // n, keys % n], axis=1)

    @property
    def edge_lengths(self) -> np.ndarray:
        """Length of each edge of :attr:`edges`."""
        e = self.edges
        return np.linalg.norm(self._vertices[e[:, 1]] - self._vertices[e[:, 0]], axis=1)

    @cached_property
    def face_normals(self) -> np.ndarray:
        """Unit normals (m, 3), oriented by the face order (right-hand rule)."""
        v, f = self._vertices, self._faces
        n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    @cached_property
    def face_areas(self) -> np.ndarray:
        """Area of each face."""
        v, f = self._vertices, self._faces
        return 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)

    @cached_property
    def angles(self) -> np.ndarray:
        """Corner angles (m, 3) in radians; row f sums to pi."""
        L = self.corner_lengths
        la, lb, lc = L[:, [1, 2, 0]], L[:, [2, 0, 1]], L  # sides next to each corner, and opposite
        cos = np.clip((la**2 + lb**2 - lc**2) / (2 * la * lb), -1.0, 1.0)
        return np.arccos(cos)

    @cached_property
    def vertex_normals(self) -> np.ndarray:
        """Area-weighted vertex normals (n, 3), unit length (zero for unreferenced vertices)."""
        n = np.zeros_like(self._vertices)
        w = self.face_normals * self.face_areas[:, None]
        for k in range(3):
            np.add.at(n, self._faces[:, k], w)
        norm = np.linalg.norm(n, axis=1, keepdims=True)
        return np.divide(n, norm, out=np.zeros_like(n), where=norm > 0)

    @cached_property
    def boundary_loops(self) -> list[np.ndarray]:
        """Boundary loops, each an array of vertex indices in the faces' order."""
        he = self._half_edges
        _, inv, counts = np.unique(self._edge_keys, return_inverse=True, return_counts=True)
        border = he[counts[inv] == 1]
        nxt: dict[int, list[int]] = {}
        for a, b in border.tolist():  # the face order first, then the other way
            nxt.setdefault(a, []).insert(0, b)
            nxt.setdefault(b, []).append(a)
        loops, seen = [], set()
        for start in sorted(nxt):
            if start in seen:
                continue
            loop, prev, v = [], -1, start
            while v not in seen:
                seen.add(v)
                loop.append(v)
                step = [w for w in nxt[v] if w != prev and w not in seen]
                prev, v = v, (step[0] if step else start)
            loops.append(np.asarray(loop, dtype=np.int64))
        return loops

    @cached_property
    def is_oriented(self) -> bool:
        """True when neighbouring faces agree on the orientation (each edge is traversed once
        in each direction by its two faces)."""
        he = self._half_edges
        directed = he[:, 0] * np.int64(self.n_vertices) + he[:, 1]
        return len(np.unique(directed)) == len(directed)

    @property
    def is_closed(self) -> bool:
        """True when the mesh has no boundary."""
        return not self.boundary_loops

    @cached_property
    def components(self) -> np.ndarray:
        """Connected component of each vertex (via edges); unreferenced vertices get their own."""
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components

        e = self.edges
        g = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(self.n_vertices,) * 2)
        return connected_components(g, directed=False)[1]

    @property
    def euler_characteristic(self) -> int:
        """V - E + F over the referenced vertices."""
        return len(np.unique(self._faces)) - len(self.edges) + self.n_faces

    @property
    def signed_volume(self) -> float:
        """Volume enclosed (positive for a closed mesh with outward normals)."""
        v, f = self._vertices, self._faces
        return float(np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6)

    # ---- conversions --------------------------------------------------------------------
    @classmethod
    def from_pyvista(cls, polydata: object, *, repair: bool = False) -> TriMesh:
        """From a ``pyvista.PolyData`` (polygons are triangulated)."""
        import pyvista as pv

        if not isinstance(polydata, pv.PolyData):
            raise TypeError(f"polydata: expected a pyvista.PolyData, got {type(polydata).__name__}")
        tri = polydata if polydata.is_all_triangles else polydata.triangulate()
        faces = np.asarray(tri.faces).reshape(-1, 4)
        if faces.size and not (faces[:, 0] == 3).all():
            raise ValueError("polydata: could not triangulate every cell")
        return cls(np.asarray(tri.points, dtype=np.float64), faces[:, 1:], repair=repair)

    def to_pyvista(self) -> object:
        """As a ``pyvista.PolyData``."""
        import pyvista as pv

        cells = np.hstack([np.full((self.n_faces, 1), 3, dtype=np.int64), self._faces]).reshape(-1)
        return pv.PolyData(self._vertices.copy(), cells)

    @classmethod
    def from_marching_cubes(
        cls, verts: object, faces: object, normals: object = None, *, spacing: object = None, repair: bool = True
    ) -> TriMesh:
        """From the output of ``skimage.measure.marching_cubes``.

        The faces are oriented so that their normals point outwards: along the
        ``normals`` given (marching cubes' gradient normals point out of the object),
        else so that a closed surface has a positive volume.

        Parameters
        ----------
        verts, faces, normals
            As returned by ``marching_cubes`` (numpy axis order, like the volume).
        spacing : float or sequence of 3 floats, optional
            Voxel spacing to apply, when ``marching_cubes`` ran without it (the vertices
            are then in index units).
        repair : bool
            Drop the degenerate faces marching cubes makes where the surface passes
            through a voxel corner (default True).
        """
        v = _as_vertices(verts)
        if spacing is not None:
            v = v * np.asarray(as_spacing(spacing, 3))
        mesh = cls(v, faces, repair=repair)
        f = mesh.faces
        if normals is not None:
            nrm = _as_vertices(normals) if np.ndim(normals) == 2 else None
            if nrm is None or nrm.shape != (len(v), 3):
                raise ValueError(f"normals: expected shape ({len(v)}, 3), got {np.shape(normals)}")
            vote = np.einsum("ij,ij->i", mesh.face_normals, nrm[f].sum(axis=1))
            flip = vote.sum() < 0
        else:
            flip = mesh.is_closed and mesh.signed_volume < 0
        if flip:
            mesh = cls(v, f[:, [0, 2, 1]])
        return mesh

    @classmethod
    def from_volume(cls, volume: object, level: float | None = None, *, spacing: object = None) -> TriMesh:
        """Iso-surface of a 3-D array by marching cubes (scikit-image), outward normals.

        ``volume`` may be boolean (a mask, surface at 0.5). Vertices are in physical
        units, numpy axis order (z, y, x). Needs scikit-image (``pip install scikit-image``,
        or the ``mesh`` extra: ``pip install "geodesia[mesh]"``); without it, ImportError.
        """
        try:
            from skimage.measure import marching_cubes
        except ImportError:
            raise ImportError(
                'TriMesh.from_volume needs scikit-image: pip install scikit-image (or pip install "geodesia[mesh]")'
            ) from None

        vol = np.asarray(volume)
        if vol.ndim != 3:
            raise ValueError(f"volume: expected a 3-D array, got {vol.ndim} dimensions")
        if vol.dtype == bool:
            vol = vol.astype(np.float32)
            level = 0.5 if level is None else level
        sp = as_spacing(spacing, 3)
        verts, faces, normals, _ = marching_cubes(vol, level=level, spacing=sp)
        return cls.from_marching_cubes(verts, faces, normals)

    def subdivide(self, levels: int = 1) -> TriMesh:
        """Split every face into four at its edge midpoints (flat: the surface is unchanged).

        The first ``n_vertices`` vertices stay where they were, with their indices.
        """
        if isinstance(levels, bool) or not isinstance(levels, int | np.integer) or levels < 0:
            raise ValueError(f"levels: expected an integer >= 0, got {levels!r}")
        if levels > 15 or self.n_faces * 4 ** int(levels) > 2**31 - 1:  # the topology's int32 indices
            raise ValueError(f"levels: {levels} levels would make {self.n_faces} x 4**{levels} faces, more than 2**31 - 1")
        v, f = self._vertices, self._faces
        for _ in range(int(levels)):
            v, f = _split_faces(v, f)
        return TriMesh(v, f)

    @classmethod
    def icosphere(cls, subdivisions: int = 3, radius: float = 1.0) -> TriMesh:
        """Icosahedron subdivided ``subdivisions`` times, projected on a sphere.

        It has ``10 * 4**subdivisions + 2`` vertices (40,962 at 6, 163,842 at 7).

        Examples
        --------
        >>> from geodesia import TriMesh
        >>> TriMesh.icosphere(2).n_vertices
        162
        """
        if isinstance(subdivisions, bool) or not isinstance(subdivisions, int | np.integer) or not 0 <= subdivisions <= 9:
            raise ValueError(f"subdivisions: expected an integer in [0, 9], got {subdivisions!r}")
        t = (1 + 5**0.5) / 2
        v = np.array(
            [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
             [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], dtype=np.float64
        )
        f = np.array(
            [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
             [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
             [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]], dtype=np.int64
        )
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        for _ in range(int(subdivisions)):
            v, f = _split_faces(v, f)
            v /= np.linalg.norm(v, axis=1, keepdims=True)
        return cls(v * float(radius), f)


def _split_faces(v: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One 1-to-4 midpoint subdivision: new vertices at the edge midpoints, after the old ones."""
    n, m = np.int64(len(v)), len(f)
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    key = np.minimum(e[:, 0], e[:, 1]) * n + np.maximum(e[:, 0], e[:, 1])
    keys, inv = np.unique(key, return_inverse=True)
    mid = 0.5 * (v[keys // n] + v[keys % n])
    ab, bc, ca = inv[:m] + n, inv[m : 2 * m] + n, inv[2 * m :] + n
    faces = np.concatenate(
        [np.stack([f[:, 0], ab, ca], 1), np.stack([f[:, 1], bc, ab], 1),
         np.stack([f[:, 2], ca, bc], 1), np.stack([ab, bc, ca], 1)]
    )
    return np.vstack([v, mid]), faces
