"""Closed-form solutions of the isotropic eikonal equation (ANCHORS.md, section 2).

Each case returns ``(cost, seed, spacing, exact)``: the cost on the grid, the seed in
index coordinates, the grid spacing and the exact distance at every grid point.
"""

from __future__ import annotations

import numpy as np


def _axes(lo, hi, n, cell_centered):
    """Sample coordinates of [lo, hi] with n samples: cell centres or vertices."""
    if cell_centered:
        h = (hi - lo) / n
        return lo + (np.arange(n) + 0.5) * h, h
    h = (hi - lo) / (n - 1)
    return lo + np.arange(n) * h, h


def poincare(n: int, ndim: int = 2, cell_centered: bool = True):
    """Hyperbolic half-space: cost 1/z on [-0.5, 0.5]^(d-1) x [1, 2], seed (0, ..., 1.5).

    d(p, q) = arccosh(1 + |p - q|^2 / (2 p_z q_z)), which in 2D is the anchor's
    ln((|p - q*| + |p - q|) / (|p - q*| - |p - q|)). Axis 0 is z.
    """
    z, h = _axes(1.0, 2.0, n, cell_centered)
    x, _ = _axes(-0.5, 0.5, n, cell_centered)
    grids = np.meshgrid(z, *([x] * (ndim - 1)), indexing="ij")
    Z = grids[0]
    seed_phys = np.array([1.5] + [0.0] * (ndim - 1))
    seed = (seed_phys - np.array([z[0]] + [x[0]] * (ndim - 1))) / h
    r2 = sum((g - s) ** 2 for g, s in zip(grids, seed_phys))
    exact = np.arccosh(1 + r2 / (2 * Z * 1.5))
    return 1.0 / Z, seed, h, exact


def linear_velocity(n: int, ndim: int = 2, cell_centered: bool = False, g: float = 2.0):
    """Velocity c(z) = 1 + g z on [0, 1]^d (z = axis 0), cost 1/c, seed at the centre.

    t = (1/g) arccosh(1 + g^2 |r - s|^2 / (2 c(s) c(r))). With odd ``n`` on vertices the
    seed is a grid point; on cell centres with even ``n`` it sits between grid points.
    """
    x, h = _axes(0.0, 1.0, n, cell_centered)
    grids = np.meshgrid(*([x] * ndim), indexing="ij")
    seed = np.full(ndim, (0.5 - x[0]) / h)
    c = 1 + g * grids[0]
    r2 = sum((gk - 0.5) ** 2 for gk in grids)
    exact = np.arccosh(1 + g**2 * r2 / (2 * (1 + g * 0.5) * c)) / g
    return 1.0 / c, seed, h, exact


def constant(shape, seed, spacing):
    """Constant cost 1 on a stretched grid: Euclidean distance in physical units."""
    idx = np.indices(shape, dtype=np.float64)
    sp = np.asarray(spacing, dtype=np.float64)
    seed = np.asarray(seed, dtype=np.float64)
    exact = np.sqrt(sum(((idx[k] - seed[k]) * sp[k]) ** 2 for k in range(len(shape))))
    return np.ones(shape), seed, tuple(sp), exact
