"""
Metrics from an image: vesselness, radius and cost
==================================================

:mod:`geodesia.metrics` turns an image into a metric that :func:`geodesia.march` accepts.
The vesselness filter (multiscale Frangi) responds in ``[0, 1]`` inside tubes and gives
each pixel a radius from its best scale; :func:`geodesia.metrics.vesselness` makes the cost
``W = 1 / (eps + V)**p`` from it, low on the tubes. A physical ``spacing`` of 0.5 mm per
pixel makes the scales, the radii and the distances millimetres.
"""

import matplotlib.pyplot as plt
import numpy as np

import geodesia as geo
from geodesia.data import load_sample

image = load_sample("vessels2d")
spacing = (0.5, 0.5)  # mm per pixel
sigmas = (0.5, 1.0, 1.5, 2.0, 3.0, 4.0)  # mm
filtered = geo.metrics.vesselness_filter(image, sigmas=sigmas, bright=True, spacing=spacing)
cost = geo.metrics.vesselness(image, sigmas=sigmas, bright=True, spacing=spacing)
radius = np.where(filtered.response > 0.3, filtered.radius, np.nan)  # where it is a vessel

extent = (0, image.shape[1] * spacing[1], image.shape[0] * spacing[0], 0)
fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), layout="constrained")
panels = [
    (filtered.response, "viridis", "vesselness response V (0 to 1)", "vesselness (Frangi)"),
    (radius, "plasma", "vessel radius (mm)", "radius where V > 0.3"),
    (np.log10(cost.cost), "magma", "log10 W (distance per mm of path)", "cost for fast marching"),
]
for ax, (values, cmap, label, title) in zip(axes, panels, strict=True):
    shown = ax.imshow(values, cmap=cmap, extent=extent)
    fig.colorbar(shown, ax=ax, shrink=0.85, label=label)
    ax.set_title(title)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
plt.show()
