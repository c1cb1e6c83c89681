"""What every solve returns, on any domain: the state codes, the front, and the path.

:class:`FrontBase` and :class:`PathBase` hold the fields and properties that grid and mesh
results share, with the same names; :class:`geodesia.Front` and
:class:`geodesia.MeshFront` (and :class:`geodesia.Path`, :class:`geodesia.MeshPath`) add
what only their domain has.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

__all__ = ["FrontBase", "PathBase", "State"]


class State(IntEnum):
    """Per-point state codes of :attr:`Front.state` (the core's ``state.hpp``)."""

    FAR = 0  #: never reached (beyond a stopping rule, or another connected component)
    TRIAL = 1  #: had a tentative value when the march stopped (its distance is ``inf``)
    ACCEPTED = 2  #: final distance
    WALL = 3  #: outside the domain (mask or infinite cost)


@dataclass(frozen=True, eq=False)
class FrontBase:
    """A solved distance map (the fields grid and mesh fronts share).

    Attributes
    ----------
    distance : ndarray of float64
        Geodesic distance (travel time) in physical units; ``inf`` where not reached.
    labels : ndarray of int32 or None
        Index of the seed whose front reached each point first (the geodesic Voronoi
        partition), ``-1`` where not reached; ``None`` unless ``labels=True``.
    state : ndarray of uint8
        :class:`State` codes. Only ``ACCEPTED`` points have final distances.
    metric : object
        The metric marched through, with its domain.
    seeds : ndarray
        Seed positions (grid: index coordinates (n, ndim); mesh: vertex indices (n,)).
    seed_values : ndarray, shape (n,)
        Initial distance of each seed.
    order : int
        Order of the upwind scheme used (1 or 2; always 1 on meshes).
    method : str
        ``"fast_marching"``, ``"iterative"`` or ``"astar"`` (goal-directed legs).
    stop : str
        Why the solver stopped: ``"complete"`` (everything reachable was reached, or the
        iterative scheme converged), ``"targets"``, ``"max_distance"`` or ``"max_sweeps"``.
    accepted : int
        Number of accepted points (fast marching) or reached points (iterative).
    sweeps : int
        Gauss-Seidel sweeps (iterative method; 0 for fast marching).
    residual : float
        Largest relative change in the last sweep (iterative method; 0 otherwise).
    """

    distance: np.ndarray
    labels: np.ndarray | None
    state: np.ndarray
    metric: object
    seeds: np.ndarray
    seed_values: np.ndarray
    order: int
    method: str
    stop: str
    accepted: int
    sweeps: int = 0
    residual: float = 0.0

    @property
    def reached(self) -> np.ndarray:
        """Boolean array: True where the distance is final."""
        return self.state == State.ACCEPTED

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(shape={self.distance.shape}, seeds={len(self.seeds)}, method={self.method!r}, "
            f"stop={self.stop!r}, accepted={self.accepted})"
        )


class PathBase:
    """A traced polyline: what grid and mesh paths share (subclasses are dataclasses that
    declare these fields, in the order their domain reads best).

    Attributes
    ----------
    points : ndarray, shape (k, d)
        Vertices (grid: index coordinates; mesh: 3-D positions), from the start point to
        the end.
    geodesic_length : float
        Length in the metric (travel time), from the distance maps it descended.
    """

    points: np.ndarray
    geodesic_length: float

    def __len__(self) -> int:
        return len(self.points)

    @property
    def segment_lengths(self) -> np.ndarray:
        """Physical length of each of the k - 1 segments."""
        return np.linalg.norm(np.diff(self.physical_points, axis=0), axis=1)

    @property
    def physical_points(self) -> np.ndarray:
        """Vertices in physical coordinates, shape (k, d)."""
        return self.points

    @property
    def length(self) -> float:
        """Euclidean length of the polyline in physical units."""
        return float(self.segment_lengths.sum())

    def __repr__(self) -> str:
        return f"{type(self).__name__}(points={len(self)}, length={self.length:.6g}, geodesic_length={self.geodesic_length:.6g})"
