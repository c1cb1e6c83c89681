"""Spacing-aware Gaussian derivatives and the argument checks of the image metrics (internal).

Every scale (``sigma``) is in physical units and becomes ``sigma / spacing[i]`` samples along
axis ``i``, so anisotropic voxels are honoured. Derivatives are physical: a first derivative
along axis ``i`` is divided by ``spacing[i]``. Filtering uses :func:`scipy.ndimage.gaussian_filter`
with ``mode="reflect"`` (half-sample symmetric, as scikit-image's ``hessian_matrix``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence

import numpy as np
from scipy import ndimage as ndi

from .._validate import as_spacing

__all__ = [
    "as_image",
    "as_scales",
    "axis_sigmas",
    "check_progress",
    "finish_cost",
    "gaussian_gradient",
    "gaussian_hessian",
    "gaussian_smooth",
    "rescale01",
    "sym_eigvals",
    "sym_eigvalsh",
]

_MODE = "reflect"
_TRUNCATE = 5.0


def _first_index(bad: np.ndarray) -> tuple[int, ...]:
    return tuple(int(i) for i in np.unravel_index(int(np.flatnonzero(bad)[0]), bad.shape))


def as_image(
    image: object, spacing: object, *, name: str = "image", ndims: Sequence[int] = (2, 3), dtype: type = np.float64
) -> tuple[np.ndarray, tuple[float, ...]]:
    """A finite real 2-D or 3-D array (booleans become 0/1) and its spacing tuple."""
    try:
        arr = np.asarray(image)
    except (TypeError, ValueError) as exc:  # ragged lists and the like
        raise TypeError(f"{name}: cannot be converted to an array ({exc})") from None
    if arr.dtype == bool:
        arr = arr.astype(dtype)
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise TypeError(f"{name}: expected a real numeric array, got dtype {arr.dtype}")
    if arr.ndim not in ndims:
        want = " or ".join(f"{d}-D" for d in ndims)
        raise ValueError(f"{name}: expected a {want} array, got {arr.ndim} dimension(s) (shape {arr.shape})")
    if arr.size == 0:
        raise ValueError(f"{name}: the array is empty (shape {arr.shape})")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    bad = ~np.isfinite(arr)
    if bad.any():
        nan = np.isnan(arr)
        what, mask = ("NaN", nan) if nan.any() else ("infinite", bad)
        raise ValueError(f"{name}: contains {int(mask.sum())} {what} value(s), the first at index {_first_index(mask)}")
    if dtype == np.float32 and arr.size and float(np.abs(arr).max()) > 1e30:
        raise ValueError(
            f"{name}: values up to {float(np.abs(arr).max()):.3g} exceed the float32 range used internally; rescale the image"
        )
    return np.ascontiguousarray(arr, dtype=dtype), as_spacing(spacing, arr.ndim)


def as_scales(name: str, sigmas: object) -> np.ndarray:
    """Sorted, distinct, finite positive scales (a scalar is one scale)."""
    try:
        arr = np.atleast_1d(np.asarray(sigmas, dtype=np.float64))
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a number or a sequence of numbers, got {type(sigmas).__name__}") from None
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name}: expected one or more scales, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name}: scales must be finite and > 0 (physical units), got {arr.tolist()}")
    out = np.unique(arr)
    if out.size != arr.size:
        raise ValueError(f"{name}: scales must be distinct, got {arr.tolist()}")
    return out


def check_progress(progress: object) -> Callable[[float], None] | None:
    if progress is None:
        return None
    if not callable(progress):
        raise TypeError(f"progress: expected a callable taking the fraction done, got {type(progress).__name__}")
    return progress  # type: ignore[return-value]


def rescale01(image: np.ndarray) -> tuple[np.ndarray, float, float]:
    """``(f - min) / (max - min)`` and ``(min, max)``; a constant image becomes all zeros."""
    lo, hi = float(image.min()), float(image.max())
    if hi > lo:
        # halves first: no overflow when the range exceeds the largest float
        out = (image * 0.5 - lo * 0.5) / (hi * 0.5 - lo * 0.5)
        return np.clip(out, 0.0, 1.0, out=out), lo, hi
    return np.zeros_like(image), lo, hi


def finish_cost(cost: np.ndarray) -> np.ndarray:
    """Check a computed cost: ``ValueError`` where ``p`` / ``eps`` / the image's range
    under- or overflowed it to 0 or NaN (``inf`` is a wall and allowed)."""
    nan = np.isnan(cost)
    if nan.any():
        raise ValueError(
            f"image: the cost is NaN at {int(nan.sum())} point(s), the first at index {_first_index(nan)} "
            "(values too large for the filters: rescale the image or use normalize=True)"
        )
    zero = ~(cost > 0)
    if zero.any():
        raise ValueError(
            f"p: the cost underflows to 0 at {int(zero.sum())} point(s), the first at index {_first_index(zero)}; "
            "use a smaller |p| or a larger eps"
        )
    return cost


def axis_sigmas(sigma: float, spacing: Sequence[float], shape: Sequence[int]) -> list[float]:
    """``sigma / spacing[i]``: the scale in samples per axis, which must be finite and at
    most the image's largest side (a larger Gaussian is the image's mean, and its kernel of
    ``8 sigma`` samples made ``sigmas=1e6`` run for minutes on a small volume)."""
    out = [sigma / h for h in spacing]
    bad = [i for i, x in enumerate(out) if not math.isfinite(x)]
    if bad:
        i = bad[0]
        raise ValueError(f"sigma: {sigma} is {out[i]} samples along axis {i} (spacing {spacing[i]}); rescale the spacing")
    side = max(shape)
    big = [i for i, x in enumerate(out) if x > side]
    if big:
        i = big[0]
        raise ValueError(
            f"sigma: {sigma:g} is {out[i]:.4g} samples along axis {i}, more than the image's largest side ({side} "
            "samples): use scales below the image's size (physical units: spacing times samples)"
        )
    return out


def gaussian_smooth(image: np.ndarray, sigma: float, spacing: Sequence[float], *, dtype: type = np.float64) -> np.ndarray:
    """``G_sigma * f`` with a physical ``sigma``."""
    return ndi.gaussian_filter(image, axis_sigmas(sigma, spacing, image.shape), mode=_MODE, truncate=_TRUNCATE, output=dtype)


def gaussian_gradient(image: np.ndarray, sigma: float, spacing: Sequence[float], *, dtype: type = np.float64) -> list[np.ndarray]:
    """Physical gradient ``d(G_sigma * f)/dx_i`` per axis (Gaussian derivatives)."""
    s = axis_sigmas(sigma, spacing, image.shape)
    out = []
    for i, h in enumerate(spacing):
        order = [0] * image.ndim
        order[i] = 1
        g = ndi.gaussian_filter(image, s, order=order, mode=_MODE, truncate=_TRUNCATE, output=dtype)
        g /= h
        out.append(g)
    return out


def gaussian_hessian(image: np.ndarray, sigma: float, spacing: Sequence[float], *, dtype: type = np.float32) -> Iterator[tuple[int, int, np.ndarray]]:
    """Physical Hessian entries ``(i, j, d^2(G_sigma * f)/dx_i dx_j)`` for ``i <= j``.

    As scikit-image's ``hessian_matrix(..., use_gaussian_derivatives=True)``: two
    successive first-order Gaussian derivatives at ``sigma / sqrt(2)`` each (the composite
    is a Gaussian of scale ``sigma``); unlike a sampled second-derivative kernel this
    annihilates constants exactly. Entries come one at a time to bound memory: one
    first-derivative volume is held per outer axis.
    """
    s = [x / math.sqrt(2.0) for x in axis_sigmas(sigma, spacing, image.shape)]
    nd = image.ndim
    for i in range(nd):
        order = [0] * nd
        order[i] = 1
        gi = ndi.gaussian_filter(image, s, order=order, mode=_MODE, truncate=_TRUNCATE, output=dtype)
        for j in range(i, nd):
            order = [0] * nd
            order[j] = 1
            hij = ndi.gaussian_filter(gi, s, order=order, mode=_MODE, truncate=_TRUNCATE, output=dtype)
            hij /= spacing[i] * spacing[j]
            yield i, j, hij
        del gi


def sym_eigvalsh(mats: np.ndarray, *, chunk: int = 1 << 18) -> np.ndarray:
    """Ascending eigenvalues of symmetric matrices ``(..., d, d)``, in slabs of ``chunk``
    matrices so LAPACK's temporaries stay small."""
    d = mats.shape[-1]
    flat = mats.reshape(-1, d, d)
    out = np.empty(flat.shape[:2], dtype=mats.dtype)
    for a in range(0, len(flat), chunk):
        out[a : a + chunk] = np.linalg.eigvalsh(flat[a : a + chunk])
    return out.reshape(mats.shape[:-1])


def sym_eigvals(comps: Sequence[np.ndarray]) -> np.ndarray:
    """Ascending eigenvalues, shape ``(n, d)``, of symmetric 2 x 2 or 3 x 3 matrices given by
    their upper-triangle entries in ``np.triu_indices`` order (``a00, a01, a11`` or
    ``a00, a01, a02, a11, a12, a22``), each a flat array; closed form, float64.

    2-D: ``m +- sqrt(((a00 - a11) / 2)**2 + a01**2)``. 3-D: the trigonometric solution of the
    characteristic cubic (Smith 1961), about 20 times faster than batched LAPACK for 3 x 3
    matrices; its absolute error is a few ulps of the matrix norm.
    """
    c = [np.asarray(x, dtype=np.float64) for x in comps]
    if len(c) == 3:
        a, b, d = c
        m = 0.5 * (a + d)
        r = np.hypot(0.5 * (a - d), b)
        return np.stack([m - r, m + r], axis=1)
    if len(c) != 6:
        raise ValueError(f"comps: expected 3 or 6 entries, got {len(c)}")
    a00, a01, a02, a11, a12, a22 = c
    q = (a00 + a11 + a22) / 3.0
    b00, b11, b22 = a00 - q, a11 - q, a22 - q
    p2 = (b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * (a01 * a01 + a02 * a02 + a12 * a12)) / 6.0
    p = np.sqrt(p2)
    with np.errstate(divide="ignore", invalid="ignore"):
        det = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) + a02 * (a01 * a12 - b11 * a02)
        r = np.where(p > 0, det / (2.0 * p2 * p), 0.0)
    phi = np.arccos(np.clip(r, -1.0, 1.0)) / 3.0
    hi = q + 2.0 * p * np.cos(phi)
    lo = q + 2.0 * p * np.cos(phi + 2.0 * np.pi / 3.0)
    mid = 3.0 * q - hi - lo
    return np.stack([lo, mid, hi], axis=1)
