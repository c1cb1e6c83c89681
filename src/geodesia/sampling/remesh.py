"""Geodesic remeshing: farthest points, relaxed, joined by their geodesic Delaunay faces."""

from __future__ import annotations

import numpy as np

from ..mesh.metric import MeshMetric
from ..mesh.trimesh import TriMesh
from .delaunay import geodesic_delaunay
from .fps import farthest_point_sampling
from .lloyd import geodesic_lloyd, iteration_count
from .sampling import Sampling, sample_count

__all__ = ["MAX_VERTICES", "geodesic_remesh"]

#: The largest mesh :func:`geodesic_remesh` subdivides to when a sampling's dual is not a manifold.
MAX_VERTICES = 1_000_000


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
    relaxation, and from another first sample), then the three again on the mesh (or the
    metric) subdivided once more (finer cells have cleaner borders; up to
    :data:`MAX_VERTICES` mesh vertices); when all fail (too few samples for the surface's
    features: cells that are not discs, around thin handles) it raises a ``ValueError``
    that says so. A mesh of several connected components is refused
    (``ValueError``): the samples would all lie on one of them.

    Examples
    --------
    >>> import geodesia
    >>> coarse = geodesia.geodesic_remesh(geodesia.TriMesh.icosphere(4), 100)
    >>> coarse.n_vertices, coarse.is_closed, coarse.euler_characteristic
    (100, True, 2)
    """
    if not isinstance(mesh, TriMesh | MeshMetric):
        raise TypeError(f"mesh: expected a TriMesh or a MeshMetric, got {type(mesh).__name__}")
    n = sample_count(n)
    relax = iteration_count("relax", relax)
    if n < 3:
        raise ValueError(f"n: a remeshed surface needs at least 3 vertices (one triangle), got {n}")
    parts = int(np.unique((mesh.mesh if isinstance(mesh, MeshMetric) else mesh).components).size)
    if parts > 1:  # farthest points never leave the first sample's component
        raise ValueError(
            f"mesh: has {parts} connected components; geodesic remeshing needs a connected surface "
            "(remesh each component, e.g. the faces of one label of mesh.components, on its own)"
        )
    if isinstance(mesh, TriMesh):
        levels = 0
        while mesh.n_vertices * 4**levels < min_cell * n and levels < 3:
            levels += 1
        mesh = mesh.subdivide(levels) if levels else mesh
    for extra in (0, 1):  # no sampling gives a manifold: once more on a finer mesh (cleaner cells)
        problem = _remesh_attempts(mesh, n, start, relax)
        if isinstance(problem, TriMesh):
            return problem
        base = mesh.mesh if isinstance(mesh, MeshMetric) else mesh
        if extra or base.n_vertices * 4 > MAX_VERTICES:
            break
        mesh = mesh.subdivide(1)
    raise ValueError(f"n: the geodesic Delaunay triangulation of {n} samples {problem}; use more samples")


def _remesh_attempts(mesh: TriMesh | MeshMetric, n: int, start: object, relax: int) -> TriMesh | str:
    """The remeshed surface of the first of three samplings that gives one, or the last problem."""
    base = mesh.mesh if isinstance(mesh, MeshMetric) else mesh
    first = farthest_point_sampling(mesh, n, start=start)
    attempts = [(first, relax), (first, 0), (farthest_point_sampling(mesh, n, start=int(first.points[1])), relax)]
    problem: TriMesh | str = ""
    for s, iterations in attempts:
        if iterations:
            s = geodesic_lloyd(s, iterations)
        problem = _remesh_problem(base, s)
        if isinstance(problem, TriMesh):
            return problem
    return problem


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
