"""Synthetic vessel trees in 3D with known centrelines and radii (for tests, benchmarks,
the bundled sample volume and the napari sample)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["VesselTree", "synthetic_vessel_tree"]


@dataclass(frozen=True, eq=False, repr=False)
class VesselTree:
    """A synthetic vessel volume and its ground truth.

    Attributes
    ----------
    image : ndarray of float32, shape (nz, ny, nx)
        Bright tubes on a shaded, noisy background, values about in [0, 1].
    mask : ndarray of bool
        Voxels inside a tube.
    spacing : tuple of float
        Physical voxel size (numpy order).
    centerlines : list of ndarray, shape (n_i, 3)
        One polyline per branch in index coordinates, sampled every half voxel or finer;
        branch 0 is the trunk.
    radii : list of ndarray, shape (n_i,)
        Tube radius along each centreline, in physical units.
    parents : list of tuple (int, int) or None
        For each branch, ``(parent branch, index of its centreline point)`` where it
        starts; ``None`` for the trunk.
    """

    image: np.ndarray
    mask: np.ndarray
    spacing: tuple[float, float, float]
    centerlines: list[np.ndarray]
    radii: list[np.ndarray]
    parents: list[tuple[int, int] | None]

    def __repr__(self) -> str:
        return f"VesselTree(shape={self.image.shape}, spacing={self.spacing}, branches={len(self.centerlines)})"


def _curve(rng: np.random.Generator, start: np.ndarray, direction: np.ndarray, length: float, n: int) -> np.ndarray:
    """A smooth random curve (physical units) from ``start``, heading along ``direction``."""
    d = direction / np.linalg.norm(direction)
    # two unit vectors orthogonal to d
    a = np.cross(d, [1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.cross(d, [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(d, a)
    t = np.linspace(0, 1, n)
    amp = rng.uniform(0.05, 0.15, 2) * length
    freq = rng.uniform(0.5, 1.5, 2)
    phase = rng.uniform(0, 2 * np.pi, 2)
    wa = amp[0] * (np.sin(np.pi * freq[0] * t + phase[0]) - np.sin(phase[0]))
    wb = amp[1] * (np.sin(np.pi * freq[1] * t + phase[1]) - np.sin(phase[1]))
    return start + np.outer(t * length, d) + np.outer(wa, a) + np.outer(wb, b)


def synthetic_vessel_tree(
    shape: tuple[int, int, int] = (64, 96, 96),
    spacing: tuple[float, float, float] = (1.5, 1.0, 1.0),
    *,
    n_branches: int = 4,
    radius: tuple[float, float] = (2.0, 5.0),
    noise: float = 0.08,
    blur: float = 0.5,
    seed: int = 0,
) -> VesselTree:
    """A 3D vessel tree with known centrelines and radii, on an anisotropic grid.

    Parameters
    ----------
    shape : (int, int, int)
        Volume shape (numpy order).
    spacing : (float, float, float)
        Physical voxel size; tubes are round in physical space.
    n_branches : int
        Branches grown from the trunk or from earlier branches.
    radius : (float, float)
        Smallest and largest tube radius, physical units: the trunk starts at the largest
        and tapers; branches start thinner than their parent.
    noise : float
        Standard deviation of the additive Gaussian noise (tube contrast is about 0.7).
    blur : float
        Width of the tube wall transition, physical units.
    seed : int
        Random seed (the result is deterministic).

    Returns
    -------
    VesselTree

    Examples
    --------
    >>> tree = synthetic_vessel_tree((32, 48, 48), seed=1)
    >>> tree.image.shape, len(tree.centerlines), bool(tree.mask.any())
    ((32, 48, 48), 5, True)
    """
    shape = tuple(int(s) for s in shape)
    if len(shape) != 3 or min(shape) < 8:
        raise ValueError(f"shape: expected 3 axes of at least 8 voxels, got {shape}")
    h = np.asarray(spacing, dtype=np.float64)
    if h.shape != (3,) or not np.all(np.isfinite(h) & (h > 0)):
        raise ValueError(f"spacing: expected 3 positive values, got {spacing!r}")
    rmin, rmax = (float(r) for r in radius)
    if not (0 < rmin <= rmax):
        raise ValueError(f"radius: expected 0 < min <= max, got {radius!r}")
    rng = np.random.default_rng(seed)
    extent = (np.asarray(shape) - 1) * h
    step = 0.5 * h.min()

    def samples(length: float) -> int:
        return max(int(np.ceil(length / step)) + 1, 2)

    # the trunk crosses the volume along its longest physical axis
    axis = int(np.argmax(extent))
    start = extent * rng.uniform(0.3, 0.7, 3)
    start[axis] = 0.08 * extent[axis]
    direction = np.zeros(3)
    direction[axis] = 1.0
    direction += rng.uniform(-0.15, 0.15, 3)
    length = 0.84 * extent[axis]
    curves = [_curve(rng, start, direction, length, samples(length))]
    radii = [np.linspace(rmax, max(rmin, 0.7 * rmax), len(curves[0]))]
    parents: list[tuple[int, int] | None] = [None]
    for _ in range(n_branches):
        for _attempt in range(50):
            p = int(rng.integers(len(curves)))
            k = int(rng.integers(len(curves[p]) // 5, 4 * len(curves[p]) // 5 + 1))
            tangent = np.gradient(curves[p], axis=0)[k]
            tangent /= np.linalg.norm(tangent)
            other = rng.normal(size=3)
            other -= other.dot(tangent) * tangent
            direction = 0.5 * tangent + other / np.linalg.norm(other)
            length = rng.uniform(0.3, 0.5) * extent.max()
            c = _curve(rng, curves[p][k], direction, length, samples(length))
            inside = np.all((c >= 2 * rmax) & (c <= extent - 2 * rmax), axis=1)
            r0 = max(rmin, rng.uniform(0.6, 0.8) * radii[p][k])
            if inside[len(c) // 3 :].all() or _attempt == 49:
                keep = np.flatnonzero(~inside[1:])
                n = len(c) if len(keep) == 0 else int(keep[0]) + 1
                if n < 8:
                    continue
                curves.append(c[:n])
                radii.append(np.linspace(r0, max(rmin, 0.75 * r0), n))
                parents.append((p, k))
                break
    # rasterise: signed distance to the union of tubes, sample by sample, in local boxes
    grid_axes = [np.arange(n) * hk for n, hk in zip(shape, h, strict=True)]
    sd = np.full(shape, np.inf, dtype=np.float32)
    for c, r in zip(curves, radii, strict=True):
        for q, rq in zip(c, r, strict=True):
            reach = rq + 3 * blur + h.max()
            lo = np.maximum(np.floor((q - reach) / h).astype(int), 0)
            hi = np.minimum(np.ceil((q + reach) / h).astype(int) + 1, shape)
            if np.any(hi <= lo):
                continue
            sl = tuple(slice(a, b) for a, b in zip(lo, hi, strict=True))
            dz, dy, dx = (grid_axes[k][sl[k]] - q[k] for k in range(3))
            dist = np.sqrt(dz[:, None, None] ** 2 + dy[None, :, None] ** 2 + dx[None, None, :] ** 2) - rq
            np.minimum(sd[sl], dist.astype(np.float32), out=sd[sl])
    zz, yy, xx = np.meshgrid(*[g / max(extent.max(), 1e-12) for g in grid_axes], indexing="ij")
    background = 0.15 + 0.08 * np.sin(3 * xx + 1) * np.cos(2 * yy) + 0.05 * zz
    tube = 1.0 / (1.0 + np.exp(np.clip(sd / max(blur, 1e-6) * 1.7, -50, 50)))
    image = (background + 0.7 * tube + rng.normal(0, noise, shape)).astype(np.float32)
    return VesselTree(
        image=image,
        mask=sd <= 0,
        spacing=tuple(float(x) for x in h),
        centerlines=[c / h for c in curves],
        radii=radii,
        parents=parents,
    )
