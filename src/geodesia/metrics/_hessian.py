"""The multiscale Hessian vesselness on the native core (internal): float32 Gaussian
derivatives (scipy's truncated kernels, ``truncate=5``, ``mode="reflect"``), closed-form
eigenvalues and the Frangi / Sato responses fused per scale on all cores, with the GIL
released (``geodesia._core.vesselness_scale``, ``src/cpp/filters.hpp``).

Per scale the core keeps three float32 scratch volumes (the axis-0 passes) and folds the
response into the running best (best response, its scale index, the neighbouring scales'
responses and the previous scale's response): no per-scale Hessian volume. Results equal
the scipy path's (:func:`~geodesia.metrics._filters.gaussian_hessian` with
``sym_eigvals``) to float32 round-off: the kernels are the same, the sums are float32.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from .. import _core
from ._filters import axis_sigmas

__all__ = ["KEEP_BYTES", "vesselness_maps"]

#: Frangi's automatic gamma: the gamma-free terms of every scale are kept (8 bytes per voxel
#: and scale) up to this many bytes, sparing a second pass over the scales.
KEEP_BYTES = 1 << 30


_NO_BEST: dict[str, None] = {"best": None, "kbest": None, "before": None, "after": None, "prev": None}


class _Best:
    """The running best over the scales, as the core updates it in place."""

    def __init__(self, shape: tuple[int, ...]) -> None:
        self.best = np.zeros(shape, dtype=np.float32)
        self.kbest = np.zeros(shape, dtype=np.int32)
        self.before = np.full(shape, np.nan, dtype=np.float32)
        self.after = np.full(shape, np.nan, dtype=np.float32)
        self.prev = np.zeros(shape, dtype=np.float32)

    def arrays(self) -> dict[str, np.ndarray]:
        return {"best": self.best, "kbest": self.kbest, "before": self.before, "after": self.after, "prev": self.prev}


def vesselness_maps(
    img: np.ndarray,
    sigmas: np.ndarray,
    spacing: Sequence[float],
    method: str,
    alpha: float,
    beta: float,
    gamma: float | None,
    report: Callable[[float], None] | None,
) -> tuple[np.ndarray, np.ndarray, float]:
    """The best response (float32) over ``sigmas``, its refined scale (float64, 0 where
    the response is 0) of bright tubes in ``img`` (a C-contiguous float32 array), and the
    gamma used (Frangi; ``gamma=None``: half the largest Hessian norm over the grid and
    scales)."""
    for s in sigmas:
        axis_sigmas(float(s), spacing, img.shape)  # ValueError naming sigma
    sato = method == "sato"
    auto = gamma is None and not sato
    keep = auto and 8 * img.size * len(sigmas) <= KEEP_BYTES
    steps = (2 if auto and not keep else 1) * len(sigmas)
    done = 0

    def tick() -> None:
        nonlocal done
        done += 1
        if report:
            report(done / steps)

    spc = np.asarray(spacing, dtype=np.float64)
    common = {"image": img, "spacing": spc, "sato": sato, "alpha": float(alpha), "beta": float(beta)}
    common["scratch"] = np.empty(3 * img.size, dtype=np.float32)  # the core's partly filtered copies, over the scales
    state = _Best(img.shape)
    g = 1.0 if gamma is None or sato else float(gamma)
    kept: list[tuple[np.ndarray, np.ndarray]] = []
    if auto:
        smax2 = 0.0
        for k, s in enumerate(sigmas):
            terms = (np.empty_like(img), np.empty_like(img)) if keep else (None, None)
            m = _core.vesselness_scale(**common, sigma=float(s), gamma=1.0, k=k, first=terms[0], s2=terms[1], **_NO_BEST)
            smax2 = max(smax2, m)
            if keep:
                kept.append(terms)  # type: ignore[arg-type]
            tick()
        smax = math.sqrt(smax2)
        g = smax / 2 if smax > 0 else 1.0
    if keep:  # all scales at once, chunk by chunk (the running best stays in cache)
        del common["scratch"]  # freed before the update, as before
        _core.vesselness_update(first=[t[0] for t in kept], s2=[t[1] for t in kept], gamma=g, sato=sato, **state.arrays())
        kept.clear()
    else:
        for k, s in enumerate(sigmas):
            _core.vesselness_scale(**common, sigma=float(s), gamma=g, k=k, first=None, s2=None, **state.arrays())
            tick()
        del common["scratch"]  # freed before the outputs, as before
    del state.prev
    scale = np.empty(img.shape, dtype=np.float64)
    _core.vesselness_refine(
        logsig=np.log(np.asarray(sigmas, dtype=np.float64)),
        best=state.best,
        kbest=state.kbest,
        before=state.before,
        after=state.after,
        scale=scale,
    )
    return state.best, scale, g
