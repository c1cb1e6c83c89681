"""Isotropic costs computed from image values: intensity, gradient, background removal.

These are the metrics of Peyré's course ("Geodesic data processing"): a cost
``W(x) > 0`` with ``|grad u| = W``, so fronts are slow where ``W`` is large and minimal
paths prefer small ``W``. Every function returns an :class:`~geodesia.IsotropicMetric`
that carries the image's ``spacing`` (and ``origin``); scales ``sigma`` are physical.
"""

from __future__ import annotations

import math

import numpy as np

from .._validate import as_positive
from ..grid.metric import IsotropicMetric
from ._filters import (
    as_image,
    finish_cost,
    gaussian_gradient,
    gaussian_smooth,
    rescale01,
)

__all__ = ["background_removal_cost", "gradient_cost", "intensity_cost"]


def _as_real(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(f"{name}: expected a number, got {type(value).__name__}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return v


def intensity_cost(
    image: object,
    target: float | str | None = None,
    *,
    p: float = 1.0,
    eps: float = 1e-3,
    normalize: bool = True,
    spacing: object = None,
    origin: object = None,
) -> IsotropicMetric:
    """Cost from the distance of each value to a target intensity: ``W = eps + |f - c|**p``.

    Parameters
    ----------
    image : array_like, 2-D or 3-D
        Image or volume (numpy axis order).
    target : float, "max" or "min", optional
        The intensity ``c`` that is cheapest to travel through, in the image's own units.
        Default ``"max"``: bright structures (vessels in angiography, a bright road).
        ``"min"`` follows dark structures.
    p : float
        Exponent (> 0); larger values sharpen the contrast near ``c``.
    eps : float
        Floor of the cost (> 0): the cost where ``f = c``.
    normalize : bool
        Rescale the image (and ``c`` with it) to ``[0, 1]`` first, ``f <- (f - min) /
        (max - min)``, so that ``eps`` and ``p`` mean the same thing for any image:
        ``W`` then lies in ``[eps, eps + 1]``. Without it, ``|f - c|`` is in image units.
    spacing, origin : optional
        Grid geometry carried by the metric.

    Returns
    -------
    IsotropicMetric
        With ``normalize``, a constant image (nothing to rescale) gives the uniform cost
        ``eps``, whatever ``c``.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.array([[0.0, 5.0, 10.0]])
    >>> m = intensity_cost(img, eps=0.1)                    # target: the max, rescaled to 1
    >>> m.cost.round(2).tolist()
    [[1.1, 0.6, 0.1]]
    >>> intensity_cost(img, target="min", p=2, spacing=0.5).cost.round(2).tolist()
    [[0.0, 0.25, 1.0]]
    """
    f, spc = as_image(image, spacing)
    q = as_positive("p", p)
    e = as_positive("eps", eps)
    lo, hi = float(f.min()), float(f.max())
    if target is None or (isinstance(target, str) and target == "max"):
        c = hi
    elif isinstance(target, str) and target == "min":
        c = lo
    elif isinstance(target, str):
        raise ValueError(f"target: expected a number, 'max' or 'min', got {target!r}")
    else:
        c = _as_real("target", target)
    if normalize:
        f, lo, hi = rescale01(f)
        c = (c - lo) / (hi - lo) if hi > lo else 0.0
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        cost = e + np.abs(f - c) ** q
    return IsotropicMetric(finish_cost(cost), spacing=spc, origin=origin)


def gradient_cost(
    image: object,
    sigma: float,
    *,
    p: float = 1.0,
    eps: float = 1e-2,
    normalize: bool = True,
    spacing: object = None,
    origin: object = None,
) -> IsotropicMetric:
    """Cost from the smoothed gradient magnitude: ``W = (eps + |grad f_sigma|)**p``.

    ``f_sigma = G_sigma * f``; the gradient uses Gaussian derivatives at the physical
    scale ``sigma`` (:func:`scipy.ndimage.gaussian_filter`, ``sigma / spacing`` samples per
    axis) and is physical (image units per unit length).

    * ``p > 0`` (e.g. 1): **edge-avoiding**. Fronts slow down at edges, so geodesic
      Voronoi regions and distance thresholds stop at object boundaries (region
      segmentation by fast marching).
    * ``p < 0`` (e.g. -1): **edge-following**. Travel is cheap on edges (``W`` down to
      ``(eps + 1)**p``, up to ``eps**p`` in flat areas), so minimal paths trace contours
      (live-wire / intelligent scissors).

    Parameters
    ----------
    image : array_like, 2-D or 3-D
    sigma : float
        Gaussian scale in physical units (> 0).
    p : float
        Exponent, non-zero; its sign chooses the behaviour above.
    eps : float
        Offset (> 0); it bounds the cost of flat regions for ``p < 0``.
    normalize : bool
        Rescale the image to ``[0, 1]`` and divide ``|grad f_sigma|`` by its maximum, so it lies in ``[0, 1]`` whatever
        the image's units (a constant image has zero gradient and gives the uniform cost
        ``eps**p``). Without it, the magnitude is in image units per unit length.
    spacing, origin : optional
        Grid geometry carried by the metric.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((20, 20)); img[:, 10:] = 1.0            # a vertical edge
    >>> avoid = gradient_cost(img, 1.0, p=1)
    >>> follow = gradient_cost(img, 1.0, p=-1)
    >>> bool(avoid.cost[5, 10] > avoid.cost[5, 2]), bool(follow.cost[5, 10] < follow.cost[5, 2])
    (True, True)
    """
    f, spc = as_image(image, spacing)
    s = as_positive("sigma", sigma)
    q = _as_real("p", p)
    if q == 0:
        raise ValueError("p: must be non-zero (p > 0 avoids edges, p < 0 follows them)")
    e = as_positive("eps", eps)
    if normalize:
        f, _, _ = rescale01(f)  # a constant image becomes exactly 0: no round-off gradient
    with np.errstate(over="ignore", under="ignore", invalid="ignore", divide="ignore"):
        g2 = np.zeros_like(f)
        for g in gaussian_gradient(f, s, spc):
            g2 += g * g
        mag = np.sqrt(g2)
        if normalize:
            m = float(mag.max())
            mag = mag / m if m > 0 else np.zeros_like(mag)
        cost = (e + mag) ** q
    return IsotropicMetric(finish_cost(cost), spacing=spc, origin=origin)


def background_removal_cost(
    image: object,
    sigma: float,
    *,
    bright: bool = True,
    eps: float = 1e-2,
    p: float = 1.0,
    normalize: bool = True,
    spacing: object = None,
    origin: object = None,
) -> IsotropicMetric:
    """Vessel cost by background removal: ``W = (eps + max(f~, 0))**-p``.

    The course's vessel enhancement: ``f~ = G_sigma * f - f`` subtracts the image from its
    local mean at scale ``sigma`` (about the vessel width), which is positive on thin
    dark structures; for bright vessels on a dark background the sign is flipped,
    ``f~ = f - G_sigma * f``. Only the positive part is kept, so the background costs up to
    ``eps**-p`` and vessels down to about ``(eps + 1)**-p``.

    Parameters
    ----------
    image : array_like, 2-D or 3-D
    sigma : float
        Physical scale of the local mean (> 0), about the vessel width.
    bright : bool
        Bright vessels (True, angiography) or dark ones (False, fundus photographs).
    eps : float
        Offset (> 0), the cost floor's reciprocal.
    p : float
        Exponent (> 0).
    normalize : bool
        Rescale the image to ``[0, 1]`` first and divide ``max(f~, 0)`` by its maximum, so
        that it lies in ``[0, 1]`` (a constant image, or one without any vessel-like
        structure, gives the uniform cost ``eps**-p``).
    spacing, origin : optional
        Grid geometry carried by the metric.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.ones((21, 21)); img[:, 10] = 0.2                # a thin dark line
    >>> m = background_removal_cost(img, 2.0, bright=False)
    >>> bool(m.cost[10, 10] < 1.0 < 99.0 < m.cost[10, 3])
    True
    """
    f, spc = as_image(image, spacing)
    s = as_positive("sigma", sigma)
    if not isinstance(bright, bool | np.bool_):
        raise TypeError(f"bright: expected a bool, got {type(bright).__name__}")
    e = as_positive("eps", eps)
    q = as_positive("p", p)
    if normalize:
        f, _, _ = rescale01(f)
    smooth = gaussian_smooth(f, s, spc)
    ft = f - smooth if bright else smooth - f
    ft = np.maximum(ft, 0.0)
    if normalize:
        m = float(ft.max())
        ft = ft / m if m > 0 else np.zeros_like(ft)
    with np.errstate(over="ignore", under="ignore", invalid="ignore", divide="ignore"):
        cost = (e + ft) ** -q
    return IsotropicMetric(finish_cost(cost), spacing=spc, origin=origin)
