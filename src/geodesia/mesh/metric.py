"""Metrics on triangle meshes: unit, a weight per face, or a tensor per face, turned into
metric edge lengths per face; with the caches the solver and the path tracer share."""

from __future__ import annotations

from functools import cached_property

import numpy as np

from .. import _core
from .._validate import as_numeric
from .trimesh import TriMesh

__all__ = ["MeshMetric", "as_mesh_metric"]


class MeshMetric:
    """A metric on a triangle mesh: unit, a weight per face, or a tensor per face.

    Parameters
    ----------
    mesh : TriMesh
    cost : array_like, shape (m,), optional
        Weight ``W > 0`` per face: travel time per unit length (``inf``: the face is a
        wall). Default 1.
    tensors : array_like, shape (m, 3, 3), optional
        Symmetric tensor ``M`` per face, in the ambient frame; the length of a step ``v``
        on the face is ``sqrt(v^T M v)``. Only its restriction to the face's plane matters,
        which must be positive definite. Exclusive with ``cost``.
    unfolding : bool
        Split obtuse corners by unfolding (default). ``False`` gives the naive scheme,
        which is not causal on obtuse triangles: a reference for tests, not for use.

    Notes
    -----
    Each face's metric is turned into its three edge lengths in that metric (a face with
    a constant inner product is isometric to the Euclidean triangle with those sides); the
    splits of obtuse corners are found once, on the first march (or :meth:`precompute`),
    and reused by every march with this object. Across faces whose metrics differ, the
    unfolding scales each face to the shared edge's length.

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> mesh = geodesia.TriMesh.icosphere(3)
    >>> slow = geodesia.MeshMetric(mesh, cost=np.full(mesh.n_faces, 2.0))
    >>> d1 = geodesia.march(mesh, 0).distance
    >>> d2 = geodesia.march(slow, 0).distance
    >>> bool(np.allclose(d2, 2 * d1))
    True
    """

    def __init__(self, mesh: TriMesh, *, cost: object = None, tensors: object = None, unfolding: bool = True) -> None:
        if not isinstance(mesh, TriMesh):
            raise TypeError(f"mesh: expected a TriMesh, got {type(mesh).__name__}")
        if cost is not None and tensors is not None:
            raise ValueError("cost, tensors: give one or the other")
        if not isinstance(unfolding, bool | np.bool_):
            raise TypeError(f"unfolding: expected a bool, got {type(unfolding).__name__}")
        self.mesh = mesh
        self.unfolding = bool(unfolding)
        self.cost = None if cost is None else _face_cost(cost, mesh.n_faces)
        self.tensors = None if tensors is None else _face_tensors(tensors, mesh)
        self.lengths = _lengths(mesh, self.cost, self.tensors)
        _check_lengths(self.lengths, self.cost, "tensors" if tensors is not None else ("cost" if cost is not None else "vertices"))

    def __repr__(self) -> str:
        kind = "unit" if self.cost is None and self.tensors is None else ("cost" if self.cost is not None else "tensors")
        return f"MeshMetric({self.mesh!r}, {kind}, unfolding={self.unfolding})"

    def subdivide(self, levels: int = 1) -> MeshMetric:
        """The same metric on the mesh split ``levels`` times into four (each child face
        keeps its parent's cost or tensor: :meth:`TriMesh.subdivide` is flat).

        Examples
        --------
        >>> import numpy as np, geodesia
        >>> m = geodesia.MeshMetric(geodesia.TriMesh.icosphere(1), cost=np.arange(1.0, 81.0))
        >>> m.subdivide(1).cost.shape
        (320,)
        """
        fine = self.mesh.subdivide(levels)  # checks levels; face i's children are i + k m
        reps = fine.n_faces // self.mesh.n_faces
        if self.cost is not None:
            return MeshMetric(fine, cost=np.tile(self.cost, reps), unfolding=self.unfolding)
        if self.tensors is not None:
            return MeshMetric(fine, tensors=np.tile(self.tensors, (reps, 1, 1)), unfolding=self.unfolding)
        return MeshMetric(fine, unfolding=self.unfolding)

    def precompute(self) -> MeshMetric:
        """Find the splits of obtuse corners now (else on the first march)."""
        self.geometry  # noqa: B018 - builds it
        return self

    @cached_property
    def geometry(self) -> object:
        """The solver's geometry (``_core.MeshGeometry``: edge lengths and the splits of
        obtuse corners), built on first use."""
        if self.cost is None and self.tensors is None and self.unfolding:
            return self.mesh.unit_geometry  # shared by every unit metric of the mesh
        return _core.mesh_geometry(self.mesh.topology, self.lengths, self.unfolding)

    def masked_geometry(self, closed: np.ndarray) -> object:
        """The solver's geometry with the faces where ``closed`` is True made walls."""
        lengths = self.lengths.copy()
        lengths[closed] = np.inf
        return _core.mesh_geometry(self.mesh.topology, lengths, self.unfolding)

    @property
    def n_obtuse(self) -> int:
        """Obtuse corners in this metric."""
        return int(self.geometry.n_obtuse)

    @property
    def n_unsplit(self) -> int:
        """Obtuse corners without a split vertex (left to edge updates)."""
        return int(self.geometry.n_unsplit)

    @cached_property
    def face_layout(self) -> np.ndarray:
        """Each face in its own plane, from its metric edge lengths: (m, 3, 2) corner
        positions (corner 0 at the origin, corner 1 on the x axis)."""
        L = self.lengths
        x2 = (L[:, 1] ** 2 + L[:, 2] ** 2 - L[:, 0] ** 2) / (2 * L[:, 2])
        y2 = np.sqrt(np.maximum(L[:, 1] ** 2 - x2**2, 0.0))
        lay = np.zeros((len(L), 3, 2))
        lay[:, 1, 0] = L[:, 2]
        lay[:, 2, 0], lay[:, 2, 1] = x2, y2
        return lay

    @cached_property
    def split_table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The splits of obtuse corners: ``(lookup, vertex, gram)`` with ``lookup[3 f + k]``
        the split of corner k of face f (-1: none), its split vertex and the Gram data of
        the virtual edge (squared length, then the products with the corner's two edges)."""
        corner, vert, gram = self.geometry.splits()
        lookup = np.full(3 * self.mesh.n_faces, -1, dtype=np.int64)
        lookup[corner] = np.arange(len(corner))
        return lookup, vert, gram

    @cached_property
    def sweep_keys(self) -> np.ndarray:
        """The iterative scheme's 8 sweep orders: vertex positions projected on the
        diagonals of the bounding box, (n, 8)."""
        signs = np.array([[sx, sy, sz] for sx in (1, -1) for sy in (1, -1) for sz in (1, -1)], dtype=np.float64)
        return np.ascontiguousarray(self.mesh.vertices @ signs.T)


def _face_cost(cost: object, m: int) -> np.ndarray:
    w = as_numeric("cost", cost).astype(np.float64)
    if w.ndim == 0:
        w = np.full(m, float(w))
    if w.shape != (m,):
        raise ValueError(f"cost: expected one value per face, shape ({m},), got {w.shape}")
    bad = np.isnan(w) | (w <= 0)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"cost: {int(bad.sum())} value(s) are NaN or <= 0 (use inf for walls), the first is cost[{i}] = {w[i]}")
    return np.ascontiguousarray(w)


def _face_tensors(tensors: object, mesh: TriMesh) -> np.ndarray:
    m = mesh.n_faces
    t = as_numeric("tensors", tensors).astype(np.float64)
    if t.shape != (m, 3, 3):
        raise ValueError(f"tensors: expected shape ({m}, 3, 3), one tensor per face, got {t.shape}")
    bad = ~np.isfinite(t).all(axis=(1, 2))
    if bad.any():
        raise ValueError(f"tensors: {int(bad.sum())} tensor(s) are not finite, the first is tensors[{int(np.flatnonzero(bad)[0])}]")
    asym = np.abs(t - t.transpose(0, 2, 1)).max(axis=(1, 2)) > 1e-10 * (1 + np.abs(t).max(axis=(1, 2)))
    if asym.any():
        raise ValueError(f"tensors: {int(asym.sum())} tensor(s) are not symmetric, the first is tensors[{int(np.flatnonzero(asym)[0])}]")
    v, f = mesh.vertices, mesh.faces
    e1, e2 = v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]
    g11 = np.einsum("fi,fij,fj->f", e1, t, e1)
    g22 = np.einsum("fi,fij,fj->f", e2, t, e2)
    g12 = np.einsum("fi,fij,fj->f", e1, t, e2)
    notpd = ~((g11 > 0) & (g11 * g22 - g12 * g12 > 1e-14 * g11 * g22))
    if notpd.any():
        i = int(np.flatnonzero(notpd)[0])
        raise ValueError(
            f"tensors: {int(notpd.sum())} tensor(s) are not positive definite on their face's plane, the first is tensors[{i}]"
        )
    return np.ascontiguousarray(t)


def _check_lengths(lengths: np.ndarray, cost: np.ndarray | None, name: str) -> None:
    """Faces whose metric edge lengths under- or overflow, or collapse, are errors."""
    L = lengths if cost is None else lengths[np.isfinite(cost)]  # walls (infinite cost) are not checked
    a, b, c = L[:, 0], L[:, 1], L[:, 2]  # column views: numpy's reductions over rows of 3 are slow
    total, longest, shortest = a + b + c, np.maximum(np.maximum(a, b), c), np.minimum(np.minimum(a, b), c)
    # finite, the strict triangle inequality (the longest side below the sum of the others), no underflow
    bad = ~(np.isfinite(total) & (2 * longest < total) & (shortest > 1e-150))
    if bad.any():
        i = int(np.flatnonzero(bad)[0] if cost is None else np.flatnonzero(np.isfinite(cost))[np.flatnonzero(bad)[0]])
        raise ValueError(
            f"{name}: {int(bad.sum())} face(s) get edge lengths that overflow, underflow or collapse in the metric "
            f"(rescale it), the first is face {i} with lengths {lengths[i].tolist()}"
        )


def _lengths(mesh: TriMesh, cost: np.ndarray | None, tensors: np.ndarray | None) -> np.ndarray:
    if tensors is None:
        L = mesh.corner_lengths
        return np.ascontiguousarray(L if cost is None else L * cost[:, None])
    v, f = mesh.vertices, mesh.faces
    e = v[f[:, [2, 0, 1]]] - v[f[:, [1, 2, 0]]]
    return np.ascontiguousarray(np.sqrt(np.einsum("fki,fij,fkj->fk", e, tensors, e)))


def as_mesh_metric(metric: object) -> MeshMetric:
    """``metric`` itself, or the unit metric of a :class:`TriMesh`.

    Parameters
    ----------
    metric : MeshMetric or TriMesh

    Returns
    -------
    MeshMetric

    Raises
    ------
    TypeError
        Anything else.

    Examples
    --------
    >>> import geodesia as geo
    >>> geo.mesh.as_mesh_metric(geo.TriMesh.icosphere(1)).mesh.n_vertices
    42
    """
    if isinstance(metric, MeshMetric):
        return metric
    if isinstance(metric, TriMesh):
        return MeshMetric(metric)
    raise TypeError(f"metric: expected a TriMesh or a MeshMetric, got {type(metric).__name__}")
