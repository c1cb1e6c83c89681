"""Sample data: files shipped in ``sample_data/`` and synthetic generators.

Everything here is made by the project (CC0): see ``sample_data/README.md``.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np

from ._synthetic import VesselTree, synthetic_vessel_tree

__all__ = ["VesselTree", "load_sample", "load_vessel_tree", "sample_path", "synthetic_vessel_tree", "synthetic_vessels_2d"]

_SAMPLES = {"vessels2d": "vessels2d.png", "vessels3d": "vessels3d.npz"}


def sample_path(name: str) -> Path:
    """Path of a bundled sample file.

    Examples
    --------
    >>> sample_path("vessels2d").name
    'vessels2d.png'
    """
    if name not in _SAMPLES:
        raise ValueError(f"name: unknown sample {name!r}; available: {sorted(_SAMPLES)}")
    installed = resources.files("geodesia") / "sample_data" / _SAMPLES[name]
    if installed.is_file():
        return Path(str(installed))
    source_tree = Path(__file__).resolve().parents[2] / "sample_data" / _SAMPLES[name]
    if source_tree.is_file():
        return source_tree
    raise FileNotFoundError(f"sample {name!r} is not installed (looked for {installed})")


def load_sample(name: str = "vessels2d") -> np.ndarray:
    """Load a bundled sample image or volume as float64 in [0, 1].

    ``"vessels2d"``: a 256 x 256 image of curved tubes; ``"vessels3d"``: the synthetic
    vessel tree of :func:`load_vessel_tree` (spacing and ground truth there).

    Examples
    --------
    >>> img = load_sample("vessels2d")
    >>> img.shape, img.dtype
    ((256, 256), dtype('float64'))
    """
    from PIL import Image

    if name == "vessels3d":
        with np.load(sample_path(name)) as z:
            return z["image"].astype(np.float64) / 255.0
    with Image.open(sample_path(name)) as im:
        return np.asarray(im.convert("L"), dtype=np.float64) / 255.0


def synthetic_vessels_2d(shape: tuple[int, int] = (256, 256), seed: int = 0) -> np.ndarray:
    """A 2D image of bright curved tubes of varying width on a noisy, shaded background.

    Parameters
    ----------
    shape : (int, int)
        Image shape.
    seed : int
        Random seed (the result is deterministic).

    Returns
    -------
    ndarray of float64 in [0, 1]

    Examples
    --------
    >>> img = synthetic_vessels_2d((64, 64))
    >>> img.shape, bool(0 <= img.min() <= img.max() <= 1)
    ((64, 64), True)
    """
    rng = np.random.default_rng(seed)
    ny, nx = shape
    yy, xx = np.mgrid[0:ny, 0:nx].astype(np.float64)
    img = 0.25 + 0.1 * np.sin(xx / nx * 3.0) * np.cos(yy / ny * 2.0)
    t = np.linspace(0, 1, 400)
    for k in range(5):
        # a smooth random curve across the image, width tapering along it
        a = rng.uniform(-1, 1, 4)
        y0, y1 = rng.uniform(0.1, 0.9, 2) * ny
        cy = y0 + (y1 - y0) * t + 0.15 * ny * (a[0] * np.sin(np.pi * t * (1 + a[1])))
        cx = t * nx * (0.9 + 0.1 * a[2]) + 0.05 * nx * np.sin(2 * np.pi * t * (1 + abs(a[3])))
        if k % 2:
            cy, cx = cx * ny / nx, cy * nx / ny
        width = (2.5 - 1.5 * t) * max(ny, nx) / 256
        for y, x, w in zip(cy, cx, width):
            d2 = (yy - y) ** 2 + (xx - x) ** 2
            img = np.maximum(img, 0.25 + 0.6 * np.exp(-d2 / (2 * w**2)))
    img += rng.normal(0, 0.04, shape)
    return np.clip(img, 0, 1)


def load_vessel_tree() -> VesselTree:
    """The bundled 3D sample: a synthetic vessel tree (64 x 96 x 96 voxels of
    1.5 x 1 x 1 mm) with its centrelines and radii, made by :func:`synthetic_vessel_tree`
    (``tools/make_sample_data.py``) and stored as 8-bit.

    Examples
    --------
    >>> tree = load_vessel_tree()
    >>> tree.image.shape, tree.spacing
    ((64, 96, 96), (1.5, 1.0, 1.0))
    """
    with np.load(sample_path("vessels3d")) as z:
        ends = np.cumsum(z["lengths"])[:-1]
        parents = [None if p < 0 else (int(p), int(k)) for p, k in z["parents"]]
        return VesselTree(
            image=z["image"].astype(np.float32) / 255.0,
            mask=np.unpackbits(z["mask"])[: z["image"].size].reshape(z["image"].shape).astype(bool),
            spacing=tuple(float(x) for x in z["spacing"]),
            centerlines=np.split(z["centerlines"], ends),
            radii=np.split(z["radii"], ends),
            parents=parents,
        )
