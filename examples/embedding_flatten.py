"""Geodesic distances turned into coordinates (Peyre's course "Parameterization and
flattening", second half): a rolled sheet flattened by SMACOF of its mesh fast-marching
distances, and a library of translated images laid out by Isomap. Writes
``docs/embedding.png``.

    python examples/embedding_flatten.py
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import scipy.ndimage as ndi
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from geodesia.data import swiss_roll
from geodesia.embedding import isomap
from geodesia.surface import flatten

OUT = Path(__file__).resolve().parents[1] / "docs" / "embedding.png"

mesh, sheet = swiss_roll(60, 20, width=25.0)
flat = flatten(mesh)
print(flat)

base = np.zeros((48, 48))
base[14:22, 12:26] = 1.0
base[18:30, 16:20] = 1.0
base = ndi.gaussian_filter(base, 2.0)
offsets = np.array([(i, j) for i in range(12) for j in range(12)], dtype=float)
images = np.stack([ndi.shift(base, o, order=1) for o in offsets])
layout = isomap(images.reshape(len(images), -1), 8, 2)
print(layout)

fig = plt.figure(figsize=(15, 4.6))
colour = sheet[:, 0]
ax = fig.add_subplot(1, 4, 1, projection="3d")
tris = mesh.vertices[mesh.faces][:, :, [0, 2, 1]]  # y (across the sheet) drawn as depth
shade = plt.cm.viridis(colour[mesh.faces].mean(axis=1) / colour.max())
ax.add_collection3d(Poly3DCollection(tris, facecolors=shade, edgecolors="k", linewidths=0.1))
lo, hi = tris.reshape(-1, 3).min(axis=0), tris.reshape(-1, 3).max(axis=0)
ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]))
ax.set_title("a rolled sheet (mesh),\ncoloured by its unrolled length")
ax.set_axis_off()
ax = fig.add_subplot(1, 4, 2)
ax.tripcolor(flat.uv[:, 0], flat.uv[:, 1], mesh.faces, colour, cmap="viridis", edgecolors="k", linewidth=0.1)
ax.set_aspect("equal")
ax.set_title(f"flattened by SMACOF\nstress {flat.stress:.1e}, {flat.distortion.n_flipped} flipped faces")
ax.set_axis_off()
ax = fig.add_subplot(1, 4, 3)
ax.imshow(np.block([[images[i * 12 + j] for j in (0, 5, 11)] for i in (0, 5, 11)]), cmap="gray")
ax.set_title("the image library:\none image shifted on a 12 x 12 grid")
ax.set_axis_off()
ax = fig.add_subplot(1, 4, 4)
ax.scatter(*layout.coords.T, c=offsets[:, 0], cmap="viridis", s=18)
for k in (0, 11, 132, 143):
    ax.annotate(f"shift {tuple(int(v) for v in offsets[k])}", layout.coords[k], fontsize=8)
ax.set_aspect("equal")
ax.set_title("Isomap of the 144 images (k = 8):\nthe grid of shifts, up to an affine map")
fig.tight_layout()
fig.savefig(OUT, dpi=90)
print(f"wrote {OUT}")
