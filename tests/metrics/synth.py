"""Synthetic test images for the metric builders: anti-aliased bars and cylinders."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy import ndimage as ndi

DATASETS = Path(__file__).resolve().parents[2].parent / "shared" / "datasets"


def bar2d(radius: float, spacing=(1.0, 1.0), *, blur: float = 0.0, shape=(15, 61), sub: int = 8, offset: float = 0.0) -> np.ndarray:
    """A bright bar along axis 0 of physical half-width ``radius``, centred on column
    ``shape[1] // 2``, pixel values = covered fraction (``sub`` x ``sub`` supersampling),
    optionally blurred by a Gaussian of physical scale ``blur``; ``offset`` shifts the
    centre by that many voxels."""
    nx = shape[1]
    x = ((np.arange(nx * sub) + 0.5) / sub - 0.5 - nx // 2 - offset) * spacing[1]
    prof = (np.abs(x) <= radius).reshape(nx, sub).mean(1)
    img = np.broadcast_to(prof, shape).copy()
    if blur:
        img = ndi.gaussian_filter(img, [blur / s for s in spacing])
    return img


def cylinder3d(radius: float, spacing=(1.0, 1.0, 1.0), *, blur: float = 0.0, shape=(7, 41, 41), sub: int = 5, offset: float = 0.0) -> np.ndarray:
    """A bright solid cylinder along axis 0 (disk cross-section of physical radius
    ``radius``) through the centre voxel of each slice; partial-volume values."""
    _, ny, nx = shape
    y = ((np.arange(ny * sub) + 0.5) / sub - 0.5 - ny // 2 - offset) * spacing[1]
    x = ((np.arange(nx * sub) + 0.5) / sub - 0.5 - nx // 2 - offset) * spacing[2]
    disk = ((y[:, None] ** 2 + x[None, :] ** 2) <= radius**2).reshape(ny, sub, nx, sub).mean((1, 3))
    img = np.broadcast_to(disk, shape).copy()
    if blur:
        img = ndi.gaussian_filter(img, [blur / s for s in spacing])
    return img
