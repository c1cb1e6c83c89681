"""The result of a march on a grid: distances, Voronoi labels and what path extraction needs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._result import FrontBase
from .backtracking import backtrack
from .domain import interpolate
from .metric import GridMetric
from .path import Path

__all__ = ["Front"]


@dataclass(frozen=True, eq=False, repr=False)
class Front(FrontBase):
    """A solved distance map on a grid.

    The fields are those of :class:`~geodesia._result.FrontBase`, with ``seeds`` in index
    coordinates (n, ndim) and ``metric`` an :class:`~geodesia.IsotropicMetric` or a
    :class:`~geodesia.RiemannianMetric` (cost or tensors, and the grid: shape, spacing,
    origin).

    Attributes
    ----------
    box : ((int, ...), (int, ...)) or None
        ``(lo, hi)`` of the box of a larger grid this front covers (a march on a
        :class:`~geodesia.grid.window.WindowedMetric`: the arrays and ``seeds`` are then in
        the box's index coordinates, ``index - lo``); None for a whole grid.

    Notes
    -----
    Minimal-path extraction needs, and finds here: the distance map with its accepted
    set (a descent must stay on accepted points: trial values are not final), the
    metric (its cost or tensors give the local update the descent inverts), the seeds
    (to end a path exactly at the seed it descends to) and the seed values.

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> geodesia.march(np.ones((4, 5)), [[0, 0]])
    Front(shape=(4, 5), seeds=1, method='fast_marching', stop='complete', accepted=20)
    """

    metric: GridMetric
    box: tuple[tuple[int, ...], tuple[int, ...]] | None = None

    def __repr__(self) -> str:
        text = super().__repr__()
        return text if self.box is None else f"{text[:-1]}, box={self.box})"

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape."""
        return self.distance.shape

    @property
    def spacing(self) -> tuple[float, ...]:
        """Physical spacing per axis."""
        return self.metric.spacing

    def geodesic(self, point: object, *, step: float = 0.25) -> Path:
        """The minimal path from ``point`` down to its seed; see :func:`geodesia.backtrack`.

        Examples
        --------
        >>> import numpy as np, geodesia
        >>> f = geodesia.march(np.ones((9, 9)), [[4, 4]])
        >>> f.geodesic([4, 8]).points[-1].tolist()
        [4.0, 4.0]
        """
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
        return interpolate(self.distance, points)

