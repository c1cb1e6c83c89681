"""
Geodesic flattening of a swiss roll
===================================

:func:`geodesia.surface.flatten` embeds the geodesic distances of a mesh in the plane
(SMACOF, started from classical MDS). The swiss roll is a rolled rectangle, so its
flattening is the rectangle itself, up to a rigid motion. The colour is the position
along the sheet (``sheet[:, 0]``, in the mesh's units), the same on both sides.
"""

import matplotlib.pyplot as plt
import numpy as np

import geodesia as geo
from geodesia.data import swiss_roll

mesh, sheet = swiss_roll(40, 10)
flat = geo.surface.flatten(mesh)

fig = plt.figure(figsize=(9, 6.5), layout="constrained")
grid = fig.add_gridspec(2, 1, height_ratios=(2.2, 1))
ax0 = fig.add_subplot(grid[0], projection="3d")
v = mesh.vertices
ax0.plot_trisurf(v[:, 0], v[:, 1], v[:, 2], triangles=mesh.faces, color="0.85", linewidth=0.1, edgecolor="0.4")
shown = ax0.scatter(v[:, 0], v[:, 1], v[:, 2], c=sheet[:, 0], s=6, cmap="turbo")
ax0.set_title(f"the rolled sheet ({mesh.n_vertices} vertices)")
ax0.set_xlabel("x (mesh units)")
ax0.set_ylabel("y (mesh units)")
ax0.set_zlabel("z (mesh units)")
ax0.set_box_aspect(tuple(np.ptp(v, axis=0)))  # true proportions
ax0.view_init(elev=15, azim=-70)

ax1 = fig.add_subplot(grid[1])
ax1.triplot(flat.uv[:, 0], flat.uv[:, 1], mesh.faces, color="0.6", linewidth=0.3)
ax1.scatter(flat.uv[:, 0], flat.uv[:, 1], c=sheet[:, 0], s=8, cmap="turbo")
ax1.set_aspect("equal")
ax1.set_title(f"flattened: normalised stress {flat.stress:.1e}")
ax1.set_xlabel("u (mesh units)")
ax1.set_ylabel("v (mesh units)")
fig.colorbar(shown, ax=ax1, orientation="horizontal", label="position along the sheet (mesh units)")
plt.show()
