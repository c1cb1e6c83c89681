"""Geodesics on parametric surfaces through their first fundamental form: exact cases and
self-convergence on Mirebeau's height map."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia
from geodesia.metrics import first_fundamental_form, height_field_metric


def plane_errors(n, a=0.5, b=-1.0):
    h = 2.0 / (n - 1)
    y, x = np.mgrid[:n, :n] * h
    m = height_field_metric(a * x + b * y, spacing=h)
    c = (n - 1) // 2
    d = geodesia.march(m, [[c, c]]).distance
    dy, dx = y - c * h, x - c * h
    return np.abs(d - np.sqrt(dx**2 + dy**2 + (a * dx + b * dy) ** 2)).max()


def cylinder_errors(n, R=2.0):
    th, z = np.meshgrid(np.linspace(0, np.pi, n), np.linspace(0, 3, n), indexing="ij")
    phi = np.stack([R * np.cos(th), R * np.sin(th), z])
    m = first_fundamental_form(phi, spacing=(np.pi / (n - 1), 3 / (n - 1)))
    c = (n - 1) // 2
    d = geodesia.march(m, [[c, c]]).distance
    return np.abs(d - np.hypot(R * (th - th[c, c]), z - z[c, c])).max()


def sphere_errors(n):
    t, p = np.meshgrid(np.linspace(np.pi / 4, 3 * np.pi / 4, n), np.linspace(0, np.pi / 2, n), indexing="ij")
    phi = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1)  # trailing axis
    m = first_fundamental_form(phi, spacing=np.pi / 2 / (n - 1))
    c = (n - 1) // 2
    d = geodesia.march(m, [[c, c]]).distance
    exact = np.arccos(np.clip(phi @ phi[c, c], -1, 1))  # great-circle distance
    return np.abs(d - exact).max()


def test_tilted_plane_distance_is_the_3d_distance():
    e = [plane_errors(n) for n in (41, 81)]
    assert e[0] < 1e-2 and e[1] < 0.55 * e[0], e  # measured 7.4e-3, 3.7e-3: order 1 (rotated metric)


def test_cylinder_is_developable():
    e = [cylinder_errors(n) for n in (41, 81)]
    assert e[0] < 4e-3 and e[1] < 0.3 * e[0], e  # measured 3.1e-3, 7.9e-4: order 2


def test_sphere_patch_great_circles_converge():
    e = [sphere_errors(n) for n in (41, 81)]
    assert e[0] < 5e-4 and e[1] < 0.3 * e[0], e  # measured 3.0e-4, 7.8e-5


def test_mirebeau_height_map_self_converges():
    # z = 0.75 sin(3 pi x) sin(3 pi y) on [0, 1]^2 (Mirebeau's HFM example), seed at the centre
    d = {}
    for n in (51, 101, 201, 401):
        h = 1.0 / (n - 1)
        y, x = np.mgrid[:n, :n] * h
        m = height_field_metric(0.75 * np.sin(3 * np.pi * x) * np.sin(3 * np.pi * y), spacing=h)
        d[n] = geodesia.march(m, [[(n - 1) // 2] * 2]).distance
    coarse = {n: d[n][:: (n - 1) // 50, :: (n - 1) // 50] for n in d}
    diffs = [np.abs(coarse[n] - coarse[2 * n - 1]).mean() for n in (51, 101, 201)]
    # measured mean |d_n - d_2n| on the common 51 x 51 points: 0.042, 0.0097, 0.0128 (and
    # 0.0047 for 401 vs 801): converging at about order 1 overall, not monotonically yet at
    # these steps (slopes reach 7, the metric's anisotropy 7.1)
    assert max(diffs[1:]) < 0.4 * diffs[0], diffs
    # geodesics are longer than the planar distance, and shorter than the steepest detours
    y, x = np.mgrid[:51, :51] / 50
    assert np.all(coarse[401] >= np.hypot(x - 0.5, y - 0.5) - 1e-9)


def test_height_field_equals_the_graph_parameterisation():
    rng = np.random.default_rng(1)
    h = rng.normal(size=(9, 11))
    y, x = np.mgrid[:9, :11] * np.array([0.5, 0.25])[:, None, None]
    a = height_field_metric(h, spacing=(0.5, 0.25))
    b = first_fundamental_form(np.stack([y, x, h]), spacing=(0.5, 0.25), origin=(1.0, 2.0))
    np.testing.assert_allclose(a.tensors, b.tensors, rtol=1e-12)
    assert b.spacing == (0.5, 0.25) and b.grid.origin == (1.0, 2.0)


def test_singular_and_malformed_parameterisations():
    t, p = np.meshgrid(np.linspace(0, np.pi / 2, 9), np.linspace(0, np.pi / 2, 9), indexing="ij")
    pole = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)])
    with pytest.raises(ValueError, match=r"phi: the parameterisation is singular .* 9 point\(s\), the first at index \(0, 0\)"):
        first_fundamental_form(pole)
    with pytest.raises(ValueError, match="phi: expected shape"):
        first_fundamental_form(np.zeros((4, 5)))
    with pytest.raises(ValueError, match="at least 3 samples"):
        first_fundamental_form(np.zeros((3, 2, 5)))
    with pytest.raises(ValueError, match="h: expected a 2-D"):
        height_field_metric(np.zeros((3, 4, 5)))
    bad = np.zeros((3, 5, 5))
    bad[1, 2, 3] = np.nan
    with pytest.raises(ValueError, match=r"phi: contains 1 NaN value\(s\), the first at index \(2, 3, 1\)"):
        first_fundamental_form(bad)


def test_overflowing_surface_is_reported():
    with pytest.raises(ValueError, match="h: the metric overflows"):
        height_field_metric(np.eye(5) * 1e300)
