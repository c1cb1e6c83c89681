"""A DTI-like field whose fibres follow a helix: the geodesic between the two ends of the
fibre must follow it (issue 3). The path is extracted by steepest descent along the
upwind geodesic flow -V = -D grad u (D = H^-1, index space), not along -grad u.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import map_coordinates

import geodesia

N = 48
R, PITCH, TURNS, RADIUS, KAPPA = 13.0, 3.0, 1.5, 3.0, 10.0  # voxel units


def helix(s):
    c = (N - 1) / 2
    return np.stack([4.0 + PITCH * s, c + R * np.sin(s), c + R * np.cos(s)], -1)  # (z, y, x)


def helix_field():
    s_dense = np.linspace(0, 2 * np.pi * TURNS, 4000)
    curve = helix(s_dense)
    tang = np.gradient(curve, axis=0)
    tang /= np.linalg.norm(tang, axis=1, keepdims=True)
    pts = np.indices((N, N, N), dtype=float).reshape(3, -1).T
    from scipy.spatial import cKDTree

    dist, nearest = cKDTree(curve).query(pts)
    v = tang[nearest]
    eye = np.eye(3)
    inside = dist <= RADIUS
    # step metric: cheap along the fibre inside the tube, expensive across and outside
    H = np.where(inside[:, None, None], v[:, :, None] * v[:, None, :] + KAPPA**2 * (eye - v[:, :, None] * v[:, None, :]), KAPPA**2 * eye)
    return H.reshape(N, N, N, 3, 3), curve


def descend(front, start, stop, step=0.4, max_steps=4000):
    """Steepest descent along -V = -D grad u; where u stops decreasing (at kinks of the
    discrete solution) it steps to the lowest point of the grid point's Selling stencil,
    which a causal scheme guarantees to be lower."""
    finite = np.isfinite(front.distance)
    u = np.where(finite, front.distance, 2 * front.distance[finite].max())
    flow = -geodesia.geodesic_flow(front)  # upwind D grad u, index space
    ui = lambda x: map_coordinates(u, x[:, None], order=1, mode="nearest")[0]  # noqa: E731
    _, stencil = front.metric.stencils()
    path = [np.asarray(start, float)]
    for _ in range(max_steps):
        x = path[-1]
        if np.linalg.norm(x - stop) < 1.5:
            break
        vel = np.array([map_coordinates(flow[..., k], x[:, None], order=1, mode="nearest")[0] for k in range(3)])
        nxt = x + step * vel / max(np.linalg.norm(vel), 1e-300)
        if not ui(nxt) < ui(x):
            base = np.round(x).astype(int)
            v = stencil[tuple(base)]
            cand = np.clip(np.concatenate([base + v, base - v]), 0, N - 1)
            nxt = cand[np.argmin(u[tuple(cand.T)])].astype(float)
        path.append(nxt)
    path.append(np.asarray(stop, float))
    return np.array(path)


def test_geodesic_follows_the_helix_fibre():
    H, curve = helix_field()
    metric = geodesia.RiemannianMetric(H)
    start, end = curve[0], curve[-1]
    front = geodesia.march(metric, [end], order=1)
    path = descend(front, start, end)
    from scipy.spatial import cKDTree

    d, _ = cKDTree(curve).query(path)
    assert np.linalg.norm(path[-2] - end) < 1.5 and len(path) > 100  # reached the other end
    # it stays inside the fibre bundle (hugging the inner wall of the turns, the shorter way)
    assert np.max(d) < RADIUS + 0.5 and np.mean(d) < RADIUS
    # an isotropic cost with the same tube shortcuts across the turns
    iso = np.where(np.linalg.norm(H - KAPPA**2 * np.eye(3), axis=(-2, -1)) > 0, 1.0, KAPPA)
    straight = geodesia.march(iso, [end])
    assert straight.distance[tuple(np.round(start).astype(int))] < front.distance[tuple(np.round(start).astype(int))]
