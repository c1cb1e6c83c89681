"""Domains on which metrics live.

A :class:`Grid` is a Cartesian grid in numpy axis order (z, y, x): its ``shape``, the
physical ``spacing`` between samples along each axis, the physical ``origin`` of index
(0, ..., 0) and the ``direction`` cosines of the axes (identity unless a medical volume
says otherwise). Points are in index coordinates unless a function says *physical*.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._validate import as_points, as_spacing

__all__ = ["Grid", "cell_corners", "interpolate"]


@dataclass(frozen=True)
class Grid:
    """A Cartesian grid with physical spacing and origin.

    Parameters
    ----------
    shape : tuple of int
        Number of samples per axis, numpy order.
    spacing : float or sequence of float, optional
        Physical distance between neighbouring samples per axis (default 1).
    origin : sequence of float, optional
        Physical position of index (0, ..., 0) (default 0).
    direction : (ndim, ndim) array_like, optional
        Column k is the physical direction of index axis k (default identity): a point
        ``i`` lies at ``origin + direction @ (i * spacing)``.

    Examples
    --------
    >>> g = Grid((4, 5), spacing=(2.0, 0.5))
    >>> g.to_physical([[1, 2]]).tolist()
    [[2.0, 1.0]]
    >>> g.to_index([[2.0, 1.0]]).tolist()
    [[1.0, 2.0]]
    """

    shape: tuple[int, ...]
    spacing: tuple[float, ...] | None = None
    origin: tuple[float, ...] | None = None
    direction: tuple[tuple[float, ...], ...] | None = None

    def __post_init__(self) -> None:
        shape = tuple(int(n) for n in np.atleast_1d(self.shape))
        if not shape or any(n <= 0 for n in shape):
            raise ValueError(f"shape: every axis needs at least one sample, got {shape}")
        object.__setattr__(self, "shape", shape)
        object.__setattr__(self, "spacing", as_spacing(self.spacing, len(shape)))
        if self.origin is None:
            origin = (0.0,) * len(shape)
        else:
            origin = tuple(float(o) for o in np.atleast_1d(np.asarray(self.origin, dtype=float)))
            if len(origin) != len(shape) or not np.all(np.isfinite(origin)):
                raise ValueError(f"origin: expected {len(shape)} finite values, got {self.origin!r}")
        object.__setattr__(self, "origin", origin)
        nd = len(shape)
        d = np.eye(nd) if self.direction is None else np.asarray(self.direction, dtype=float)
        if d.shape != (nd, nd) or not np.all(np.isfinite(d)) or abs(np.linalg.det(d)) < 1e-12:
            raise ValueError(f"direction: expected an invertible {nd} x {nd} matrix, got {self.direction!r}")
        object.__setattr__(self, "direction", tuple(tuple(float(x) for x in row) for row in d))

    @property
    def ndim(self) -> int:
        """Number of axes."""
        return len(self.shape)

    def to_physical(self, points: object) -> np.ndarray:
        """Index coordinates (n, ndim) -> physical coordinates."""
        p = np.asarray(points, dtype=np.float64)
        return np.asarray(self.origin) + (p * np.asarray(self.spacing)) @ np.asarray(self.direction).T

    def to_index(self, points: object) -> np.ndarray:
        """Physical coordinates (n, ndim) -> index coordinates."""
        p = np.asarray(points, dtype=np.float64)
        q = (p - np.asarray(self.origin)) @ np.linalg.inv(np.asarray(self.direction)).T
        return q / np.asarray(self.spacing)


def cell_corners(points: np.ndarray, shape: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """Grid points of the cell around each point and their multilinear weights.

    Returns ``corners`` of shape (n, 2**ndim, ndim) (clipped to the grid) and ``weights``
    of shape (n, 2**ndim); a corner with weight 0 does not matter for the point.
    """
    ndim = len(shape)
    upper = np.asarray(shape, dtype=np.int64) - 1
    base = np.minimum(np.floor(points).astype(np.int64), upper)
    frac = points - base
    bits = (np.arange(1 << ndim)[:, None] >> np.arange(ndim)[None, :]) & 1  # (2^d, d)
    corners = np.minimum(base[:, None, :] + bits[None], upper)
    weights = np.prod(np.where(bits[None], frac[:, None, :], 1 - frac[:, None, :]), axis=2)
    return corners, weights


def interpolate(values: np.ndarray, points: object) -> np.ndarray:
    """Multilinear interpolation of a grid array at index-space points; ``inf`` where a
    corner with a non-zero weight is ``inf``.

    Examples
    --------
    >>> interpolate(np.array([[0.0, 1.0], [2.0, np.inf]]), [[0.5, 0], [0, 0.25]]).tolist()
    [1.0, 0.25]
    """
    corners, weights = cell_corners(as_points("points", points, values.shape), values.shape)
    at = values[tuple(np.moveaxis(corners, -1, 0))]
    out = np.zeros(len(corners))
    for k in range(corners.shape[1]):  # skip zero weights: inf * 0 would be NaN
        use = weights[:, k] > 0
        out[use] += weights[use, k] * at[use, k]
    return out
