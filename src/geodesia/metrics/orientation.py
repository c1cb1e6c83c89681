"""Riemannian metrics from the structure tensor: geodesics that follow (or cross) edges.

``T = G_rho * (grad f_sigma grad f_sigma^T)`` (Gaussian derivatives at the physical scale
``sigma``, each entry then smoothed at the physical scale ``rho``) has eigenvalues
``l_1 >= ... >= l_d >= 0`` with eigenvectors ``e_i``: ``e_1`` points across edges, ``e_d``
along them (2-D), along a vessel or within a sheet (3-D). Its eigenvalues are remapped to
a metric whose anisotropy grows with how oriented the neighbourhood is.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from .._validate import as_positive
from ..grid.metric import IsotropicMetric
from ..grid.riemannian import RiemannianMetric
from ._filters import (
    as_image,
    gaussian_gradient,
    gaussian_smooth,
    rescale01,
)

__all__ = ["structure_tensor", "structure_tensor_metric"]

_CHUNK = 1 << 17


def structure_tensor(image: object, sigma: float, rho: float, *, spacing: object = None) -> np.ndarray:
    """The smoothed structure tensor ``T = G_rho * (grad f_sigma grad f_sigma^T)``.

    Parameters
    ----------
    image : array_like, 2-D or 3-D
    sigma : float
        Physical scale of the Gaussian derivatives (noise scale), > 0.
    rho : float
        Physical integration scale (size of the neighbourhood whose orientation is
        measured), > 0.
    spacing : optional
        Physical spacing per axis (numpy order); the gradient is physical.

    Returns
    -------
    ndarray, shape image.shape + (d, d)
        Symmetric positive semi-definite tensors in physical coordinates (numpy order).

    Examples
    --------
    >>> import numpy as np
    >>> img = np.tile(np.arange(20.0), (6, 1))                # f = x: gradient (0, 1)
    >>> structure_tensor(img, 1.0, 1.0)[3, 10].round(3).tolist()
    [[0.0, 0.0], [0.0, 1.0]]
    """
    f, spc = as_image(image, spacing)
    s = as_positive("sigma", sigma)
    r = as_positive("rho", rho)
    return _tensor(f, s, r, spc)


def _tensor(f: np.ndarray, sigma: float, rho: float, spacing: tuple[float, ...]) -> np.ndarray:
    d = f.ndim
    g = gaussian_gradient(f, sigma, spacing)
    t = np.empty((*f.shape, d, d))
    for i in range(d):
        for j in range(i, d):
            t[..., i, j] = gaussian_smooth(g[i] * g[j], rho, spacing)
            t[..., j, i] = t[..., i, j]
    return t


def structure_tensor_metric(
    image: object,
    sigma: float,
    rho: float,
    *,
    alpha: float = 10.0,
    mode: Literal["follow", "cross"] = "follow",
    cost: object = None,
    spacing: object = None,
    origin: object = None,
) -> RiemannianMetric:
    """Anisotropic metric along (``"follow"``) or across (``"cross"``) the local orientation.

    With ``l_1 >= ... >= l_d`` the eigenvalues of :func:`structure_tensor` (of the image
    rescaled to ``[0, 1]``) and ``e_i`` its eigenvectors,

    * coherence ``c = (l_1 - l_d) / (l_1 + l_d)`` in ``[0, 1]`` (the course's
      ``(l_1 - l_2) / (l_1 + l_2)`` in 2-D; the same extreme-eigenvalue ratio in 3-D, near 1
      on edges, sheets and tubes alike), 0 where the gradient vanishes;
    * anisotropy ``kappa = alpha**c``, from 1 (isotropic) to ``alpha``;
    * relative position ``t_i = (l_i - l_d) / (l_1 - l_d)`` in ``[0, 1]`` (``t_1 = 1``,
      ``t_d = 0``);
    * ``H = W**2 sum_i kappa**(s_i) e_i e_i^T`` with ``s_i = 2 t_i - 1`` for
      ``"follow"`` and ``s_i = 1 - 2 t_i`` for ``"cross"``.

    So ``sqrt(lmax(H) / lmin(H)) = kappa`` exactly, and ``det H = W**(2d)`` in 2-D
    (``kappa`` and ``1 / kappa``): in ``"follow"`` mode a unit step along an edge (2-D) or
    a tube (3-D, the ``e_3`` direction) costs ``W / sqrt(kappa)`` and across it
    ``W sqrt(kappa)``; in 3-D the middle direction interpolates (``t_2`` near 1 for a tube,
    so both cross-section directions are expensive; near 0 for a sheet, so both in-plane
    directions are cheap). ``"cross"`` swaps the roles (geodesics cross edges, e.g. to
    connect the two sides of a membrane).

    Parameters
    ----------
    image : array_like, 2-D or 3-D
    sigma, rho : float
        Derivative and integration scales in physical units (> 0).
    alpha : float
        Largest anisotropy ``sqrt(lmax / lmin)`` (>= 1), reached at coherence 1. Selling
        stencils grow to offsets of about ``alpha`` grid steps, so values of 5 to 50 are
        typical.
    mode : {"follow", "cross"}
    cost : array_like or IsotropicMetric, optional
        A base isotropic cost ``W > 0`` of the image's shape (e.g. from
        :func:`intensity_cost`); the tensors are multiplied by ``W**2``. Default 1.
    spacing, origin : optional
        Grid geometry carried by the metric.

    Returns
    -------
    RiemannianMetric
        Tensors in physical coordinates; ``max_anisotropy`` is set to admit ``alpha``. A
        constant image gives the isotropic metric ``W**2 I``.

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> yy, xx = np.mgrid[:30, :30]
    >>> img = np.sin(0.8 * xx)                                   # vertical stripes
    >>> m = structure_tensor_metric(img, 1.0, 2.0, alpha=5.0)
    >>> m.tensors[15, 15].round(2).tolist()                      # cheap along axis 0
    [[0.2, 0.0], [0.0, 5.0]]
    >>> d = geodesia.march(m, [[15, 15]]).distance
    >>> bool(d[25, 15] < d[15, 25])
    True
    """
    f, spc = as_image(image, spacing)
    s = as_positive("sigma", sigma)
    r = as_positive("rho", rho)
    a = as_positive("alpha", alpha)
    if a < 1:
        raise ValueError(f"alpha: the largest anisotropy must be >= 1, got {alpha!r}")
    if mode not in ("follow", "cross"):
        raise ValueError(f"mode: expected 'follow' or 'cross', got {mode!r}")
    w = _base_cost(cost, f.shape)
    f, _, _ = rescale01(f)
    t = _tensor(f, s, r, spc)
    d = f.ndim
    flat = t.reshape(-1, d, d)
    tiny = 1e-12 * max(float(np.trace(flat, axis1=1, axis2=2).max()), 1e-300)
    sign = 1.0 if mode == "follow" else -1.0
    loga = math.log(a)
    for lo in range(0, len(flat), _CHUNK):
        blk = flat[lo : lo + _CHUNK]
        lam, vec = np.linalg.eigh(blk)  # ascending: lam[:, -1] = l_1, lam[:, 0] = l_d
        lam = np.maximum(lam, 0.0)
        top, bot = lam[:, -1:], lam[:, :1]
        spread = top - bot
        with np.errstate(divide="ignore", invalid="ignore"):
            coh = np.where(top + bot > tiny, spread / (top + bot), 0.0)
            rel = np.where(spread > tiny, (lam - bot) / spread, 0.0)
        mu = np.exp(sign * (2 * rel - 1) * coh * loga)  # kappa ** s_i, kappa = alpha ** c
        blk[...] = np.einsum("nik,nk,njk->nij", vec, mu, vec)
    if w is not None:
        t *= (w * w)[..., None, None]
    t = 0.5 * (t + np.swapaxes(t, -1, -2))
    return RiemannianMetric(t, spacing=spc, origin=origin, max_anisotropy=max(1e3, 2 * a))


def _base_cost(cost: object, shape: tuple[int, ...]) -> np.ndarray | None:
    if cost is None:
        return None
    arr = cost.cost if isinstance(cost, IsotropicMetric) else cost
    w, _ = as_image(arr, None, name="cost")
    if w.shape != shape:
        raise ValueError(f"cost: shape {w.shape} does not match image shape {shape}")
    bad = ~(w > 0)
    if bad.any():
        first = tuple(int(i) for i in np.unravel_index(int(np.flatnonzero(bad)[0]), shape))
        raise ValueError(f"cost: {int(bad.sum())} value(s) are not > 0, the first at index {first}")
    return w
