"""Eikonal solves on triangle meshes (``geodesia.march(mesh, seeds)`` lands here).

The scheme (``src/cpp/mesh_march.hpp``) is the triangle update of Peyre's course with the
admissibility test, obtuse corners split by unfolding (Kimmel and Sethian 1998) so that
fast marching stays causal, and, for point sources, virtual-source updates that are exact
on flat unfolded strips.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from .._solve import THREAD_MIN_SIZE, MarchOptions, run_solve
from .._validate import as_values, as_vertex_indices
from .front import MeshFront
from .metric import MeshMetric, as_mesh_metric
from .trimesh import TriMesh

__all__ = ["march_bounded", "march_mesh", "mesh_point_sources"]


def march_mesh(
    metric: TriMesh | MeshMetric, seeds: object, options: MarchOptions, *, seed_values: object = None,
    targets: object = None, mask: object = None,
) -> MeshFront:
    """Geodesic distance on a triangle mesh from seed vertices (``geodesia.march(mesh, ...)``).

    Parameters
    ----------
    metric : TriMesh or MeshMetric
        The surface (unit metric), or a :class:`MeshMetric` with a cost or tensors per face.
    seeds : int, array_like of int, or boolean array of shape (n,)
        Seed vertex indices.
    options : MarchOptions
        As for :func:`geodesia.march`. ``order`` must be None or 1: the mesh scheme is
        first order in the interpolation of ``u`` (exact with ``factoring`` on flat
        strips). The iterative method sweeps the vertices in 8 orders (sorted along the
        diagonals of the bounding box). ``bucket_width`` is not available on meshes.
    seed_values, targets
        As for :func:`geodesia.march`; ``targets`` are vertex indices.
    mask : array_like of bool, shape (n,), optional
        True at vertices the front may visit; faces with a vertex outside are walls.

    Returns
    -------
    MeshFront

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> sphere = geodesia.TriMesh.icosphere(4)
    >>> front = march_mesh(sphere, 0, MarchOptions(labels=True))
    >>> exact = np.arccos(np.clip(sphere.vertices @ sphere.vertices[0], -1, 1))
    >>> bool(np.abs(front.distance - exact).max() < 0.02)
    True
    """
    m = as_mesh_metric(metric)
    mesh = m.mesh
    if options.order not in (None, 1):
        raise ValueError(f"order: the mesh scheme is first order (order=None or 1), got {options.order!r}")
    if options.bucket_width is not None:
        raise ValueError("bucket_width: not available on meshes")
    n = mesh.n_vertices
    src = as_vertex_indices("seeds", seeds, n, allow_mask=True)
    if len(src) >= 2**31 - 1:
        raise ValueError("seeds: too many seeds")
    values = as_values("seed_values", 0.0 if seed_values is None else seed_values, len(src))
    tgt = np.empty(0, np.int64) if targets is None else as_vertex_indices("targets", targets, n, allow_mask=True)
    factoring = mesh_point_sources(mesh, src, values) if options.factoring is None else options.factoring
    geometry = m.geometry if mask is None else m.masked_geometry(_closed_faces(mesh, mask))
    distance = np.full(n, np.inf)
    labels = np.full(n, -1, dtype=np.int32) if options.labels else None
    state = np.empty(n, dtype=np.uint8)

    def solve(progress: object) -> dict:
        return _core.march_mesh(
            geometry=geometry, seeds=src.astype(np.int32), seed_values=values,
            seed_labels=np.arange(len(src), dtype=np.int32), targets=tgt.astype(np.int32), distance=distance,
            labels=labels, state=state, max_distance=options.max_distance, factoring=factoring,
            factor_offset=float(values[0]), bounded=False, iterative=options.iterative, tol=options.tol,
            max_sweeps=options.max_sweeps, sweep_keys=m.sweep_keys if options.iterative else None, progress=progress,
        )

    info = run_solve(solve, options.progress, options.method, big=n >= THREAD_MIN_SIZE)
    return MeshFront(
        distance=distance, labels=labels, state=state, metric=m, seeds=src, seed_values=values, order=1,
        method=options.method, stop=info["stop"], accepted=int(info["accepted"]), sweeps=int(info["sweeps"]),
        residual=float(info["residual"]),
    )


def _closed_faces(mesh: TriMesh, mask: object) -> np.ndarray:
    """Faces with a vertex outside the vertex ``mask`` (they become walls)."""
    arr = np.asarray(mask)
    if arr.dtype != bool:
        raise TypeError(f"mask: expected a boolean array (True where the front may go), got dtype {arr.dtype}")
    if arr.shape != (mesh.n_vertices,):
        raise ValueError(f"mask: expected shape ({mesh.n_vertices},), one value per vertex, got {arr.shape}")
    return ~arr[mesh.faces].all(axis=1)


def mesh_point_sources(mesh: TriMesh, seeds: np.ndarray, values: np.ndarray) -> bool:
    """Equal values, and no two seeds on one edge: the virtual-source update applies."""
    if np.any(values != values[0]) or len(seeds) > 50_000:
        return False
    is_seed = np.zeros(mesh.n_vertices, dtype=bool)
    is_seed[seeds] = True
    e = mesh.edges
    return not bool((is_seed[e[:, 0]] & is_seed[e[:, 1]]).any())


def march_bounded(
    m: MeshMetric, seeds: np.ndarray, seed_labels: np.ndarray, distance: np.ndarray, labels: np.ndarray, state: np.ndarray
) -> dict:
    """March from seeds (value 0) into an existing map, lowering it in place.

    Only vertices whose distance drops are visited: farthest-point sampling's update.

    Parameters
    ----------
    m : MeshMetric
    seeds, seed_labels : ndarray of int, shape (k,)
        Seed vertices and the label each gives its region.
    distance : ndarray of float64, shape (n_vertices,)
        The current map (``inf`` where unreached), lowered in place.
    labels, state : ndarray of int32 and uint8, shape (n_vertices,)
        The map's labels and :class:`~geodesia.State` codes, updated in place.

    Returns
    -------
    dict
        The core's report of the march (``"n_visited"`` among others).

    Examples
    --------
    >>> import numpy as np
    >>> import geodesia as geo
    >>> m = geo.MeshMetric(geo.TriMesh.icosphere(2))
    >>> distance = np.full(m.mesh.n_vertices, np.inf)
    >>> labels = np.full(m.mesh.n_vertices, -1, dtype=np.int32)
    >>> state = np.empty(m.mesh.n_vertices, dtype=np.uint8)
    >>> _ = geo.mesh.march_bounded(m, np.array([0]), np.array([0]), distance, labels, state)
    >>> first = distance.copy()
    >>> _ = geo.mesh.march_bounded(m, np.array([100]), np.array([1]), distance, labels, state)
    >>> bool((distance <= first).all()), sorted(np.unique(labels).tolist())
    (True, [0, 1])
    """
    return _core.march_mesh(
        geometry=m.geometry, seeds=seeds.astype(np.int32), seed_values=np.zeros(len(seeds)),
        seed_labels=seed_labels.astype(np.int32), targets=np.empty(0, np.int32), distance=distance, labels=labels,
        state=state, max_distance=math.inf, factoring=True, factor_offset=0.0, bounded=True, iterative=False, tol=0.0,
        max_sweeps=1, sweep_keys=None,
    )
