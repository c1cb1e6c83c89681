"""What every grid metric shares: its grid, the grid's shape, spacing and rank, and an
optional per-point radius estimate (vessel metrics) that minimal paths report."""

from __future__ import annotations

import copy
from typing import TypeVar

import numpy as np

from ..domains import Grid

__all__ = ["GridMetric"]

_M = TypeVar("_M", bound="GridMetric")


class GridMetric:
    """Base of the metrics defined on a :class:`~geodesia.Grid` (attribute ``grid``)."""

    __slots__ = ("grid", "_radius")
    grid: Grid

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape."""
        return self.grid.shape

    @property
    def spacing(self) -> tuple[float, ...]:
        """Physical spacing per axis (numpy order)."""
        return self.grid.spacing

    @property
    def ndim(self) -> int:
        """Number of axes."""
        return self.grid.ndim

    @property
    def radius(self) -> np.ndarray | None:
        """Per-point radius estimate in physical units (e.g. the best vesselness scale), or
        ``None``. :func:`geodesia.minimal_path` samples it into :attr:`Path.radii`."""
        return getattr(self, "_radius", None)

    def with_radius(self: _M, radius: object) -> _M:
        """A copy of this metric carrying a per-point radius map (physical units).

        Examples
        --------
        >>> import numpy as np, geodesia
        >>> m = geodesia.IsotropicMetric(np.ones((3, 3))).with_radius(np.full((3, 3), 2.0))
        >>> float(m.radius[1, 1])
        2.0
        """
        r = np.ascontiguousarray(radius, dtype=np.float64)
        if r.shape != self.shape:
            raise ValueError(f"radius: expected shape {self.shape}, got {r.shape}")
        bad = ~(np.isfinite(r) & (r >= 0))
        if bad.any():
            first = tuple(int(i) for i in np.unravel_index(int(np.flatnonzero(bad)[0]), r.shape))
            raise ValueError(f"radius: {int(bad.sum())} value(s) are negative or not finite, the first at {first}")
        out = copy.copy(self)
        out._radius = r
        return out

    def __repr__(self) -> str:
        return f"{type(self).__name__}(shape={self.shape}, spacing={self.spacing})"
