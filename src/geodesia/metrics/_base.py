"""What every grid metric shares: its grid, and the grid's shape, spacing and rank."""

from __future__ import annotations

from ..domains import Grid

__all__ = ["GridMetric"]


class GridMetric:
    """Base of the metrics defined on a :class:`~geodesia.Grid` (attribute ``grid``)."""

    __slots__ = ("grid",)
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

    def __repr__(self) -> str:
        return f"{type(self).__name__}(shape={self.shape}, spacing={self.spacing})"
