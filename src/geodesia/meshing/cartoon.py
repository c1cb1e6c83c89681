"""Synthetic cartoon images: smoothly shaded regions bounded by curved edges, the
"geometric images" on which anisotropic meshes pay off (and a fair test bed for codecs:
JPEG2000 is measured on the same images)."""

from __future__ import annotations

import numpy as np

from .._validate import as_int

__all__ = ["cartoon_image"]


def cartoon_image(size: int = 256, *, seed: int = 0, shapes: int = 5, supersample: int = 4) -> np.ndarray:
    """A cartoon image in ``[0, 255]``: a linearly shaded background and ``shapes``
    star-shaped blobs (radius ``r0 (1 + a sin(k theta + phi))``), each shaded by its own
    linear ramp, drawn back to front, anti-aliased by supersampling.

    Parameters
    ----------
    size : int
        Side in pixels (>= 8).
    seed : int
        Seed of the shapes, colours and ramps (numpy's default generator).
    shapes : int
        Number of blobs (>= 1).
    supersample : int
        Samples per pixel side for the anti-aliasing (>= 1).

    Returns
    -------
    ndarray (size, size), float64

    Examples
    --------
    >>> img = cartoon_image(64, seed=1)
    >>> img.shape, bool(0 <= img.min() < img.max() <= 255)
    ((64, 64), True)
    """
    size = as_int("size", size, low=8)
    shapes = as_int("shapes", shapes, low=1)
    ss = as_int("supersample", supersample, low=1)
    rng = np.random.default_rng(seed)
    n = size * ss
    y, x = (np.mgrid[:n, :n] + 0.5) / n
    g = rng.uniform(-1, 1, 2)
    img = rng.uniform(60, 190) + 40 * (g[0] * (y - 0.5) + g[1] * (x - 0.5))
    for _ in range(shapes):
        cy, cx = rng.uniform(0.2, 0.8, 2)
        r0 = rng.uniform(0.1, 0.28)
        a, k, phi = rng.uniform(0.0, 0.3), int(rng.integers(2, 6)), rng.uniform(0, 2 * np.pi)
        theta = np.arctan2(y - cy, x - cx)
        inside = np.hypot(y - cy, x - cx) < r0 * (1 + a * np.sin(k * theta + phi))
        ramp = rng.uniform(-1, 1, 2) * 60
        level = rng.uniform(20, 235) + ramp[0] * (y - cy) + ramp[1] * (x - cx)
        img = np.where(inside, level, img)
    img = img.reshape(size, ss, size, ss).mean(axis=(1, 3))
    return np.clip(img, 0.0, 255.0)
