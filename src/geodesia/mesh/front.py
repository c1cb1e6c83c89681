"""The result of a march on a triangle mesh."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._result import FrontBase
from .metric import MeshMetric
from .path import MeshPath, as_surface_points
from .trace import face_flows, trace_mesh_path
from .trimesh import TriMesh

__all__ = ["MeshFront"]


@dataclass(frozen=True, eq=False, repr=False)
class MeshFront(FrontBase):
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

    Examples
    --------
    >>> import geodesia
    >>> front = geodesia.march(geodesia.TriMesh.icosphere(2), [0])
    >>> front
    MeshFront(shape=(162,), seeds=1, method='fast_marching', stop='complete', accepted=162)
    >>> bool(3.0 < front.distance.max() < 3.1416)  # the antipode of the unit sphere: pi
    True
    """

    metric: MeshMetric

    @property
    def mesh(self) -> TriMesh:
        """The mesh marched on."""
        return self.metric.mesh

    def distance_at(self, faces: object, barycentric: object) -> np.ndarray:
        """Distance at surface points (face index, barycentric coordinates), linearly."""
        fi, b = as_surface_points(self.mesh, faces, barycentric)
        d = self.distance[self.mesh.faces[fi]]
        with np.errstate(invalid="ignore"):
            out = np.where(b > 0, d * b, 0.0).sum(axis=1)
        return out

    def geodesic(
        self, start: object, barycentric: object = None, *, max_steps: int | None = None, straighten: bool = True
    ) -> MeshPath:
        """Geodesic path from a vertex (or a surface point) down to its seed.

        See :func:`geodesia.mesh.trace_mesh_path`.
        """
        return trace_mesh_path(self, start, barycentric, max_steps=max_steps, straighten=straighten)

    @cached_property
    def face_flows(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per face, what paths follow: the virtual source, the flow of the linear
        interpolant and the face layout (see :func:`geodesia.mesh.trace.face_flows`)."""
        return face_flows(self)
