"""The result of a march: distances, Voronoi labels and what path extraction needs."""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from typing import TYPE_CHECKING

import numpy as np

from .metrics import IsotropicMetric, RiemannianMetric

if TYPE_CHECKING:
    from .paths import Path

__all__ = ["Front", "State"]


class State(IntEnum):
    """Per-point state codes of :attr:`Front.state`."""

    FAR = 0  #: never reached (beyond a stopping rule, or another connected component)
    TRIAL = 1  #: had a tentative value when the march stopped (its distance is ``inf``)
    ACCEPTED = 2  #: final distance
    WALL = 3  #: outside the domain (mask or infinite cost)


@dataclass(frozen=True, eq=False)
class Front:
    """A solved distance map.

    Attributes
    ----------
    distance : ndarray of float64
        Geodesic distance (travel time) in physical units; ``inf`` where not reached.
    labels : ndarray of int32 or None
        Index of the seed whose front reached each point first (the geodesic Voronoi
        partition), ``-1`` where not reached; ``None`` unless ``labels=True``.
    state : ndarray of uint8
        :class:`State` codes. Only ``ACCEPTED`` points have final distances.
    metric : IsotropicMetric or RiemannianMetric
        The metric marched through (cost or tensors, and the grid: shape, spacing, origin).
    seeds : ndarray, shape (n, ndim)
        Seed positions in index coordinates; ``seed_values`` their initial distances.
    seed_values : ndarray, shape (n,)
    order : int
        Order of the upwind scheme used (1 or 2).
    method : str
        ``"fast_marching"`` or ``"iterative"``.
    stop : str
        Why the solver stopped: ``"complete"`` (everything reachable was reached, or the
        iterative scheme converged), ``"targets"``, ``"max_distance"`` or ``"max_sweeps"``.
    accepted : int
        Number of accepted points (fast marching) or reached points (iterative).
    sweeps : int
        Gauss-Seidel sweeps (iterative method; 0 for fast marching).
    residual : float
        Largest relative change in the last sweep (iterative method; 0 otherwise).

    Notes
    -----
    Minimal-path extraction needs, and finds here: the distance map with its accepted
    set (a descent must stay on accepted points: trial values are not final), the
    metric (for the upwind geodesic flow ``V = D grad u``, :func:`geodesia.geodesic_flow`,
    from the same stencils as the scheme), the seeds (to end a path exactly at the seed
    it descends to) and the labels (which seed that is, with several seeds).
    """

    distance: np.ndarray
    labels: np.ndarray | None
    state: np.ndarray
    metric: IsotropicMetric | RiemannianMetric
    seeds: np.ndarray
    seed_values: np.ndarray
    order: int
    method: str
    stop: str
    accepted: int
    sweeps: int = 0
    residual: float = 0.0

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape."""
        return self.distance.shape

    @property
    def spacing(self) -> tuple[float, ...]:
        """Physical spacing per axis."""
        return self.metric.spacing

    @property
    def reached(self) -> np.ndarray:
        """Boolean array: True where the distance is final."""
        return self.state == State.ACCEPTED

    def geodesic(self, point: object, *, step: float = 0.25) -> Path:
        """The minimal path from ``point`` down to its seed; see :func:`geodesia.backtrack`.

        Examples
        --------
        >>> import numpy as np, geodesia
        >>> f = geodesia.march(np.ones((9, 9)), [[4, 4]])
        >>> f.geodesic([4, 8]).points[-1].tolist()
        [4.0, 4.0]
        """
        from .paths import backtrack

        return backtrack(self, point, step=step)

    def distance_at(self, points: object) -> np.ndarray:
        """Distance at index-space points, by multilinear interpolation.

        Points whose cell has an unreached corner get ``inf``.

        Examples
        --------
        >>> import numpy as np, geodesia
        >>> f = geodesia.march(np.ones((5, 5)), [[0, 0]])
        >>> float(f.distance_at([[0, 1.5]])[0])
        1.5
        """
        from ._validate import as_points, cell_corners

        corners, weights = cell_corners(as_points("points", points, self.shape), self.shape)
        values = self.distance[tuple(np.moveaxis(corners, -1, 0))]
        out = np.zeros(len(corners))
        for k in range(corners.shape[1]):  # skip zero weights: inf * 0 would be NaN
            use = weights[:, k] > 0
            out[use] += weights[use, k] * values[use, k]
        return out
