"""Structure-tensor metrics: the cheap direction follows the structure, and so do geodesics."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia
from geodesia.metrics import (
    IsotropicMetric,
    RiemannianMetric,
    structure_tensor,
    structure_tensor_metric,
)


def cheap_direction(m: RiemannianMetric) -> np.ndarray:
    _, vec = np.linalg.eigh(m.tensors)
    return vec[..., :, 0]  # eigenvector of the smallest eigenvalue: the cheapest step


def test_oblique_line_on_anisotropic_grid():
    spacing = (1.0, 0.6)
    phi = np.deg2rad(30.0)
    u = np.array([np.sin(phi), np.cos(phi)])  # line direction in (y, x), physical
    y, x = np.meshgrid((np.arange(61) - 30) * spacing[0], (np.arange(81) - 40) * spacing[1], indexing="ij")
    dist = -u[1] * y + u[0] * x
    img = np.exp(-(dist**2) / (2 * 1.5**2))
    m = structure_tensor_metric(img, 1.0, 3.0, alpha=20.0, spacing=spacing)
    near = (np.abs(dist) < 3) & (np.abs(y) < 20) & (np.abs(x) < 20)
    cos = np.abs(cheap_direction(m)[near] @ u)
    assert cos.min() > 0.99, cos.min()
    ev = np.linalg.eigvalsh(m.tensors)
    kappa = np.sqrt(ev[..., 1] / ev[..., 0])
    assert kappa.max() <= 20.0 * (1 + 1e-9) and np.median(kappa[near]) > 10
    np.testing.assert_allclose(ev[..., 0] * ev[..., 1], 1.0, rtol=1e-9)  # det H = 1 in 2-D
    # geodesic distance along the line is smaller than across, for the same length 12
    c = np.array([30.0, 40.0])
    step = 12 * u / spacing
    across = 12 * np.array([-u[1], u[0]]) / spacing
    d = geodesia.march(m, [c]).distance
    along_d = d[tuple(np.round(c + step).astype(int))]
    across_d = d[tuple(np.round(c + across).astype(int))]
    assert along_d < 0.5 * across_d, (along_d, across_d)


def test_concentric_circles_follow_and_cross():
    yy, xx = np.mgrid[:81, :81] - 40.0
    img = np.cos(2 * np.pi * np.hypot(yy, xx) / 6.0)
    seed = np.array([40.0, 60.0])  # radius 20 on the x axis
    theta = 2 * np.arcsin(10 / 40)  # chord 10 on the ring
    ring = np.array([40 + 20 * np.sin(theta), 40 + 20 * np.cos(theta)])
    radial = np.array([40.0, 70.0])  # 10 further out
    out = {}
    for mode in ("follow", "cross"):
        m = structure_tensor_metric(img, 1.0, 2.0, alpha=10.0, mode=mode)
        d = geodesia.march(m, [seed]).distance
        out[mode] = (d[tuple(np.round(ring).astype(int))], d[tuple(np.round(radial).astype(int))])
    assert out["follow"][0] < 0.5 * out["follow"][1]
    assert out["cross"][1] < 0.5 * out["cross"][0]


def test_tube_in_3d():
    u = np.array([2.0, 1.0, 1.0]) / np.sqrt(6.0)
    zz, yy, xx = np.mgrid[:25, :25, :25] - 12.0
    p = np.stack([zz, yy, xx], -1)
    r2 = (p**2).sum(-1) - (p @ u) ** 2
    img = np.exp(-r2 / (2 * 2.0**2))
    m = structure_tensor_metric(img, 1.0, 2.0, alpha=8.0)
    near = (r2 < 4) & ((p**2).sum(-1) < 64)
    assert np.abs(cheap_direction(m)[near] @ u).min() > 0.98
    d = geodesia.march(m, [[12, 12, 12]]).distance
    along = np.round(12 + 8 * u).astype(int)
    n = np.cross(u, [0.0, 0.0, 1.0])
    across = np.round(12 + 8 * n / np.linalg.norm(n)).astype(int)
    assert d[tuple(along)] < 0.6 * d[tuple(across)]


def test_constant_image_and_base_cost():
    w = np.full((10, 12), 3.0)
    m = structure_tensor_metric(np.ones((10, 12)), 1.0, 1.0, cost=IsotropicMetric(w), spacing=(0.5, 1.0))
    np.testing.assert_allclose(m.tensors, np.broadcast_to(9.0 * np.eye(2), (10, 12, 2, 2)))
    assert m.spacing == (0.5, 1.0)
    with pytest.raises(ValueError, match="cost: shape"):
        structure_tensor_metric(np.ones((10, 12)), 1.0, 1.0, cost=np.ones((3, 3)))
    with pytest.raises(ValueError, match="cost: 1 value"):
        structure_tensor_metric(np.ones((4, 4)), 1.0, 1.0, cost=np.where(np.eye(4, dtype=bool) & (np.arange(4) == 2), 0.0, 1.0))
    with pytest.raises(ValueError, match="alpha"):
        structure_tensor_metric(np.ones((4, 4)), 1.0, 1.0, alpha=0.5)
    with pytest.raises(ValueError, match="mode"):
        structure_tensor_metric(np.ones((4, 4)), 1.0, 1.0, mode="along")


def test_structure_tensor_is_physical():
    # f = 2 x (physical): the gradient is (0, 2) whatever the spacing
    for spacing in (1.0, 0.25):
        x = np.arange(80) * spacing
        t = structure_tensor(np.tile(2 * x, (10, 1)), 1.0, 1.0, spacing=(1.0, spacing))
        np.testing.assert_allclose(t[5, 40], [[0, 0], [0, 4]], atol=1e-4)
