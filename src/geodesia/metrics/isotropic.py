"""Isotropic (scalar cost) metric on a grid."""

from __future__ import annotations

import numpy as np

from .._validate import as_cost
from ..domains import Grid
from ._base import GridMetric

__all__ = ["IsotropicMetric"]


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
