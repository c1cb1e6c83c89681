"""
Anisotropic (Riemannian) distance
=================================

A Riemannian metric is a field of symmetric positive definite tensors ``H``: a step ``v``
has length ``sqrt(v^T H v)``. With a constant tensor the distance balls are ellipses; with
tensors that are cheap along circles around the centre, fronts wind around it. Grid
spacing is physical (mm here).
"""

import matplotlib.pyplot as plt
import numpy as np

import geodesia as geo

n, spacing = 121, (0.5, 0.5)
y, x = (np.mgrid[:n, :n] - n // 2) * 0.5  # mm, centred
centre = [[n // 2, n // 2]]

constant = np.broadcast_to([[4.0, 1.0], [1.0, 1.0]], (n, n, 2, 2))

# steps along the circles around the centre (the tangent t) cost 5 times less than across
r = np.maximum(np.hypot(y, x), 1e-9)
t = np.stack([x / r, -y / r], axis=-1)  # (ty, tx): tangent to the circles
normal = np.stack([y / r, x / r], axis=-1)
swirl = 0.2 * t[..., :, None] * t[..., None, :] + 5.0 * normal[..., :, None] * normal[..., None, :]
swirl[n // 2, n // 2] = np.eye(2)  # the centre has no tangent
seed = [[n // 2, n // 2 + 30]]

fig, axes = plt.subplots(1, 2, figsize=(10, 4.6), layout="constrained")
for ax, tensors, source, title in (
    (axes[0], constant, centre, "constant tensor [[4, 1], [1, 1]]"),
    (axes[1], swirl, seed, "cheap along circles around the centre"),
):
    front = geo.march(geo.RiemannianMetric(tensors, spacing=spacing), source, order=2)
    extent = (x.min(), x.max(), y.max(), y.min())
    shown = ax.imshow(front.distance, cmap="viridis", extent=extent)
    ax.contour(x, y, front.distance, levels=10, colors="white", linewidths=0.6)
    ax.plot(x[0, source[0][1]], y[source[0][0], 0], "r*", markersize=12, label="seed")
    fig.colorbar(shown, ax=ax, label="Riemannian distance (mm)")
    ax.set_title(title)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.legend(loc="lower left")
plt.show()
