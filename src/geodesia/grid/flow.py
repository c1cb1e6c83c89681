"""The upwind geodesic flow of a solved front, at the grid points.

For a metric with dual ``D`` (``D = I / W^2`` for an isotropic cost, ``H^-1`` for a tensor
field), geodesics run along ``V = D grad u`` (not along ``grad u`` when the metric is
anisotropic). It is computed here from the same upwind differences as the scheme: for a
Riemannian metric from the active terms of the Selling stencil,
``V = sum_i rho_i max(0, u(x) - u(x - s_i v_i)) s_i v_i`` in index coordinates, so a path
descends with ``dx/dt = -V(x)`` in index space. The backtracking of the core
(``backtrack.hpp``) builds the same field itself, between grid points; this function is
for looking at it (streamlines, quiver plots) and for tests.
"""

from __future__ import annotations

import numpy as np

from .front import Front
from .metric import IsotropicMetric
from .riemannian import RiemannianMetric

__all__ = ["geodesic_flow"]


def _shifted(u: np.ndarray, offsets: np.ndarray, sign: int) -> np.ndarray:
    """u(x + sign * offset(x)) per point, +inf outside the grid."""
    shape = np.asarray(u.shape)
    idx = np.indices(u.shape).reshape(u.ndim, -1).T
    tgt = idx + sign * offsets.reshape(-1, u.ndim)
    inside = np.all((tgt >= 0) & (tgt < shape), axis=1)
    out = np.full(len(idx), np.inf)
    out[inside] = u[tuple(tgt[inside].T)]
    return out.reshape(u.shape)


def geodesic_flow(front: Front) -> np.ndarray:
    """Upwind geodesic flow ``V = D grad u`` at every point, in index coordinates.

    Parameters
    ----------
    front : Front
        A solved front (isotropic cost or Riemannian metric).

    Returns
    -------
    ndarray, shape grid_shape + (ndim,)
        ``V`` per point (0 where the distance is not finite or at local minima such as the
        seeds). Paths descend along ``-V``.

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> f = geodesia.march(np.ones((5, 7)), [[2, 0]])
    >>> v = geodesic_flow(f)
    >>> bool(v[2, 4, 1] > 0 and abs(v[2, 4, 0]) < 1e-12)
    True
    """
    u = np.where(np.isfinite(front.distance), front.distance, np.inf)
    ndim = u.ndim
    flow = np.zeros(u.shape + (ndim,))
    m = front.metric
    if isinstance(m, RiemannianMetric):
        rho, offsets = m.stencils()
        for k in range(rho.shape[-1]):
            v = offsets[..., k, :]
            delta, sign = _upwind(u, v)
            flow += (rho[..., k] * delta * sign)[..., None] * v
    elif isinstance(m, IsotropicMetric):
        h = np.asarray(m.spacing)
        inv_w2 = 1.0 / m.cost**2  # 0 on walls (inf cost)
        for k in range(ndim):
            e = np.zeros(u.shape + (ndim,), dtype=np.int64)
            e[..., k] = 1
            delta, sign = _upwind(u, e)
            flow[..., k] = inv_w2 * sign * delta / h[k] ** 2  # D_idx = I / (W^2 h_k^2)
    else:  # pragma: no cover - Front only holds these metrics
        raise TypeError(f"front: unsupported metric {type(m).__name__}")
    flow[~np.isfinite(front.distance)] = 0
    return flow


def _upwind(u: np.ndarray, offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Upwind difference along +-offsets: max(0, u(x) - u(x - v), u(x) - u(x + v)), and
    the sign s of the side used (+1: x - v is upwind)."""
    with np.errstate(invalid="ignore"):
        dm = np.nan_to_num(u - _shifted(u, offsets, -1), nan=0, posinf=0, neginf=0)
        dp = np.nan_to_num(u - _shifted(u, offsets, +1), nan=0, posinf=0, neginf=0)
    return np.maximum(np.maximum(dm, dp), 0), np.where(dm >= dp, 1.0, -1.0)
