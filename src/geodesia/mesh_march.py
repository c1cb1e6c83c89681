"""Eikonal solves on triangle meshes: validation, the metric object, the result.

``geodesia.march(mesh, seeds)`` lands here (see :func:`march_mesh`). The scheme (in
``src/cpp/mesh_march.hpp``) is the triangle update of Peyre's course with the
admissibility test, obtuse corners split by unfolding (Kimmel and Sethian 1998) so that
fast marching stays causal, and, for point sources, virtual-source updates that are exact
on flat unfolded strips.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from . import _core
from .front import State
from .trimesh import TriMesh

__all__ = ["MeshFront", "MeshMetric", "march_mesh"]

_METHODS = ("fast_marching", "iterative")
_THREAD_MIN_VERTICES = 1 << 20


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
        self._geometry = None

    def __repr__(self) -> str:
        kind = "unit" if self.cost is None and self.tensors is None else ("cost" if self.cost is not None else "tensors")
        return f"MeshMetric({self.mesh!r}, {kind}, unfolding={self.unfolding})"

    def precompute(self) -> MeshMetric:
        """Find the splits of obtuse corners now (else on the first march)."""
        if self._geometry is None:
            self._geometry = _core.mesh_geometry(self.mesh._topology, self.lengths, self.unfolding)
        return self

    @property
    def n_obtuse(self) -> int:
        """Obtuse corners in this metric."""
        return int(self.precompute()._geometry.n_obtuse)

    @property
    def n_unsplit(self) -> int:
        """Obtuse corners without a split vertex (left to edge updates)."""
        return int(self.precompute()._geometry.n_unsplit)


def _face_cost(cost: object, m: int) -> np.ndarray:
    from ._validate import _numeric

    w = _numeric("cost", cost).astype(np.float64)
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
    from ._validate import _numeric

    m = mesh.n_faces
    t = _numeric("tensors", tensors).astype(np.float64)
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
    open_faces = np.ones(len(lengths), dtype=bool) if cost is None else np.isfinite(cost)
    L = lengths[open_faces]
    a, b, c = L[:, 0], L[:, 1], L[:, 2]
    bad = ~(np.isfinite(L).all(axis=1) & (a < b + c) & (b < a + c) & (c < a + b) & (L.min(axis=1) > 1e-150))
    if bad.any():
        i = int(np.flatnonzero(open_faces)[np.flatnonzero(bad)[0]])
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


@dataclass(frozen=True, eq=False)
class MeshFront:
    """A solved distance map on a triangle mesh.

    Attributes
    ----------
    distance : ndarray (n,) of float64
        Geodesic distance at each vertex; ``inf`` where not reached (another connected
        component, beyond ``max_distance``, wall faces only).
    labels : ndarray (n,) of int32 or None
        Index of the nearest seed (geodesic Voronoi cells), ``-1`` where not reached.
    state : ndarray (n,) of uint8
        :class:`geodesia.State` codes; ``WALL`` for vertices in no open face.
    metric : MeshMetric
    seeds : ndarray of int64
        Seed vertices; ``seed_values`` their initial distances.
    seed_values : ndarray
    method, stop : str
        As for :class:`geodesia.Front`.
    accepted, sweeps : int
    residual : float
    """

    distance: np.ndarray
    labels: np.ndarray | None
    state: np.ndarray
    metric: MeshMetric
    seeds: np.ndarray
    seed_values: np.ndarray
    method: str
    stop: str
    accepted: int
    sweeps: int = 0
    residual: float = 0.0

    @property
    def mesh(self) -> TriMesh:
        """The mesh marched on."""
        return self.metric.mesh

    @property
    def reached(self) -> np.ndarray:
        """True where the distance is final."""
        return self.state == State.ACCEPTED

    def distance_at(self, faces: object, barycentric: object) -> np.ndarray:
        """Distance at surface points (face index, barycentric coordinates), linearly."""
        from .mesh_paths import as_surface_points

        fi, b = as_surface_points(self.mesh, faces, barycentric)
        d = self.distance[self.mesh.faces[fi]]
        with np.errstate(invalid="ignore"):
            out = np.where(b > 0, d * b, 0.0).sum(axis=1)
        return out

    def geodesic(self, start: object, barycentric: object = None, **kwargs: object) -> object:
        """Geodesic path from a vertex (or a surface point) down to its seed.

        See :func:`geodesia.mesh_paths.trace_mesh_path`.
        """
        from .mesh_paths import trace_mesh_path

        return trace_mesh_path(self, start, barycentric, **kwargs)


def _vertex_indices(name: str, a: object, n: int, *, allow_mask: bool) -> np.ndarray:
    try:
        arr = np.asarray(a)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}: cannot be converted to an array ({exc})") from None
    if arr.dtype == bool and allow_mask:
        if arr.shape != (n,):
            raise ValueError(f"{name}: a boolean vertex mask must have shape ({n},), got {arr.shape}")
        arr = np.flatnonzero(arr)
        if arr.size == 0:
            raise ValueError(f"{name}: the boolean mask selects no vertex")
    elif arr.dtype == bool or not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(f"{name}: expected vertex indices (integers), got dtype {arr.dtype}")
    arr = np.atleast_1d(arr).astype(np.int64)
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array of vertex indices, got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name}: no vertex given")
    bad = (arr < 0) | (arr >= n)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name}: {int(bad.sum())} index(es) out of range [0, {n}), the first is {name}[{i}] = {int(arr[i])}")
    return arr


def _as_metric(metric: object) -> MeshMetric:
    if isinstance(metric, MeshMetric):
        return metric
    if isinstance(metric, TriMesh):
        cached = metric.__dict__.get("_unit_metric")
        if cached is None:
            cached = metric.__dict__["_unit_metric"] = MeshMetric(metric)
        return cached
    raise TypeError(f"metric: expected a TriMesh or a MeshMetric, got {type(metric).__name__}")


def _point_sources(mesh: TriMesh, seeds: np.ndarray, values: np.ndarray) -> bool:
    """Equal values, and no two seeds on one edge: the virtual-source update applies."""
    if np.any(values != values[0]) or len(seeds) > 50_000:
        return False
    is_seed = np.zeros(mesh.n_vertices, dtype=bool)
    is_seed[seeds] = True
    e = mesh.edges
    return not bool((is_seed[e[:, 0]] & is_seed[e[:, 1]]).any())


def march_mesh(
    metric: TriMesh | MeshMetric,
    seeds: object,
    *,
    spacing: object = None,
    order: int | None = None,
    seed_values: object = None,
    labels: bool = False,
    targets: object = None,
    max_distance: float = math.inf,
    mask: object = None,
    factoring: bool | None = None,
    method: str = "fast_marching",
    tol: float = 1e-12,
    max_sweeps: int = 1_000,
    bucket_width: float | None = None,
    progress: bool | Callable[[float], None] | None = None,
) -> MeshFront:
    """Geodesic distance on a triangle mesh from seed vertices (``geodesia.march(mesh, ...)``).

    Parameters
    ----------
    metric : TriMesh or MeshMetric
        The surface (unit metric), or a :class:`MeshMetric` with a cost or tensors per face.
    seeds : int, array_like of int, or boolean array of shape (n,)
        Seed vertex indices.
    spacing : None
        Meshes carry their own coordinates: an error when given.
    order : {None, 1}
        The mesh scheme is first order in the interpolation of ``u`` (exact with
        ``factoring`` on flat strips); other values are errors.
    seed_values, labels, targets, max_distance, method, tol, max_sweeps, progress
        As for :func:`geodesia.march`; ``targets`` are vertex indices. The iterative
        method sweeps the vertices in 8 orders (sorted along the diagonals of the
        bounding box).
    mask : array_like of bool, shape (n,), optional
        True at vertices the front may visit; faces with a vertex outside are walls.
    factoring : bool, optional
        Virtual-source updates for point sources (default: on when the seed values are
        equal and no two seeds share an edge).
    bucket_width : None
        Not available on meshes.

    Returns
    -------
    MeshFront

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> sphere = geodesia.TriMesh.icosphere(4)
    >>> front = geodesia.march(sphere, 0, labels=True)
    >>> exact = np.arccos(np.clip(sphere.vertices @ sphere.vertices[0], -1, 1))
    >>> bool(np.abs(front.distance - exact).max() < 0.02)
    True
    """
    from .eikonal import _check_stopping, _run

    m = _as_metric(metric)
    mesh = m.mesh
    if spacing is not None:
        raise ValueError("spacing: a mesh carries its own coordinates (scale the vertices instead)")
    if order not in (None, 1) or isinstance(order, bool):
        raise ValueError(f"order: the mesh scheme is first order (order=None or 1), got {order!r}")
    if bucket_width is not None:
        raise ValueError("bucket_width: not available on meshes")
    if method not in _METHODS:
        raise ValueError(f"method: expected one of {_METHODS}, got {method!r}")
    max_distance = _check_stopping(max_distance, tol, max_sweeps)
    n = mesh.n_vertices
    src = _vertex_indices("seeds", seeds, n, allow_mask=True)
    if len(src) >= 2**31 - 1:
        raise ValueError("seeds: too many seeds")
    from ._validate import as_values

    values = as_values("seed_values", 0.0 if seed_values is None else seed_values, len(src))
    tgt = np.empty(0, np.int64) if targets is None else _vertex_indices("targets", targets, n, allow_mask=True)
    if factoring is None:
        factoring = _point_sources(mesh, src, values)
    if not isinstance(factoring, bool | np.bool_):
        raise TypeError(f"factoring: expected a bool or None, got {type(factoring).__name__}")
    if not isinstance(labels, bool | np.bool_):
        raise TypeError(f"labels: expected a bool, got {type(labels).__name__}")
    geometry = _masked_geometry(m, mask)
    distance = np.full(n, np.inf)
    lab = np.full(n, -1, dtype=np.int32) if labels else None
    state = np.empty(n, dtype=np.uint8)
    keys = _keys(mesh) if method == "iterative" else None

    def solve(*args: object) -> tuple:
        return None, None, _core.march_mesh(*args)

    _, _, info = _run(
        progress, method, solve, geometry, src.astype(np.int32), values, np.arange(len(src), dtype=np.int32),
        tgt.astype(np.int32), distance, lab, state, max_distance, bool(factoring), float(values[0]), False,
        method == "iterative", float(tol), int(max_sweeps), keys, big=n >= _THREAD_MIN_VERTICES,
    )
    return MeshFront(
        distance=distance, labels=lab, state=state, metric=m, seeds=src, seed_values=values, method=method,
        stop=info["stop"], accepted=int(info["accepted"]), sweeps=int(info["sweeps"]), residual=float(info["residual"]),
    )


def _keys(mesh: TriMesh) -> np.ndarray:
    keys = mesh.__dict__.get("_sweep_keys")
    if keys is None:
        signs = np.array([[sx, sy, sz] for sx in (1, -1) for sy in (1, -1) for sz in (1, -1)], dtype=np.float64)
        keys = mesh.__dict__["_sweep_keys"] = np.ascontiguousarray(mesh.vertices @ signs.T)
    return keys


def _masked_geometry(m: MeshMetric, mask: object) -> object:
    if mask is None:
        return m.precompute()._geometry
    mesh = m.mesh
    arr = np.asarray(mask)
    if arr.dtype != bool:
        raise TypeError(f"mask: expected a boolean array (True where the front may go), got dtype {arr.dtype}")
    if arr.shape != (mesh.n_vertices,):
        raise ValueError(f"mask: expected shape ({mesh.n_vertices},), one value per vertex, got {arr.shape}")
    closed = ~arr[mesh.faces].all(axis=1)
    lengths = m.lengths.copy()
    lengths[closed] = np.inf
    return _core.mesh_geometry(mesh._topology, lengths, m.unfolding)


def march_bounded(
    m: MeshMetric, seeds: np.ndarray, seed_labels: np.ndarray, distance: np.ndarray, labels: np.ndarray, state: np.ndarray
) -> dict:
    """March from seeds (value 0) into an existing map, lowering it in place (internal).

    Only vertices whose distance drops are visited: farthest-point sampling's update.
    """
    return _core.march_mesh(
        m.precompute()._geometry, seeds.astype(np.int32), np.zeros(len(seeds)), seed_labels.astype(np.int32),
        np.empty(0, np.int32), distance, labels, state, math.inf, True, 0.0, True, False, 0.0, 1, None,
    )
