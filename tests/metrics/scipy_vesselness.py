"""The scipy.ndimage vesselness that geodesia used before its native core (issue 22): the
reference the core is compared with (tests/metrics/test_vesselness_core.py) and timed against
(benchmarks/bench_filters.py). ``vesselness_filter`` here is geodesia.metrics.vesselness_filter
as of commit 2a0c467, less its docstring; its result class and RADIUS_FACTOR are
geodesia.metrics' own, imported. The filters are geodesia.metrics._filters' (scipy.ndimage
gaussian_filter, truncate 5, mode "reflect") and its closed-form eigenvalues.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Literal

import numpy as np

from geodesia._validate import as_positive
from geodesia.metrics import RADIUS_FACTOR, Vesselness
from geodesia.metrics._filters import (
    as_image,
    as_scales,
    check_progress,
    gaussian_hessian,
    sym_eigvals,
)

__all__ = ["vesselness_filter"]


_CHUNK = 1 << 18  # voxels per eigen-decomposition slab
_KEEP_BYTES = 1 << 30  # per-scale terms kept to spare a second Hessian pass (auto gamma)


def _hessian_components(image: np.ndarray, sigma: float, spacing: Sequence[float]) -> list[np.ndarray]:
    """Flattened scale-normalised Hessian entries in the order of ``np.triu_indices``."""
    comps = []
    for _i, _j, h in gaussian_hessian(image, sigma, spacing, dtype=np.float32):
        h *= np.float32(sigma * sigma)
        comps.append(h.reshape(-1))
    return comps


def _max_norm(comps: list[np.ndarray], nd: int) -> float:
    """Largest Frobenius norm (``sqrt(sum lambda_i**2)``) over the grid."""
    iu = np.triu_indices(nd)
    sq = np.zeros(comps[0].shape, dtype=np.float64)
    for (i, j), c in zip(zip(*iu, strict=True), comps, strict=True):
        sq += (1.0 if i == j else 2.0) * np.square(c, dtype=np.float64)
    return float(np.sqrt(sq.max()))


def _terms(comps: list[np.ndarray], nd: int, method: str, alpha: float, beta: float) -> tuple[np.ndarray, np.ndarray | None]:
    """Per-voxel single-scale terms of bright tubes, slab by slab: Sato's response and
    None, or Frangi's gamma-free factor ``A`` (0 off tubes) and ``S**2``, so that
    ``V = A (1 - exp(-S**2 / 2 gamma**2))``."""
    n = comps[0].size
    first = np.empty(n, dtype=np.float32)
    s2_out = None if method == "sato" else np.empty(n, dtype=np.float32)
    for a in range(0, n, _CHUNK):
        b = min(a + _CHUNK, n)
        lam = sym_eigvals([c[a:b] for c in comps])
        lam = np.take_along_axis(lam, np.argsort(np.abs(lam), axis=1), axis=1)  # |l1| <= ... <= |ld|
        big = lam[:, 1:]  # the cross-section eigenvalues: negative inside a bright tube
        ok = np.all(big < 0, axis=1)
        mag = np.where(ok[:, None], -big, 1.0)
        if method == "sato":
            first[a:b] = np.where(ok, np.prod(mag, axis=1) ** (1.0 / (nd - 1)), 0.0)
            continue
        if nd == 2:
            rb2 = (lam[:, 0] / mag[:, 0]) ** 2
            plate = 1.0
        else:
            rb2 = lam[:, 0] ** 2 / (mag[:, 0] * mag[:, 1])
            plate = 1.0 - np.exp(-((mag[:, 0] / mag[:, 1]) ** 2) / (2 * alpha * alpha))
        first[a:b] = np.where(ok, plate * np.exp(-rb2 / (2 * beta * beta)), 0.0)
        s2_out[a:b] = np.sum(lam * lam, axis=1)
    return first, s2_out


def _combine(first: np.ndarray, s2: np.ndarray | None, gamma: float) -> np.ndarray:
    if s2 is None:
        return first
    return first * (1.0 - np.exp(-s2 / np.float32(2 * gamma * gamma)))


def _response(comps: list[np.ndarray], nd: int, method: str, alpha: float, beta: float, gamma: float) -> np.ndarray:
    """Per-voxel single-scale response of bright tubes."""
    return _combine(*_terms(comps, nd, method, alpha, beta), gamma)


def _refine(x: np.ndarray, y0: np.ndarray, y1: np.ndarray, y2: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Vertex of the parabola through ``(x[k-1], y0), (x[k], y1), (x[k+1], y2)``, clamped to
    ``[x[k-1], x[k+1]]``; ``x[k]`` where a neighbour is missing (NaN) or the fit is flat."""
    out = x[k].astype(np.float64)
    inner = (k > 0) & (k < len(x) - 1) & np.isfinite(y0) & np.isfinite(y2)
    if not inner.any():
        return out
    kk = k[inner]
    xa, xb, xc = x[kk - 1], x[kk], x[kk + 1]
    a, b, c = y0[inner].astype(np.float64), y1[inner].astype(np.float64), y2[inner].astype(np.float64)
    num = (xb - xa) ** 2 * (b - c) - (xb - xc) ** 2 * (b - a)
    den = (xb - xa) * (b - c) - (xb - xc) * (b - a)
    with np.errstate(divide="ignore", invalid="ignore"):
        xv = np.where(den > 0, xb - 0.5 * num / den, xb)
    out[inner] = np.clip(xv, xa, xc)
    return out


def vesselness_filter(
    image: object,
    sigmas: object,
    *,
    bright: bool = True,
    spacing: object = None,
    method: Literal["frangi", "sato"] = "frangi",
    alpha: float = 0.5,
    beta: float = 0.5,
    gamma: float | None = None,
    progress: Callable[[float], None] | None = None,
) -> Vesselness:
    """The former geodesia.metrics.vesselness_filter (scipy.ndimage filters, numpy eigenvalues)."""
    img, spc = as_image(image, spacing, dtype=np.float32)
    sig = as_scales("sigmas", sigmas)
    if method not in ("frangi", "sato"):
        raise ValueError(f"method: expected 'frangi' or 'sato', got {method!r}")
    if not isinstance(bright, bool | np.bool_):
        raise TypeError(f"bright: expected a bool, got {type(bright).__name__}")
    a = as_positive("alpha", alpha)
    b = as_positive("beta", beta)
    report = check_progress(progress)
    if float(img.min()) == float(img.max()):  # no structure: skip round-off responses
        zero = np.zeros(img.shape)
        if report:
            report(1.0)
        return Vesselness(np.zeros(img.shape, dtype=np.float32), zero, zero.copy())
    if not bright:
        img = -img
    auto_gamma = gamma is None and method == "frangi"
    # Frangi's automatic gamma needs the largest Hessian norm over all scales first. The
    # gamma-free terms of every scale are kept (2 float32 volumes per scale) when that
    # fits in _KEEP_BYTES, so the Hessians are computed once; otherwise a first pass over
    # the scales finds gamma and a second one computes the responses.
    keep = auto_gamma and 2 * 4 * img.size * len(sig) <= _KEEP_BYTES
    tick = _ticker(report, (2 if auto_gamma and not keep else 1) * len(sig))
    kept: list[tuple[np.ndarray, np.ndarray | None]] | None = [] if keep else None
    g = 1.0 if gamma is None or method == "sato" else as_positive("gamma", gamma)
    if auto_gamma:
        g = _auto_gamma(img, sig, spc, method, a, b, kept, tick)
    responses = _responses(img, sig, spc, method, a, b, g, kept, tick)
    best, scale = _best_scale(sig, responses, img.size)
    shape = img.shape
    return Vesselness(best.reshape(shape), scale.reshape(shape), (RADIUS_FACTOR[img.ndim] * scale).reshape(shape))


def _ticker(report: Callable[[float], None] | None, steps: int) -> Callable[[], None]:
    """A callable that counts one step done and reports the fraction done, if asked."""
    done = 0

    def tick() -> None:
        nonlocal done
        done += 1
        if report:
            report(done / steps)

    return tick


def _auto_gamma(
    img: np.ndarray,
    sig: np.ndarray,
    spc: Sequence[float],
    method: str,
    alpha: float,
    beta: float,
    kept: list | None,
    tick: Callable[[], None],
) -> float:
    """Frangi's default gamma, half the largest Hessian norm over the grid and the scales;
    the gamma-free terms of each scale are appended to ``kept`` unless it is None."""
    nd = img.ndim
    smax = 0.0
    for s in sig:
        comps = _hessian_components(img, float(s), spc)
        if kept is not None:
            kept.append(_terms(comps, nd, method, alpha, beta))
            smax = max(smax, float(np.sqrt(kept[-1][1].max())))
        else:
            smax = max(smax, _max_norm(comps, nd))
        del comps
        tick()
    return smax / 2 if smax > 0 else 1.0


def _responses(
    img: np.ndarray,
    sig: np.ndarray,
    spc: Sequence[float],
    method: str,
    alpha: float,
    beta: float,
    gamma: float,
    kept: list | None,
    tick: Callable[[], None],
) -> Iterator[np.ndarray]:
    """The flattened response at each scale in turn, from the kept terms (freed as they are
    used) or from the Hessians (one progress step each)."""
    for k, s in enumerate(sig):
        if kept is not None:
            yield _combine(*kept[k], gamma)
            kept[k] = (np.empty(0, np.float32), None)  # free as we go
        else:
            yield _response(_hessian_components(img, float(s), spc), img.ndim, method, alpha, beta, gamma)
            tick()


def _best_scale(sig: np.ndarray, responses: Iterable[np.ndarray], n: int) -> tuple[np.ndarray, np.ndarray]:
    """The best response per voxel over the scales and its scale, refined on ``log(sigma)``
    between the neighbouring scales' responses (0 where no scale responds)."""
    best = np.zeros(n, dtype=np.float32)
    k_best = np.zeros(n, dtype=np.int32)
    before = np.full(n, np.nan, dtype=np.float32)
    after = np.full(n, np.nan, dtype=np.float32)
    prev: np.ndarray | None = None
    for k, v in enumerate(responses):
        if prev is not None:
            just = k_best == k - 1
            after[just] = v[just]
        up = v > best
        best[up] = v[up]
        k_best[up] = k
        after[up] = np.nan
        before[up] = np.nan if prev is None else prev[up]
        prev = v
    del prev
    logsig = np.log(sig)
    scale = np.exp(_refine(logsig, before, best, after, k_best))
    scale[best <= 0] = 0.0
    return best, scale
