"""
A minimal path along a vessel, with its radius
==============================================

The vesselness metric (multiscale Frangi) makes a cost that is low inside tubes and a
radius map from the best scale. :func:`geodesia.minimal_path` traces the geodesic between
two clicks; ``path.radii`` reads the radius along it. The sample image has no physical
spacing, so lengths are in pixels.
"""

import matplotlib.pyplot as plt
import numpy as np

import geodesia as geo
from geodesia.data import load_sample

image = load_sample("vessels2d")
cost = geo.metrics.vesselness(image, sigmas=(1, 2, 3, 4, 6), bright=True)
path = geo.minimal_path(cost, [[8, 106], [225, 130]])

steps = np.linalg.norm(np.diff(path.physical_points, axis=0), axis=1)
arc = np.concatenate([[0.0], np.cumsum(steps)])

fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 4.6), layout="constrained", width_ratios=(1, 1.2))
ax0.imshow(image, cmap="gray")
drawn = ax0.scatter(path.points[:, 1], path.points[:, 0], c=path.radii, s=4, cmap="viridis")
ax0.plot(path.points[[0, -1], 1], path.points[[0, -1], 0], "r+", markersize=12, mew=2, label="clicks")
fig.colorbar(drawn, ax=ax0, label="vessel radius (pixels)")
ax0.legend(loc="lower left")
ax0.set_title(f"minimal path, length {path.length:.0f} pixels")
ax0.set_xlabel("x (pixels)")
ax0.set_ylabel("y (pixels)")

ax1.plot(arc, path.radii, label="radius from the vesselness scale")
ax1.set_xlabel("arc length from the first click (pixels)")
ax1.set_ylabel("radius (pixels)")
ax1.set_ylim(0, None)
ax1.legend()
ax1.set_title("radius along the path")
plt.show()
