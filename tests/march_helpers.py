"""Helpers shared by the march test modules."""

from __future__ import annotations

import numpy as np

def euclid(shape, seed, spacing=None):
    """Physical Euclidean distance from `seed` (index coordinates) to every grid point."""
    spacing = np.ones(len(shape)) if spacing is None else np.broadcast_to(np.asarray(spacing, float), (len(shape),))
    idx = np.indices(shape, dtype=np.float64)
    sq = sum(((idx[k] - seed[k]) * spacing[k]) ** 2 for k in range(len(shape)))
    return np.sqrt(sq)


def smooth_cost(shape, seed=0):
    """A smooth, strictly positive, variable cost (range about [0.5, 1.5])."""
    idx = np.indices(shape, dtype=np.float64)
    w = np.ones(shape)
    for k in range(len(shape)):
        w = w * np.cos(idx[k] / (5.0 + 2 * k) + seed)
    return 1.0 + 0.5 * w


def random_cost(shape, rng):
    return rng.uniform(0.5, 2.0, shape)

