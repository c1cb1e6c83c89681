"""Textured shapes: a weighted metric ``W(x)`` inside the mask from the image itself.

Fronts slow down across the picture's edges (drawn lines, creases, the boundaries between
painted regions) and optionally where the intensity departs from the shape's typical
value, so that the geodesic statistics see the texture as well as the outline (the course's
"perspective" example: distances inside a figure measured with a metric from its image).
"""

from __future__ import annotations

import numpy as np

from .._validate import as_numeric, as_positive
from ..metrics.image import gradient_cost
from .masks import as_shape_mask

__all__ = ["texture_cost"]


def texture_cost(
    image: object, mask: object, *, edge_weight: float = 4.0, intensity_weight: float = 0.0, sigma: float = 1.0
) -> np.ndarray:
    """``W = 1 + edge_weight * g + intensity_weight * |f - median|`` inside the mask.

    ``g`` is the smoothed gradient magnitude (:func:`geodesia.metrics.gradient_cost`),
    divided by its maximum inside the mask; ``f`` is the image rescaled to [0, 1] inside the
    mask, and ``median`` its median there. Outside the mask ``W = 1`` (the mask is the
    domain anyway).

    Parameters
    ----------
    image : array_like, 2-D
        Grey values, the mask's shape.
    mask : array_like of bool
    edge_weight, intensity_weight : float
        Weights (>= 0) of the two terms.
    sigma : float
        Gaussian scale of the gradient, in pixels (> 0).

    Returns
    -------
    ndarray, the image's shape
        Costs >= 1, for :func:`shape_geodesics` (``cost=``).

    Examples
    --------
    >>> m = np.ones((20, 20), bool)
    >>> img = np.zeros((20, 20)); img[:, 10:] = 1.0       # a painted edge down the middle
    >>> W = texture_cost(img, m)
    >>> bool(W[5, 10] > 4 * W[5, 2]), round(float(W[5, 2]), 6)
    (True, 1.0)
    """
    m = as_shape_mask(mask)
    f = as_numeric("image", image).astype(np.float64)
    if f.shape != m.shape:
        raise ValueError(f"image: shape {f.shape} does not match the mask's {m.shape}")
    if not np.isfinite(f).all():
        raise ValueError("image: values must be finite")
    a = as_positive("edge_weight", edge_weight, allow_zero=True)
    b = as_positive("intensity_weight", intensity_weight, allow_zero=True)
    s = as_positive("sigma", sigma)
    lo, hi = float(f[m].min()), float(f[m].max())
    f01 = np.clip((f - lo) / (hi - lo), 0.0, 1.0) if hi > lo else np.zeros_like(f)
    g = gradient_cost(f01, s, p=1.0, eps=1e-12, normalize=False).cost
    g_in = float(g[m].max())
    g = np.where(m, g / g_in, 0.0) if g_in > 1e-9 else np.zeros_like(g)
    w = 1.0 + a * g + b * np.abs(f01 - float(np.median(f01[m])))
    return np.where(m, w, 1.0)
