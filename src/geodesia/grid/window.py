"""Metrics read box by box: the type the tracing code asks for windows of a grid too large
to hold (or to compute) whole.

A :class:`WindowedMetric` knows its grid and hands out in-memory metrics of boxes of it
(:meth:`~WindowedMetric.window`); :func:`~geodesia.grid.minimal_path` marches each leg on a
window around its two points that grows while the path touches its sides (``roi``), so
only the part of the grid a trace goes near is ever computed. The lazy vesselness of a
chunked volume (:class:`geodesia.metrics.LazyVesselness`) is one.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

import numpy as np

from .domain import Grid

if TYPE_CHECKING:
    from .metric import GridMetric

__all__ = ["WindowedMetric", "box_slices"]


class WindowedMetric(ABC):
    """A metric on a grid that is read as in-memory windows (boxes of it).

    Subclasses set :attr:`grid` and implement :meth:`window`.

    Examples
    --------
    >>> from geodesia.grid.metric import IsotropicMetric
    >>> class Ones(WindowedMetric):
    ...     grid = Grid((100, 100))
    ...     def window(self, lo, hi):
    ...         lo, hi = self.check_box(lo, hi)
    ...         return IsotropicMetric(np.ones(tuple(hi - lo)), origin=self.grid.to_physical([lo])[0])
    >>> Ones().window([10, 20], [15, 30]).shape
    (5, 10)
    """

    grid: Grid

    @property
    def radius_limit(self) -> float | None:
        """Where the windows' radius maps clamp (as ``IsotropicMetric.radius_limit``); None here."""
        return None

    @property
    def shape(self) -> tuple[int, ...]:
        """The whole grid's shape."""
        return self.grid.shape

    @property
    def ndim(self) -> int:
        """The number of axes."""
        return len(self.grid.shape)

    @property
    def spacing(self) -> tuple[float, ...]:
        """Physical spacing per axis."""
        return self.grid.spacing

    @abstractmethod
    def window(self, lo: object, hi: object) -> GridMetric:
        """The metric on the box ``lo <= index < hi`` (integers per axis), its origin at ``lo``."""

    def check_box(self, lo: object, hi: object) -> tuple[np.ndarray, np.ndarray]:
        """``lo`` and ``hi`` as int64 arrays, checked to be a non-empty box inside the grid."""
        a = np.asarray(lo, dtype=np.float64).ravel()
        b = np.asarray(hi, dtype=np.float64).ravel()
        shape = np.asarray(self.shape)
        if a.shape != (self.ndim,) or b.shape != (self.ndim,):
            raise ValueError(f"lo, hi: expected {self.ndim} integers each, got {a.tolist()} and {b.tolist()}")
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b)) and np.all(a == np.round(a)) and np.all(b == np.round(b))):
            raise ValueError(f"lo, hi: expected integers, got {a.tolist()} and {b.tolist()}")
        ia, ib = a.astype(np.int64), b.astype(np.int64)
        if np.any(ia < 0) or np.any(ib > shape) or np.any(ib <= ia):
            raise ValueError(f"lo, hi: expected 0 <= lo < hi <= {self.shape}, got {ia.tolist()} and {ib.tolist()}")
        return ia, ib


def box_slices(lo: np.ndarray, hi: np.ndarray) -> tuple[slice, ...]:
    """The slices of the box ``lo <= index < hi``.

    Examples
    --------
    >>> box_slices(np.array([1, 2]), np.array([3, 5]))
    (slice(1, 3, None), slice(2, 5, None))
    """
    return tuple(slice(int(a), int(b)) for a, b in zip(lo, hi, strict=True))
