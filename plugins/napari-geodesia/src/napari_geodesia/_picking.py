"""3D picking: the brightest voxel along a viewing ray (pure numpy)."""

from __future__ import annotations

import numpy as np

__all__ = ["brightest_on_ray", "ray_box"]


def ray_box(point: np.ndarray, direction: np.ndarray, shape: tuple[int, ...]) -> tuple[float, float] | None:
    """Parameters ``t0 <= t1`` where the line ``point + t * direction`` crosses the box of
    voxel centres grown by half a voxel, ``[-0.5, n - 0.5]`` per axis, or None if it misses.

    Examples
    --------
    >>> ray_box(np.array([5.0, 5.0]), np.array([1.0, 0.0]), (10, 10))
    (-5.5, 4.5)
    """
    p = np.asarray(point, dtype=float)
    d = np.asarray(direction, dtype=float)
    lo, hi = -0.5 * np.ones_like(p), np.asarray(shape, dtype=float) - 0.5
    t0, t1 = -np.inf, np.inf
    for k in range(len(p)):
        if abs(d[k]) < 1e-12:
            if not lo[k] <= p[k] <= hi[k]:
                return None
            continue
        a, b = (lo[k] - p[k]) / d[k], (hi[k] - p[k]) / d[k]
        t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
    if t0 > t1:
        return None
    return float(t0), float(t1)


def brightest_on_ray(
    volume: np.ndarray, point: object, direction: object, *, step: float = 0.5, bright: bool = True
) -> np.ndarray | None:
    """The voxel with the highest (or lowest) value on the line through ``point`` along
    ``direction``, as napari sees a click in 3D: a ray from the camera through the volume.

    Parameters
    ----------
    volume : ndarray, shape (nz, ny, nx)
        Values to search (the raw volume, or a vesselness map).
    point : array_like, shape (3,)
        Any point of the ray, index coordinates.
    direction : array_like, shape (3,)
        Ray direction in index coordinates (a world direction divided by the layer scale).
    step : float
        Sampling step along the ray, in voxels.
    bright : bool
        Look for the maximum (bright vessels) or the minimum.

    Returns
    -------
    ndarray of float, shape (3,), or None
        Index of the best voxel (nearest to ``point``'s side of the volume among ties);
        None when the ray misses the volume.

    Examples
    --------
    >>> v = np.zeros((10, 8, 8)); v[7, 3, 4] = 1.0
    >>> brightest_on_ray(v, [0, 3, 4], [1, 0, 0]).tolist()
    [7.0, 3.0, 4.0]
    """
    vol = np.asarray(volume)
    p = np.asarray(point, dtype=float).reshape(-1)
    d = np.asarray(direction, dtype=float).reshape(-1)
    if p.shape != (vol.ndim,) or d.shape != (vol.ndim,):
        raise ValueError(f"point, direction: expected {vol.ndim} coordinates each, got {p.shape} and {d.shape}")
    norm = float(np.linalg.norm(d))
    if not np.isfinite(norm) or norm == 0:
        raise ValueError(f"direction: expected a non-zero finite vector, got {d.tolist()}")
    d = d / norm
    span = ray_box(p, d, vol.shape)
    if span is None:
        return None
    t = np.arange(span[0], span[1] + 1e-9, float(step))
    idx = np.rint(p[None] + t[:, None] * d[None]).astype(int)
    idx = np.clip(idx, 0, np.asarray(vol.shape) - 1)
    idx = idx[np.concatenate([[True], np.any(np.diff(idx, axis=0) != 0, axis=1)])]  # each voxel once
    values = vol[tuple(idx.T)].astype(float)
    values = np.where(np.isfinite(values), values, -np.inf if bright else np.inf)
    k = int(np.argmax(values) if bright else np.argmin(values))
    return idx[k].astype(float)
