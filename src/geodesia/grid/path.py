"""A minimal path on a grid: a polyline in index coordinates with its grid, radii and
waypoints. Made by :func:`geodesia.backtrack` and :func:`geodesia.minimal_path`, written by
:mod:`geodesia.io` (SWC, CSV, VTP)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._result import PathBase
from .domain import Grid

__all__ = ["Path"]


@dataclass(frozen=True, eq=False, repr=False)
class Path(PathBase):
    """A polyline through a grid, in index coordinates, with its geometry.

    Attributes
    ----------
    points : ndarray, shape (n, ndim)
        Vertices in index coordinates (numpy axis order), from the first point given to
        the last.
    grid : Grid
        Shape, spacing and origin that turn index coordinates into physical ones.
    geodesic_length : float
        Length in the metric (travel time), from the distance maps of the legs.
    radii : ndarray, shape (n,) or None
        Radius per vertex in physical units, sampled from the metric's radius map (e.g.
        the best vesselness scale); ``None`` when the metric has none.
    waypoints : ndarray of int, shape (k,)
        Index in ``points`` of each point the path was asked to pass through.
    discrete_steps : int
        Steps taken by the discrete fallback (0 on a smooth distance map).

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> p = geodesia.minimal_path(np.ones((20, 30)), [[5, 2], [5, 25]], spacing=0.5)
    >>> round(p.length, 6), p.points[0].tolist(), p.points[-1].tolist()
    (11.5, [5.0, 2.0], [5.0, 25.0])
    >>> p
    Path(points=86, ndim=2, waypoints=2, length=11.5, geodesic_length=11.5)
    """

    points: np.ndarray
    grid: Grid
    geodesic_length: float
    radii: np.ndarray | None = None
    waypoints: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    discrete_steps: int = 0

    @property
    def physical_points(self) -> np.ndarray:
        """Vertices in physical coordinates (numpy axis order), shape (n, ndim)."""
        return self.grid.to_physical(self.points)

    def __repr__(self) -> str:
        return (f"Path(points={len(self)}, ndim={self.points.shape[1]}, waypoints={len(self.waypoints)}, "
                f"length={self.length:.6g}, geodesic_length={self.geodesic_length:.6g})")

    def resample(self, step: float) -> Path:
        """The same curve with vertices every ``step`` physical units (ends kept).

        Examples
        --------
        >>> import numpy as np
        >>> p = Path(np.array([[0.0, 0.0], [0.0, 10.0]]), Grid((1, 11)), 10.0)
        >>> len(p.resample(2.5))
        5
        """
        step = float(step)
        if not (math.isfinite(step) and step > 0):
            raise ValueError(f"step: expected a finite number > 0, got {step}")
        s = np.concatenate([[0.0], np.cumsum(self.segment_lengths)])
        if s[-1] == 0:
            return self
        n = max(math.ceil(s[-1] / step - 1e-9), 1)
        t = np.linspace(0.0, s[-1], n + 1)
        pts = np.stack([np.interp(t, s, self.points[:, k]) for k in range(self.points.shape[1])], axis=1)
        radii = None if self.radii is None else np.interp(t, s, self.radii)
        way = np.searchsorted(t, s[self.waypoints] - 1e-9) if len(self.waypoints) else self.waypoints
        return Path(pts, self.grid, self.geodesic_length, radii, np.minimum(way, n), self.discrete_steps)
