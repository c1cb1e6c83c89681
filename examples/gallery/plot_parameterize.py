"""
Parameterization of a hemisphere
================================

:func:`geodesia.surface.parameterize` maps a disk-like mesh to the plane. The hemisphere
(cut from an icosphere) is mapped by the harmonic map onto a circle and by the conformal
map (``"conformal"``, never flips a triangle). Each triangle is coloured by its conformal
distortion ``sigma1 / sigma2`` (1: angles kept).
"""

import matplotlib.pyplot as plt
import numpy as np

import geodesia as geo

sphere = geo.TriMesh.icosphere(3)
keep = sphere.vertices[sphere.faces].mean(axis=1)[:, 2] > 0.0  # the upper half: a disk
used, faces = np.unique(sphere.faces[keep], return_inverse=True)
cap = geo.TriMesh(sphere.vertices[used], faces.reshape(-1, 3))

maps = {
    "harmonic, boundary on a circle": geo.surface.parameterize(cap, "harmonic", boundary="circle"),
    "conformal (flip-free MIPS)": geo.surface.parameterize(cap, "conformal"),
}
fig, axes = plt.subplots(1, 2, figsize=(10, 4.6), layout="constrained")
high = max(float(np.max(p.distortion.conformal)) for p in maps.values())
for ax, (title, p) in zip(axes, maps.items(), strict=True):
    d = p.distortion
    shown = ax.tripcolor(p.uv[:, 0], p.uv[:, 1], cap.faces, facecolors=d.conformal, cmap="viridis", vmin=1.0, vmax=high)
    ax.triplot(p.uv[:, 0], p.uv[:, 1], cap.faces, color="white", linewidth=0.2)
    ax.set_aspect("equal")
    ax.set_title(f"{title}\nmean sigma1/sigma2 {d.mean_conformal:.3f}, {d.n_flipped} flipped")
    ax.set_xlabel("u")
    ax.set_ylabel("v")
fig.colorbar(shown, ax=axes, label="conformal distortion sigma1 / sigma2 (1 = angles kept)")
plt.show()
