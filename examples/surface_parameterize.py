"""Parameterizations of two disk-topology meshes, as pictures.

Run: ``python examples/surface_parameterize.py [OUT_DIR]`` (default ``docs``). Needs the
meshes of ``../shared/datasets`` (Peyre's nefertiti, libigl's camelhead) and, for the
second picture, matplotlib (``pip install matplotlib``). Writes

- ``surface_checkerboard.png``: the nefertiti face textured with the checkerboard of its
  flip-free conformal map (``parameterize(mesh)``), next to the harmonic map's (boundary
  pinned onto a circle): conformal squares stay square;
- ``surface_flattened_camelhead.png``: the camel head flattened by the conformal map, each
  face coloured by its conformal distortion sigma1/sigma2, with the map's summary.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from geodesia.io import read_mesh, write_image
from geodesia.surface.parameterization import parameterize
from geodesia.surface.texture import checkerboard

DATASETS = Path(__file__).resolve().parents[1] / ".." / "shared" / "datasets"


def _mesh(folder: str, name: str):
    path = DATASETS / folder / f"{name}.off"
    if not path.exists():
        raise SystemExit(f"{path} is absent: this example needs ../shared/datasets")
    return read_mesh(path, repair=True)


def _aligned(uv: np.ndarray, like: np.ndarray) -> np.ndarray:
    """``uv`` turned and scaled (a similarity: the map's distortion is the same) to best match
    ``like``, so that the two checkerboards run the same way."""
    z, w = uv[:, 0] + 1j * uv[:, 1], like[:, 0] + 1j * like[:, 1]
    a, b = np.linalg.lstsq(np.stack([z, np.ones_like(z)], axis=1), w, rcond=None)[0]
    out = a * z + b
    return np.stack([out.real, out.imag], axis=1)


def textured_face(out: Path) -> None:
    mesh = _mesh("peyre_meshes", "nefertiti")
    conformal = parameterize(mesh)
    harmonic = parameterize(mesh, "harmonic")
    view = {"azimuth": 0.0, "elevation": 0.0}
    left = checkerboard(mesh, _aligned(conformal.uv, harmonic.uv), size=640, squares=14, **view)
    right = checkerboard(mesh, harmonic.uv, size=640, squares=14, **view)
    gap = np.full((640, 16, 3), 255, dtype=np.uint8)
    write_image(out, np.concatenate([left, gap, right], axis=1))
    print(f"wrote {out}: left {conformal}, right {harmonic}")


def flattened_camelhead(out: Path) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise SystemExit("this picture needs matplotlib: pip install matplotlib") from None
    mesh = _mesh("libigl_tutorial_meshes", "camelhead")
    p = parameterize(mesh)
    d = p.distortion
    fig, ax = plt.subplots(figsize=(7.5, 6.5), dpi=120)
    top = float(np.quantile(d.conformal, 0.99))
    tri = ax.tripcolor(p.uv[:, 0], p.uv[:, 1], mesh.faces, facecolors=d.conformal, cmap="viridis", vmin=1.0, vmax=top)
    ax.set_aspect("equal")
    ax.set_axis_off()
    bar = fig.colorbar(tri, ax=ax, shrink=0.8, extend="max")
    bar.set_label("conformal distortion $\\sigma_1/\\sigma_2$ per face")
    ax.set_title(
        f"camelhead ({mesh.n_faces} faces), parameterize(mesh): {d.n_flipped} flipped faces,\n"
        f"area-weighted mean $\\sigma_1/\\sigma_2$ = {d.mean_conformal:.4f} ({p.iterations} MIPS iterations from {p.start})",
        fontsize=10,
    )
    fig.savefig(out, bbox_inches="tight")
    plt.close(fig)
    print(f"wrote {out}: {p}")


def main(out_dir: str = "docs") -> None:
    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    textured_face(folder / "surface_checkerboard.png")
    flattened_camelhead(folder / "surface_flattened_camelhead.png")


if __name__ == "__main__":
    main(*sys.argv[1:2])
