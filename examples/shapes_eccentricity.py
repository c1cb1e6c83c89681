"""Geodesic statistics inside silhouettes (Peyre's course, "Shape recognition with
geodesic statistics"): the geodesic eccentricity of every pixel (its largest distance to
the shape, inside the shape) for two camels, a horse and a fork of the MPEG-7 development
subset, with the contour samples the fronts start from, and the eccentricity histograms
(scale-free: distances over sqrt(area)). The two camels bend differently; their
distributions agree. Writes ``docs/shapes_eccentricity.png``.

    python examples/shapes_eccentricity.py     # needs ../shared/datasets/mpeg7_dev
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from PIL import Image

from geodesia import shapes

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "datasets" / "mpeg7_dev" / "images"
OUT = ROOT / "docs" / "shapes_eccentricity.png"
NAMES = ("camel-1", "camel-7", "horse-3", "fork-2")

fig, axes = plt.subplots(2, len(NAMES), figsize=(11, 5.4), gridspec_kw={"height_ratios": [3, 2]})
lo, hi = shapes.HISTOGRAM_RANGES["eccentricity"]
for k, name in enumerate(NAMES):
    mask = np.asarray(Image.open(DATA / f"{name}.gif").convert("L")) > 127
    geo = shapes.shape_geodesics(mask, 100)
    ecc = shapes.point_statistics(geo)["eccentricity"]
    picture = np.full(geo.mask.shape, np.nan)
    picture[geo.mask] = ecc
    ax = axes[0, k]
    im = ax.imshow(picture, cmap="magma", vmin=lo, vmax=3.0)
    ax.plot(geo.sources[:, 1], geo.sources[:, 0], ".", ms=2.5, color="cyan", label="contour samples")
    ax.set_title(f"{name}: eccentricity", fontsize=9)
    ax.set_axis_off()
    axes[1, k].hist(ecc, bins=32, range=(lo, hi), density=True, color="0.3")
    axes[1, k].set_xlabel("geodesic eccentricity / sqrt(area)", fontsize=8)
    axes[1, k].set_ylabel("density", fontsize=8)
    axes[1, k].tick_params(labelsize=7)
axes[0, 0].legend(loc="lower left", fontsize=7)
fig.colorbar(im, ax=axes[0, :].tolist(), shrink=0.8, label="eccentricity / sqrt(area)")
fig.savefig(OUT, dpi=110, bbox_inches="tight")
print(f"wrote {OUT}")
