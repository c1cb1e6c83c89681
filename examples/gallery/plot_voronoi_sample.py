"""
Geodesic distance and Voronoi regions
=====================================

Fronts from five seeds march over the bundled sample image (``vessels2d``, bright tubes on
a noisy background). The cost is low on the tubes, so the fronts race along them and the
geodesic Voronoi regions (the label of the nearest seed) follow the tubes instead of
forming straight-edged cells. The pixel is the unit of length here: a distance is a
cost-weighted length in pixels.
"""

import matplotlib.pyplot as plt
import numpy as np
from scipy.ndimage import gaussian_filter

import geodesia as geo
from geodesia.data import load_sample

image = load_sample("vessels2d")
cost = 1.0 / (0.02 + gaussian_filter(image, 1.0) ** 2)  # cheap on bright tubes
seeds = np.array([[40.0, 10.0], [128.0, 200.0], [230.0, 120.0], [70.0, 100.0], [180.0, 30.0]])
front = geo.march(cost, seeds, labels=True)

fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 4.6), layout="constrained")
shown = ax0.imshow(front.distance, cmap="magma")
ax0.contour(front.distance, levels=12, colors="white", linewidths=0.5)
fig.colorbar(shown, ax=ax0, label="geodesic distance (cost x pixels)")
ax0.set_title("distance to the nearest seed")

ax1.imshow(image, cmap="gray")
cells = ax1.imshow(front.labels, cmap="tab10", vmin=-0.5, vmax=9.5, alpha=0.45)
border = np.zeros(front.labels.shape, dtype=bool)
border[:-1] |= front.labels[:-1] != front.labels[1:]
border[:, :-1] |= front.labels[:, :-1] != front.labels[:, 1:]
ax1.contour(border, levels=[0.5], colors="black", linewidths=0.8)
ax1.set_title("geodesic Voronoi regions")
for k, (row, col) in enumerate(seeds):
    ax1.plot(col, row, "o", color=plt.cm.tab10(k), markeredgecolor="white", markersize=9, label=f"seed {k}")
ax0.plot(seeds[:, 1], seeds[:, 0], "c*", markersize=10, label="seeds")
ax0.legend(loc="lower left", fontsize=8)
ax1.legend(loc="lower left", fontsize=8, ncols=2)
for ax in (ax0, ax1):
    ax.set_xlabel("x (pixels)")
    ax.set_ylabel("y (pixels)")
plt.show()
