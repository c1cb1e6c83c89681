"""Metrics on grids: what every grid metric shares (its grid, the grid's shape, spacing
and rank, and an optional per-point radius estimate that minimal paths report), and the
isotropic metric, a scalar cost per grid point. The tensor metric is in
:mod:`geodesia.grid.riemannian`; builders from images are in :mod:`geodesia.metrics`."""

from __future__ import annotations

import copy
from typing import Self

import numpy as np

from .._validate import as_cost, as_spacing
from .domain import Grid

__all__ = ["GridMetric", "IsotropicMetric", "as_grid_metric"]


class GridMetric:
    """Base of the metrics defined on a :class:`~geodesia.Grid` (attribute ``grid``)."""

    __slots__ = ("_radius", "_radius_limit", "grid")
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

    @property
    def radius_limit(self) -> float | None:
        """The largest radius the radius map can tell (vesselness: ``RADIUS_FACTOR[ndim] *
        max(sigmas)``), or ``None``: a point there may lie on a wider structure.
        :func:`geodesia.minimal_path` warns when a path runs there."""
        return getattr(self, "_radius_limit", None)

    def with_radius(self, radius: object, limit: float | None = None) -> Self:
        """A copy of this metric carrying a per-point radius map (physical units) and,
        optionally, the largest radius the map can tell (see :attr:`radius_limit`).

        Examples
        --------
        >>> import numpy as np, geodesia
        >>> m = geodesia.IsotropicMetric(np.ones((3, 3))).with_radius(np.full((3, 3), 2.0), limit=2.0)
        >>> float(m.radius[1, 1]), m.radius_limit
        (2.0, 2.0)
        """
        r = np.ascontiguousarray(radius, dtype=np.float64)
        if r.shape != self.shape:
            raise ValueError(f"radius: expected shape {self.shape}, got {r.shape}")
        bad = ~(np.isfinite(r) & (r >= 0))
        if bad.any():
            first = tuple(int(i) for i in np.unravel_index(int(np.flatnonzero(bad)[0]), r.shape))
            raise ValueError(f"radius: {int(bad.sum())} value(s) are negative or not finite, the first at {first}")
        if limit is not None and not (np.isfinite(limit) and limit > 0):
            raise ValueError(f"limit: expected a finite radius > 0 or None, got {limit!r}")
        out = copy.copy(self)
        out._radius = r
        out._radius_limit = None if limit is None else float(limit)
        return out

    def without_radius(self) -> Self:
        """A copy of this metric without its radius map (paths traced on it carry no radii
        and give no radius warning; the map stays on ``self``).

        Examples
        --------
        >>> import numpy as np, geodesia
        >>> m = geodesia.IsotropicMetric(np.ones((3, 3))).with_radius(np.ones((3, 3)))
        >>> m.without_radius().radius is None, m.radius is not None
        (True, True)
        """
        out = copy.copy(self)
        out._radius = None
        out._radius_limit = None
        return out

    def __repr__(self) -> str:
        return f"{type(self).__name__}(shape={self.shape}, spacing={self.spacing})"


class IsotropicMetric(GridMetric):
    """A scalar cost field ``W`` on a grid: ``|grad u| = W`` in physical units.

    Parameters
    ----------
    cost : array_like
        Cost per sample, ``> 0``; ``inf`` marks walls. Stored as C-contiguous float64
        (no copy when it already is).
    spacing : float or sequence of float, optional
        Physical spacing per axis (numpy order); default 1.
    origin : sequence of float, optional
        Physical position of index (0, ..., 0).

    Examples
    --------
    >>> import numpy as np
    >>> m = IsotropicMetric(np.ones((3, 4)), spacing=(1.0, 0.5))
    >>> m.grid.shape, m.spacing
    ((3, 4), (1.0, 0.5))
    """

    __slots__ = ("cost",)

    def __init__(self, cost: object, spacing: object = None, origin: object = None) -> None:
        self.cost: np.ndarray = as_cost(cost)
        self.grid: Grid = Grid(self.cost.shape, spacing, origin)


def as_grid_metric(metric: object, spacing: object = None) -> GridMetric:
    """A grid metric: ``metric`` itself, or an :class:`IsotropicMetric` of a cost array.

    ``spacing`` applies to a cost array; with a metric object it must agree with the
    metric's own spacing (or be None).

    Examples
    --------
    >>> as_grid_metric(np.ones((2, 3)), 0.5)
    IsotropicMetric(shape=(2, 3), spacing=(0.5, 0.5))
    """
    if isinstance(metric, GridMetric):
        if spacing is not None and as_spacing(spacing, metric.ndim) != metric.spacing:
            raise ValueError(
                f"spacing: {spacing!r} conflicts with the metric's spacing {metric.spacing}; pass one or the other"
            )
        return metric
    if metric is None or isinstance(metric, str | bytes | dict):
        raise TypeError(f"metric: expected a cost array or an IsotropicMetric, got {type(metric).__name__}")
    return IsotropicMetric(as_cost(metric), spacing)
