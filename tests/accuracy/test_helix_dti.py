"""A DTI-like field whose fibres follow a helix: the geodesic between the two ends of the
fibre must follow it (issue 3). The path is the library's own :func:`geodesia.minimal_path`
(a march from the end, the backtrack along the upwind geodesic flow -D grad u), as a user gets it.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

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
    H = np.where(
        inside[:, None, None], v[:, :, None] * v[:, None, :] + KAPPA**2 * (eye - v[:, :, None] * v[:, None, :]), KAPPA**2 * eye
    )
    return H.reshape(N, N, N, 3, 3), curve


@pytest.mark.parametrize("order", [1, 2])
def test_geodesic_follows_the_helix_fibre(order):
    H, curve = helix_field()
    metric = geodesia.RiemannianMetric(H)
    start, end = curve[0], curve[-1]
    path = geodesia.minimal_path(metric, [start, end], order=order)
    np.testing.assert_array_equal(path.points[[0, -1]], [start, end])
    assert len(path.points) > 100
    d, _ = cKDTree(curve).query(path.points)
    # it stays inside the fibre bundle (hugging the inner wall of the turns, the shorter way);
    # measured: max 3.12 / 3.00 and mean 1.51 / 1.53 voxels (orders 1 / 2), tube radius 3
    assert np.max(d) < RADIUS + 0.5 and np.mean(d) < 2.3
    # an isotropic cost with the same tube shortcuts across the turns
    iso = np.where(np.linalg.norm(H - KAPPA**2 * np.eye(3), axis=(-2, -1)) > 0, 1.0, KAPPA)
    assert geodesia.minimal_path(iso, [start, end]).geodesic_length < path.geodesic_length
