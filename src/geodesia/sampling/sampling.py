"""The result of a geodesic sampling: samples, their distance map and Voronoi cells."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..mesh.metric import MeshMetric

__all__ = ["Sampling", "sample_count"]


@dataclass(frozen=True, eq=False, repr=False)
class Sampling:
    """Samples of a farthest-point sampling, with their distance map and Voronoi cells.

    Attributes
    ----------
    points : ndarray
        Mesh: vertex indices (n,). Grid: index coordinates (n, ndim), integers.
    distance : ndarray
        Geodesic distance to the nearest sample (per vertex, or the grid's shape).
    labels : ndarray of int32
        Index of the nearest sample: the geodesic Voronoi cells (-1: unreached).
    radii : ndarray (n,)
        Covering radius after each sample: ``radii[k]`` is the largest finite distance to
        samples ``0..k``. Non-increasing; sample ``k + 1`` sits at distance ``radii[k]``
        from the earlier ones.
    domain : MeshMetric or GridMetric
        What was sampled (a TriMesh is sampled in its unit metric).

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> s = geodesia.farthest_point_sampling(np.ones((32, 32)), 4)
    >>> s
    Sampling(4 samples on a grid, covering_radius=21.2132)
    >>> s.points.shape, s.on_mesh, bool(s.separation >= s.covering_radius)
    ((4, 2), False, True)
    """

    points: np.ndarray
    distance: np.ndarray
    labels: np.ndarray
    radii: np.ndarray
    domain: object

    @property
    def covering_radius(self) -> float:
        """Largest finite distance to the samples."""
        return float(self.radii[-1])

    @property
    def separation(self) -> float:
        """A lower bound of the smallest distance between two samples (``radii[-2]``)."""
        return float(self.radii[-2]) if len(self.radii) > 1 else math.inf

    @property
    def on_mesh(self) -> bool:
        """True for samples of a mesh (vertex indices), False for a grid."""
        return isinstance(self.domain, MeshMetric)

    def __repr__(self) -> str:
        kind = "mesh" if self.on_mesh else "grid"
        return f"Sampling({len(self.points)} samples on a {kind}, covering_radius={self.covering_radius:.6g})"


def sample_count(n: object) -> int:
    """The number of samples, checked: an integer >= 1 (ValueError naming ``n`` otherwise).

    Examples
    --------
    >>> import numpy as np
    >>> sample_count(np.int64(5))
    5
    >>> sample_count(0)
    Traceback (most recent call last):
    ValueError: n: expected an integer >= 1 (the number of samples), got 0
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise ValueError(f"n: expected an integer >= 1 (the number of samples), got {n!r}")
    return int(n)
