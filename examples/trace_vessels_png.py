"""Minimal paths on the course's ``vessels.png`` (dark vessels), as in Peyre's numerical
tour: background-removal and vesselness costs, two traces with a waypoint, and the
geodesic distance map. Writes ``docs/vessels_trace.png``.

    python examples/trace_vessels_png.py [path/to/vessels.png]

Without an argument it looks for ``../shared/datasets/peyre_numerical_tours_images``.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from PIL import Image

import geodesia
from geodesia.viz import distance_picture

ROOT = Path(__file__).resolve().parents[1]
src = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT.parent / "shared/datasets/peyre_numerical_tours_images/vessels.png"
if not src.is_file():
    raise SystemExit(f"no image at {src}")
img = np.asarray(Image.open(src).convert("L"), dtype=float) / 255
costs = {
    "background removal (sigma 10)": geodesia.metrics.background_removal_cost(img, sigma=10, bright=False),
    "vesselness (sigmas 1-4)": geodesia.metrics.vesselness(img, sigmas=(1, 2, 3, 4), bright=False),
}
points = [[[180, 10], [150, 130], [150, 236]], [[30, 20], [118, 62], [233, 68]]]
fig, ax = plt.subplots(1, 3, figsize=(15, 5))
ax[0].imshow(img, cmap="gray")
ax[0].set_title("vessels.png and traces")
for k, (name, metric) in enumerate(costs.items()):
    for pts in points:
        path = geodesia.minimal_path(metric, pts)
        ax[0].plot(path.points[:, 1], path.points[:, 0], "-", color=("tab:red", "tab:cyan")[k], lw=1.5, label=name if pts is points[0] else None)
    ax[0].plot(*np.array(sum(points, []))[:, ::-1].T, "o", color="yellow", ms=4)
ax[0].legend(loc="lower left", fontsize=8)
metric = costs["vesselness (sigmas 1-4)"]
ax[1].imshow(np.log(metric.cost), cmap="magma")
ax[1].set_title("log cost (vesselness)")
front = geodesia.march(metric, [points[0][0]])
ax[2].imshow(distance_picture(front.distance))
ax[2].set_title("geodesic distance from the first point")
for a in ax:
    a.axis("off")
fig.tight_layout()
out = ROOT / "docs" / "vessels_trace.png"
out.parent.mkdir(exist_ok=True)
fig.savefig(out, dpi=90)
print(f"wrote {out}")
