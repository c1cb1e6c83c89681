"""
Farthest-point sampling on a mesh
=================================

:func:`geodesia.farthest_point_sampling` adds, one at a time, the vertex farthest (in
geodesic distance on the surface) from the samples so far. On the unit sphere the samples
spread evenly; the distance map to the nearest sample is its covering, and its labels are
the geodesic Voronoi cells. Lengths are in units of the sphere's radius.
"""

import matplotlib.pyplot as plt
import numpy as np

import geodesia as geo

sphere = geo.TriMesh.icosphere(4)  # 2,562 vertices on the unit sphere
samples = geo.farthest_point_sampling(sphere, 40)
v = sphere.vertices
picked = v[samples.points]

fig = plt.figure(figsize=(10, 4.8), layout="constrained")
ax0 = fig.add_subplot(1, 2, 1, projection="3d")
shown = ax0.scatter(v[:, 0], v[:, 1], v[:, 2], c=samples.distance, s=6, cmap="plasma")
ax0.scatter(picked[:, 0], picked[:, 1], picked[:, 2], c="cyan", s=40, edgecolors="black", label="samples")
fig.colorbar(shown, ax=ax0, shrink=0.7, label="geodesic distance to the nearest sample (radius = 1)")
ax0.set_title(f"40 samples, covering radius {samples.covering_radius:.3f}")
ax0.legend(loc="upper left")

ax1 = fig.add_subplot(1, 2, 2, projection="3d")
cells = ax1.scatter(v[:, 0], v[:, 1], v[:, 2], c=samples.labels, s=6, cmap="tab20")
fig.colorbar(cells, ax=ax1, shrink=0.7, label="index of the nearest sample (Voronoi cell)")
ax1.set_title("geodesic Voronoi cells")
for ax in (ax0, ax1):
    ax.set_xlabel("x (radius = 1)")
    ax.set_ylabel("y (radius = 1)")
    ax.set_zlabel("z (radius = 1)")
    ax.set_box_aspect((1, 1, 1))
plt.show()

# %%
# The covering radius (the largest distance to a sample) after farthest-point sampling is
# within a small factor of the optimum; :func:`geodesia.geodesic_lloyd` relaxes it further.
print(f"covering radius {samples.covering_radius:.4f}, mean distance {np.mean(samples.distance):.4f}")
