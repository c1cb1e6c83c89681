"""Multiscale Hessian vesselness (Frangi, Sato) as a filter and as a geodesic cost with radii.

The Hessian at scale ``sigma`` (physical units) comes from Gaussian derivatives computed
spacing-aware with the kernels of :func:`scipy.ndimage.gaussian_filter` (``sigma / spacing``
samples per axis, truncated at 5 of them, two first-order passes at ``sigma / sqrt(2)``, as
scikit-image's ``hessian_matrix(use_gaussian_derivatives=True)``), scale-normalised by
``sigma**2`` (Lindeberg's gamma = 2), so responses at different scales compare and the best
scale tracks the vessel radius. The native core (``geodesia.metrics._hessian``) filters in
float32 on all cores and fuses the closed-form eigenvalues, the response and the running
best scale into one pass per scale, so memory stays at a few volumes whatever the number of
scales.

Radius calibration (``radius = c * sigma_best``): for a solid bar of half-width ``r`` in
2-D the scale-normalised second derivative across it at the centre is
``sigma**2 f'' = -2 t phi(t)``, ``t = r / sigma``, maximal at ``sigma = r``: ``c = 1``.
For a solid cylinder of radius ``r`` in 3-D (disk cross-section), the two cross-section
eigenvalues at the axis are half the Laplacian of the blurred disk,
``sigma**2 Delta = -2 u exp(-u)``, ``u = r**2 / (2 sigma**2)``, maximal at
``sigma = r / sqrt(2)``: ``c = sqrt(2)``. The best scale is refined between the sampled
scales by a parabola through the three best responses on ``log(sigma)``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._validate import as_positive
from ..grid.metric import IsotropicMetric
from ._filters import (
    as_image,
    as_scales,
    check_progress,
    finish_cost,
)
from ._hessian import vesselness_maps
from .lazy import LazyVesselness
from .radii import RADIUS_FACTOR, default_sigmas

__all__ = ["Vesselness", "vesselness", "vesselness_filter"]

@dataclass(frozen=True, repr=False)
class Vesselness:
    """Result of :func:`vesselness_filter`.

    Attributes
    ----------
    response : ndarray of float32
        Best response over the scales (Frangi: in ``[0, 1)``; Sato: scale-normalised
        eigenvalue magnitude, image units). 0 where no scale responds.
    scale : ndarray of float64
        Physical scale ``sigma`` of the best response, refined between sampled scales;
        0 where the response is 0.
    radius : ndarray of float64
        Estimated vessel radius in physical units, ``RADIUS_FACTOR[ndim] * scale``.
    """

    response: np.ndarray
    scale: np.ndarray
    radius: np.ndarray

    def __repr__(self) -> str:
        on = self.response > 0
        scales = f"{float(self.scale[on].min()):.3g}..{float(self.scale[on].max()):.3g}" if on.any() else "none"
        return f"Vesselness(shape={self.response.shape}, max_response={float(self.response.max()):.3g}, scales={scales})"


def vesselness_filter(
    image: object,
    sigmas: object = None,
    *,
    bright: bool = True,
    spacing: object = None,
    method: Literal["frangi", "sato"] = "frangi",
    alpha: float = 0.5,
    beta: float = 0.5,
    gamma: float | None = None,
    progress: Callable[[float], None] | None = None,
) -> Vesselness:
    """Multiscale Hessian vesselness of a 2-D image or 3-D volume, with best scale and radius.

    Parameters
    ----------
    image : array_like, 2-D or 3-D
        Image or volume in numpy axis order; NaN or infinite values are errors.
    sigmas : float or sequence of float
        Scales (Gaussian standard deviations) in physical units, e.g. ``(1, 2, 4)`` mm;
        ``None`` (the default): :func:`default_sigmas`, the scales of the radii
        :data:`DEFAULT_RADII` (1 to 8): ``(1, 2, 4, 8)`` in 2-D, ``(1, 2, 4, 8) / sqrt(2)`` in 3-D.
        Sampling them geometrically suits the log-scale refinement. Radii between
        ``RADIUS_FACTOR[ndim] * min(sigmas)`` and ``... * max(sigmas)`` are measured.
    bright : bool
        Bright vessels on a dark background (True, e.g. CT angiography) or dark ones (False,
        e.g. fundus photographs).
    spacing : float or sequence of float, optional
        Physical voxel spacing per axis (numpy order), default 1.
    method : {"frangi", "sato"}
        Frangi et al. (1998): with ``|l1| <= |l2| (<= |l3|)`` the scale-normalised Hessian
        eigenvalues, ``Ra = |l2| / |l3|``, ``Rb = |l1| / sqrt(|l2 l3|)`` (2-D:
        ``|l1| / |l2|``), ``S = sqrt(sum l_i**2)``,
        ``V = (1 - exp(-Ra**2 / 2 alpha**2)) exp(-Rb**2 / 2 beta**2) (1 - exp(-S**2 / 2 gamma**2))``
        (no ``Ra`` factor in 2-D), and 0 unless ``l2 (, l3) < 0`` (bright). Sato et al.
        (1998), as scikit-image: the geometric mean of ``|l2| (, |l3|)``, 0 unless they are
        negative (bright).
    alpha, beta : float
        Frangi's plate (3-D only) and blob sensitivities (Frangi only; Sato ignores
        ``alpha``, ``beta`` and ``gamma``).
    gamma : float, optional
        Frangi's structuredness ``c``. Default: half the largest Hessian norm ``S`` over
        the grid and all scales (Frangi's advice). The gamma-free terms of every scale are
        kept meanwhile (8 bytes per voxel and scale, up to 1 GiB); beyond that a second
        pass over the scales recomputes the Hessians (pass a value to skip it). Unlike scikit-image, which takes it from the first scale
        of un-normalised Hessians, this is in scale-normalised units.
    progress : callable, optional
        Called with the fraction done after each scale (each pass).

    Returns
    -------
    Vesselness
        ``response`` (float32), ``scale`` and ``radius`` (physical units, float64).

    Notes
    -----
    Internally float32, one scale at a time, on all cores: while filtering, memory holds
    about 9 float32 volumes whatever the number of scales (the image, three partly filtered
    copies, the running best response, its scale index, its neighbours' responses and the
    previous scale's), plus the two float64 output maps (and, for the automatic ``gamma``,
    the kept terms). Eigenvalues use the closed-form (trigonometric) solution in float64 (in
    3-D with polynomial cosine, sine and exponential, vectorised: within 2e-14 of the library
    functions' result). Results equal the former scipy.ndimage path's to float32 round-off
    (same kernels, float32 sums).
    ``benchmarks/RESULTS_filters.md`` times a 160^3 volume against SimpleITK and
    scikit-image.

    The radius is ``RADIUS_FACTOR[ndim] * scale``, with ``RADIUS_FACTOR = {2: 1, 3: sqrt(2)}``
    derived for solid bars (2-D) and solid cylinders (3-D) (see the module notes). Measured
    on partial-volume bars and cylinders centred on a voxel, radii 1.5 to 6 voxels,
    isotropic and anisotropic spacing, sharp or blurred by half a voxel, the error is at
    most 7 % (1 to 3 % from 3 voxels up); a bar centred between two voxels reads up to
    26 % high at radius 1.5 (9 % at radius 2). A constant image gives a zero response, ``scale`` and
    ``radius`` everywhere.

    Examples
    --------
    >>> import numpy as np
    >>> yy, xx = np.mgrid[:41, :41]
    >>> img = (np.abs(xx - 20) <= 3).astype(float)          # a bright bar, radius ~3.5 px
    >>> v = vesselness_filter(img, sigmas=[1, 2, 3, 4, 6])
    >>> round(float(v.radius[20, 20]), 1)
    3.5
    >>> bool(v.response[20, 20] > 10 * v.response[20, 5])
    True
    """
    img, spc = as_image(image, spacing, dtype=np.float32)
    sig = as_scales("sigmas", default_sigmas(img.ndim) if sigmas is None else sigmas)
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
    g = None if gamma is None or method == "sato" else as_positive("gamma", gamma)
    best, scale, _ = vesselness_maps(img, sig, spc, method, a, b, g, report)
    shape = img.shape
    return Vesselness(best.reshape(shape), scale.reshape(shape), (RADIUS_FACTOR[img.ndim] * scale).reshape(shape))


def vesselness(
    image: object,
    sigmas: object = None,
    *,
    bright: bool = True,
    spacing: object = None,
    origin: object = None,
    method: Literal["frangi", "sato"] = "frangi",
    alpha: float = 0.5,
    beta: float = 0.5,
    gamma: float | None = None,
    eps: float = 1e-2,
    p: float = 1.0,
    vmax: float | None = None,
    lazy: bool = False,
    progress: Callable[[float], None] | None = None,
) -> IsotropicMetric | LazyVesselness:
    """Vessel-following cost ``W = 1 / (eps + V)**p`` with the vessel radius attached.

    ``V`` is :func:`vesselness_filter`'s response divided by its maximum ``vmax`` (so in
    ``[0, 1]``): travel is cheapest (``W = 1 / (1 + eps)**p``) on the strongest vessel
    and costs ``eps**-p`` in the background, a contrast of about ``(1 / eps)**p``.

    Parameters
    ----------
    image, sigmas, bright, spacing, method, alpha, beta, gamma, progress
        As for :func:`vesselness_filter`.
    origin : sequence of float, optional
        Physical position of index (0, ..., 0), carried by the metric.
    eps : float
        Floor added to ``V`` (> 0); it bounds the cost at ``eps**-p``.
    p : float
        Exponent (> 0): larger values make geodesics stick to vessels more tightly. The
        defaults' contrast ``(1 / eps)**p = 100`` traced best on the HRF fundus photographs
        (``benchmarks/RESULTS_trace_defaults.md``): ``p`` = 1, 2 or 3 at that contrast
        trace alike, and a higher one (``p=2, eps=1e-2``) leaves the vessels slightly more.
    vmax : float, optional
        The response that maps to ``V = 1`` (larger ones count as ``vmax``); default: the
        largest response over the image.
    lazy : bool
        Return a :class:`~geodesia.metrics.LazyVesselness` instead: the same cost of a
        chunked volume (zarr, dask, memmap), never read whole, filtered tile by tile where
        :func:`~geodesia.minimal_path` goes (``gamma`` and ``vmax`` then default to the first
        box's; ``progress`` is not used).

    Returns
    -------
    IsotropicMetric or LazyVesselness
        The cost on the image's grid, carrying ``spacing``, ``origin``, ``radius_limit``
        (``RADIUS_FACTOR[ndim] * max(sigmas)``, where radii clamp; with two scales or more) and ``radius``
        (:attr:`~geodesia.metrics.IsotropicMetric.radius`, physical units, 0 where
        ``V = 0``). A constant image gives the uniform cost ``eps**-p``.

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> yy, xx = np.mgrid[:40, :60]
    >>> img = np.exp(-((yy - 20 - 0.2 * (xx - 30)) ** 2) / 8.0)     # an oblique bright vessel
    >>> metric = vesselness(img, sigmas=[1, 2, 4], spacing=0.5)
    >>> metric.spacing, metric.radius.shape
    ((0.5, 0.5), (40, 60))
    >>> front = geodesia.march(metric, [[14, 0]])
    >>> bool(front.distance[26, 59] < front.distance[6, 59])        # along beats across
    True
    """
    if not isinstance(lazy, bool | np.bool_):
        raise TypeError(f"lazy: expected a bool, got {type(lazy).__name__}")
    if lazy:
        return LazyVesselness(image, sigmas, bright=bright, spacing=spacing, origin=origin, method=method, alpha=alpha,
                              beta=beta, gamma=gamma, vmax=vmax, eps=eps, p=p)  # fmt: skip
    e = as_positive("eps", eps)
    q = as_positive("p", p)
    top = None if vmax is None else as_positive("vmax", vmax)
    v = vesselness_filter(
        image, sigmas, bright=bright, spacing=spacing, method=method, alpha=alpha, beta=beta, gamma=gamma, progress=progress
    )
    r = v.response.astype(np.float64)
    top = float(r.max()) if top is None else top
    if top > 0:
        r /= top
        np.minimum(r, 1.0, out=r)
    with np.errstate(over="ignore", under="ignore"):
        cost = finish_cost((e + r) ** -q)
    sig = as_scales("sigmas", default_sigmas(v.radius.ndim) if sigmas is None else sigmas)
    limit = RADIUS_FACTOR[v.radius.ndim] * float(sig.max()) if len(sig) > 1 else None  # radii clamp there
    return IsotropicMetric(cost, spacing=spacing, origin=origin).with_radius(v.radius, limit=limit)
