"""Argument checks shared by the public functions (internal).

Every check raises ``TypeError`` (wrong kind of object or dtype) or ``ValueError``
(wrong value or shape) with a message that starts with the argument's name.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = [
    "as_cost",
    "as_flag",
    "as_int",
    "as_mask",
    "as_numeric",
    "as_points",
    "as_positive",
    "as_spacing",
    "as_values",
    "as_vertex_indices",
    "first_index",
]


def as_numeric(name: str, a: object) -> np.ndarray:
    """A real (integer or floating) array; ``TypeError`` naming ``name`` otherwise."""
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
    arr = as_numeric("cost", cost)
    if arr.ndim < 1 or arr.ndim > max_ndim:
        raise ValueError(f"cost: expected a 1- to {max_ndim}-dimensional array, got {arr.ndim} dimensions")
    if arr.size == 0:
        raise ValueError(f"cost: the grid is empty (shape {arr.shape})")
    # NaN and non-positive values are found by the core in the pass that builds its
    # state, without temporaries; the message names the count and first index.
    return np.ascontiguousarray(arr, dtype=np.float64)


def as_spacing(spacing: object, ndim: int) -> tuple[float, ...]:
    """Per-axis spacing in numpy axis order: None -> 1, a scalar -> broadcast."""
    if spacing is None:
        return (1.0,) * ndim
    arr = as_numeric("spacing", spacing).astype(np.float64)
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
    arr = as_numeric(name, points).astype(np.float64)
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
    arr = as_numeric(name, values).astype(np.float64)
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


def first_index(mask: np.ndarray) -> int:
    """Flat index of the first True entry of ``mask`` (which must have one)."""
    return int(np.flatnonzero(mask)[0])


def as_int(name: str, value: object, *, low: int, high: int | None = None) -> int:
    """An int (Python or numpy, not a bool) in ``[low, high]``: ``TypeError`` naming
    ``name`` for another type, ``ValueError`` out of range."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        raise TypeError(f"{name}: expected an int, got {type(value).__name__}")
    if value < low or (high is not None and value > high):
        bounds = f"at least {low}" if high is None else f"in [{low}, {high}]"
        raise ValueError(f"{name}: expected an int {bounds}, got {value}")
    return int(value)


def as_positive(name: str, value: object, *, allow_zero: bool = False) -> float:
    """A finite float ``> 0`` (or ``>= 0``), not a bool: ``TypeError`` naming ``name`` for
    another type, ``ValueError`` otherwise."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(f"{name}: expected a number, got {type(value).__name__}")
    v = float(value)
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise ValueError(f"{name}: must be finite and {'>= 0' if allow_zero else '> 0'}, got {value!r}")
    return v


def as_flag(name: str, value: object) -> bool:
    """A bool (Python or numpy); ``TypeError`` naming ``name`` otherwise."""
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"{name}: expected a bool, got {type(value).__name__}")
    return bool(value)


def as_vertex_indices(name: str, a: object, n: int, *, allow_mask: bool) -> np.ndarray:
    """Vertex indices in ``[0, n)`` as a 1-D int64 array (a boolean mask of shape (n,) when
    ``allow_mask``)."""
    try:
        arr = np.asarray(a)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}: cannot be converted to an array ({exc})") from None
    if arr.dtype == bool and allow_mask:
        if arr.shape != (n,):
            raise ValueError(f"{name}: a boolean vertex mask must have shape ({n},), got {arr.shape}")
        arr = np.flatnonzero(arr)
        if arr.size == 0:
            raise ValueError(f"{name}: the boolean mask selects no vertex")
    elif arr.dtype == bool or not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(f"{name}: expected vertex indices (integers), got dtype {arr.dtype}")
    arr = np.atleast_1d(arr).astype(np.int64)
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array of vertex indices, got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name}: no vertex given")
    bad = (arr < 0) | (arr >= n)
    if bad.any():
        i = first_index(bad)
        raise ValueError(f"{name}: {int(bad.sum())} index(es) out of range [0, {n}), the first is {name}[{i}] = {int(arr[i])}")
    return arr
