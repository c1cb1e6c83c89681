"""The upwind geodesic flow V = D grad u exported for path extraction."""

from __future__ import annotations

import numpy as np

import geodesia


def angles_to_radial(v, seed, keep):
    idx = np.indices(v.shape[:-1], dtype=float)
    r = np.stack([idx[k] - seed[k] for k in range(len(seed))], -1)
    cos = np.sum(v * r, -1) / (np.linalg.norm(v, axis=-1) * np.linalg.norm(r, axis=-1) + 1e-300)
    return np.arccos(np.clip(cos[keep], -1, 1))


def test_isotropic_flow_is_radial_and_scaled_by_the_cost():
    n, seed = 61, (30, 30)
    front = geodesia.march(np.full((n, n), 2.0), [seed])
    v = geodesia.geodesic_flow(front)
    r = np.hypot(*(np.indices((n, n)) - np.array(seed)[:, None, None]))
    keep = r > 5
    assert np.median(angles_to_radial(v, seed, keep)) < 0.05
    # |V| = |grad u| / W^2 = 1 / W for the cost W = 2 (upwind differences: a few % off)
    np.testing.assert_allclose(np.median(np.linalg.norm(v, axis=-1)[keep]), 0.5, rtol=0.05)
    assert np.all(v[seed] == 0)


def test_riemannian_flow_follows_d_grad_u_not_grad_u():
    # constant metric: D grad u0 = (x - s) / u0 is radial in index space, grad u0 is not
    theta, kappa, n = 0.4, 6.0, 61
    q = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    M = q @ np.diag([kappa**2, 1.0]) @ q.T
    seed = (30, 30)
    front = geodesia.march(geodesia.RiemannianMetric(np.broadcast_to(M, (n, n, 2, 2))), [seed])
    v = geodesia.geodesic_flow(front)
    r = np.hypot(*(np.indices((n, n)) - np.array(seed)[:, None, None]))
    keep = (r > 5) & (r < 25)
    assert np.median(angles_to_radial(v, seed, keep)) < 0.1
    grad = np.stack(np.gradient(front.distance), -1)
    assert np.median(angles_to_radial(grad, seed, keep)) > 0.3  # -grad u is the wrong direction


def test_flow_is_zero_where_unreached():
    cost = np.ones((10, 10))
    cost[:, 5] = np.inf
    v = geodesia.geodesic_flow(geodesia.march(cost, [[2, 2]]))
    assert np.all(v[:, 5:] == 0)
