"""Argument checks shared by the public functions (internal).

Every check raises ``TypeError`` (wrong kind of object or dtype) or ``ValueError``
(wrong value or shape) with a message that starts with the argument's name.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["as_cost", "as_mask", "as_points", "as_spacing", "as_values", "cell_corners"]


def _numeric(name: str, a: object) -> np.ndarray:
    try:
        arr = np.asarray(a)
    except Exception as exc:  # ragged lists and the like
        raise TypeError(f"{name}: cannot be converted to an array ({exc})") from None
    if arr.dtype == object:
        raise TypeError(f"{name}: expected a real numeric array, got objects (ragged or mixed input?)")
    if arr.dtype == bool or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise TypeError(f"{name}: expected a real numeric array, got dtype {arr.dtype}")
    return arr


def as_cost(cost: object, *, max_ndim: int = 3) -> np.ndarray:
    """Cost array as C-contiguous float64 (no copy when it already is)."""
    arr = _numeric("cost", cost)
    if arr.ndim < 1 or arr.ndim > max_ndim:
        raise ValueError(f"cost: expected a 1- to {max_ndim}-dimensional array, got {arr.ndim} dimensions")
    if arr.size == 0:
        raise ValueError(f"cost: the grid is empty (shape {arr.shape})")
    # NaN and non-positive values are found by the core in the pass that builds its
    # state, without temporaries; the message names the count and first index.
    return np.ascontiguousarray(arr, dtype=np.float64)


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


def as_spacing(spacing: object, ndim: int) -> tuple[float, ...]:
    """Per-axis spacing in numpy axis order: None -> 1, a scalar -> broadcast."""
    if spacing is None:
        return (1.0,) * ndim
    arr = _numeric("spacing", spacing).astype(np.float64)
    if arr.ndim == 0:
        arr = np.full(ndim, float(arr))
    if arr.shape != (ndim,):
        raise ValueError(f"spacing: expected {ndim} values (one per axis), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"spacing: values must be finite and > 0, got {tuple(arr.tolist())}")
    return tuple(float(x) for x in arr)


def as_points(name: str, points: object, shape: Sequence[int]) -> np.ndarray:
    """Points in index coordinates as a C-contiguous (n, ndim) float64 array, inside the grid."""
    ndim = len(shape)
    arr = _numeric(name, points).astype(np.float64)
    if arr.ndim == 1 and arr.shape[0] == ndim:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != ndim:
        raise ValueError(f"{name}: expected shape (n, {ndim}) in index coordinates, got {arr.shape}")
    if arr.shape[0] == 0:
        raise ValueError(f"{name}: no points given")
    bad = ~np.all(np.isfinite(arr), axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name}: {int(bad.sum())} point(s) are not finite, the first is {name}[{i}] = {arr[i].tolist()}")
    upper = np.asarray(shape, dtype=np.float64) - 1
    out = np.any((arr < 0) | (arr > upper), axis=1)
    if out.any():
        i = int(np.flatnonzero(out)[0])
        raise ValueError(
            f"{name}: {int(out.sum())} point(s) lie outside the grid of shape {tuple(shape)}, "
            f"the first is {name}[{i}] = {arr[i].tolist()} (index coordinates run from 0 to shape - 1)"
        )
    return np.ascontiguousarray(arr)


def as_values(name: str, values: object, n: int) -> np.ndarray:
    """One finite float64 value per point (a scalar is broadcast)."""
    arr = _numeric(name, values).astype(np.float64)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name}: expected {n} values (one per seed), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: values must be finite")
    return np.ascontiguousarray(arr)


def as_mask(mask: object, shape: tuple[int, ...]) -> np.ndarray | None:
    """Boolean domain mask (True inside) as a uint8 view, or None."""
    if mask is None:
        return None
    arr = np.asarray(mask)
    if arr.dtype != bool:
        if not np.issubdtype(arr.dtype, np.integer) or (arr.size and (arr.min() < 0 or arr.max() > 1)):
            raise TypeError(f"mask: expected a boolean array (True inside the domain), got dtype {arr.dtype}")
        arr = arr.astype(bool)
    if arr.shape != tuple(shape):
        raise ValueError(f"mask: shape {arr.shape} does not match cost shape {tuple(shape)}")
    return np.ascontiguousarray(arr).view(np.uint8)
