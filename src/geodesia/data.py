"""Sample data: files shipped in ``sample_data/`` and synthetic generators.

Everything here is made by the project (CC0): see ``sample_data/README.md``.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np

from ._synthetic import VesselTree, synthetic_vessel_tree
from ._validate import as_int, as_positive
from .mesh.trimesh import TriMesh

__all__ = [
    "VesselTree", "load_sample", "load_vessel_tree", "sample_path", "swiss_roll", "synthetic_vessel_tree", "synthetic_vessels_2d",
]  # fmt: skip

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


def swiss_roll(
    n_around: int = 60, n_across: int = 15, *, turns: float = 1.25, width: float = 6.0, start: float = 1.5
) -> tuple[TriMesh, np.ndarray]:
    """A rolled rectangular sheet (a developable "swiss roll" mesh) and its exact unrolling.

    The sheet spirals ``r = theta`` around the y axis from ``theta = start * pi`` for
    ``turns`` turns, ``width`` wide along y; its vertices are spaced evenly along the spiral
    (``n_around``) and across (``n_across``). Each quad of the mesh is a planar rectangle,
    so the mesh is isometric to the flat grid returned with it: ``sheet[:, 0]`` the
    cumulative chord length along the spiral, ``sheet[:, 1]`` the position across.

    Parameters
    ----------
    n_around, n_across : int
        Vertices along the spiral (at least 3) and across it (at least 2).
    turns, width, start : float
        Turns of the spiral, the sheet's width, and its first angle in units of pi.

    Returns
    -------
    (TriMesh, ndarray of shape (n_around * n_across, 2))

    Examples
    --------
    >>> mesh, sheet = swiss_roll(40, 8)
    >>> mesh.n_vertices, sheet.shape, bool(mesh.is_closed)
    (320, (320, 2), False)
    """
    n_around, n_across = as_int("n_around", n_around, low=3), as_int("n_across", n_across, low=2)
    turns, width, start = as_positive("turns", turns), as_positive("width", width), as_positive("start", start)
    fine = np.linspace(start * np.pi, (start + 2 * turns) * np.pi, 20 * n_around)
    arc = np.r_[0, np.cumsum(np.hypot(np.diff(fine * np.cos(fine)), np.diff(fine * np.sin(fine))))]
    theta = np.interp(np.linspace(0, arc[-1], n_around), arc, fine)  # even spacing along the spiral
    x, z = theta * np.cos(theta), theta * np.sin(theta)
    u = np.r_[0, np.cumsum(np.hypot(np.diff(x), np.diff(z)))]
    y = np.linspace(0, width, n_across)
    i, j = np.meshgrid(np.arange(n_around), np.arange(n_across), indexing="ij")
    vertices = np.stack([x[i], y[j], z[i]], -1).reshape(-1, 3)
    sheet = np.stack([u[i], y[j]], -1).reshape(-1, 2)
    q = (i[:-1, :-1] * n_across + j[:-1, :-1]).ravel()
    faces = np.concatenate([np.stack([q, q + n_across, q + n_across + 1], 1), np.stack([q, q + n_across + 1, q + 1], 1)])
    return TriMesh(vertices, faces), sheet
