"""Sizing fields and the rasterisation / L2 fits of geodesia.meshing, against exact values."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia.meshing import (
    blend_metrics,
    edge_metric,
    fit_p0,
    fit_p1,
    gradation,
    hessian_metric,
    image_metric,
    metric_complexity,
    rasterize,
    render_p1,
    scale_to_budget,
)
from geodesia.meshing.triangulate import delaunay_faces


def _random_mesh(h: int, w: int, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    inner = rng.uniform([0.5, 0.5], [h - 1.5, w - 1.5], (n, 2))
    border = np.array([[0, w / 2], [h - 1, w / 3], [h / 2, 0], [h / 3, w - 1]])
    pts = np.vstack([[[0, 0], [0, w - 1], [h - 1, 0], [h - 1, w - 1]], border, inner])
    return pts, delaunay_faces(pts)


def test_hessian_metric_of_a_quadratic_is_its_absolute_hessian():
    r, c = np.mgrid[:40, :40].astype(float)
    f = 2.0 * r**2 - 3.0 * r * c - 1.0 * c**2  # H = [[4, -3], [-3, -2]], eigenvalues -3.7, 5.7
    m = hessian_metric(f, sigma=1.5)[20, 20]
    want = np.linalg.eigh(np.array([[4.0, -3.0], [-3.0, -2.0]]))
    exact = want[1] @ np.diag(np.abs(want[0])) @ want[1].T
    np.testing.assert_allclose(m, exact, atol=0.08)  # sampled Gaussian derivatives: 0.053 measured


def test_lp_hessian_metric_scales_by_the_determinant():
    r, c = np.mgrid[:40, :40].astype(float)
    f = 3.0 * r**2 + c**2
    inf, two = hessian_metric(f, 1.5)[20, 20], hessian_metric(f, 1.5, p=2.0)[20, 20]
    np.testing.assert_allclose(two, inf * np.linalg.det(inf) ** (-1 / 6), rtol=1e-9)


def test_edge_metric_is_short_across_and_long_along_an_edge():
    img = np.zeros((30, 30))
    img[:, 15:] = 100.0  # edge along the rows: the gradient is along the columns
    m = edge_metric(img, anisotropy=5.0)[15, 15]
    w, v = np.linalg.eigh(m)
    assert abs(v[1, 1]) > 0.99  # the large eigenvalue is across the edge
    assert w[1] / w[0] == pytest.approx(25.0, rel=0.05)  # length ratio 5 where coherence is 1


def test_scale_to_budget_hits_the_vertex_count_and_bounds():
    m = edge_metric(np.add.outer(np.arange(50.0), np.arange(50.0)) ** 1.5, anisotropy=20.0)
    out = scale_to_budget(m, 300, h_min=1.0, anisotropy=6.0)
    assert metric_complexity(out) == pytest.approx(300, rel=0.01)
    w = np.linalg.eigvalsh(out)
    assert w.max() <= 1.0 + 1e-9  # sizes >= 1 pixel
    assert np.sqrt(w[..., 1] / w[..., 0]).max() <= 6.0 + 1e-6


def test_blend_weights_share_the_complexity():
    a = np.broadcast_to(np.eye(2), (10, 10, 2, 2))
    b = np.broadcast_to(4 * np.eye(2), (10, 10, 2, 2))
    mixed = blend_metrics(a, b, 0.25)
    assert metric_complexity(mixed) == pytest.approx(metric_complexity(a) / metric_complexity(a), rel=1e-12)


def test_gradation_bounds_the_growth_of_the_largest_size():
    m = np.broadcast_to(np.eye(2) / 400.0, (41, 41, 2, 2)).copy()  # size 20
    m[20, 20] = np.eye(2)  # size 1
    g = gradation(m, beta=0.25)
    h = 1.0 / np.sqrt(np.linalg.eigvalsh(g)[..., 0])
    r, c = np.mgrid[:41, :41]
    assert h[20, 20] == pytest.approx(1.0)
    assert h[20, 32] == pytest.approx(1.0 + 0.25 * 12)  # along a row: 12 steps
    assert (h <= 20.0 + 1e-9).all() and (h <= 1.0 + 0.25 * np.hypot(r - 20, c - 20) * 1.09).all()


def test_image_metric_is_spd_and_near_the_budget():
    r, c = np.mgrid[:48, :48]
    m = image_metric(100.0 * (np.hypot(r - 20, c - 25) < 12), 150)
    assert (np.linalg.eigvalsh(m) > 0).all()
    assert 100 < metric_complexity(m) < 225


def test_raster_covers_every_pixel_once():
    pts, faces = _random_mesh(23, 31, 40)
    r = rasterize(pts, faces, (23, 31))
    assert r.covered and np.array_equal(r.pixel, np.arange(23 * 31))
    assert r.weights.min() > -1e-9 and np.allclose(r.weights.sum(axis=1), 1.0)


def test_render_p1_matches_matplotlib_linear_interpolation():
    mtri = pytest.importorskip("matplotlib.tri")
    pts, faces = _random_mesh(20, 24, 30, seed=3)
    values = np.random.default_rng(1).uniform(0, 255, len(pts))
    mine = render_p1(rasterize(pts, faces, (20, 24)), values)
    r, c = np.mgrid[:20, :24]
    ref = mtri.LinearTriInterpolator(mtri.Triangulation(pts[:, 1], pts[:, 0], faces), values)(c, r)
    np.testing.assert_allclose(mine, np.asarray(ref), atol=1e-9)


def test_p1_fit_reproduces_linear_images_and_p0_takes_means():
    pts, faces = _random_mesh(30, 30, 25, seed=2)
    r, c = np.mgrid[:30, :30]
    lin = 3.0 + 2.0 * r - 0.5 * c
    ras = rasterize(pts, faces, (30, 30))
    v = fit_p1(ras, lin)
    np.testing.assert_allclose(v, 3.0 + 2.0 * pts[:, 0] - 0.5 * pts[:, 1], atol=1e-6)
    p0 = fit_p0(ras, lin)
    t = ras.face[0]
    assert p0[t] == pytest.approx(lin.ravel()[ras.pixel[ras.face == t]].mean())


def test_p1_fit_is_the_least_squares_solution():
    pts, faces = _random_mesh(16, 16, 12, seed=4)
    img = np.random.default_rng(5).uniform(0, 255, (16, 16))
    ras = rasterize(pts, faces, (16, 16))
    a = ras.matrix().toarray()
    ref = np.linalg.lstsq(a, img.ravel(), rcond=None)[0]
    np.testing.assert_allclose(fit_p1(ras, img), ref, atol=1e-6)


def test_bad_arguments_name_themselves():
    with pytest.raises(ValueError, match="points"):
        rasterize(np.zeros((3, 3)), [[0, 1, 2]], (4, 4))
    with pytest.raises(ValueError, match="faces"):
        rasterize(np.zeros((3, 2)), [[0, 1, 5]], (4, 4))
    with pytest.raises(ValueError, match="sigma"):
        hessian_metric(np.zeros((8, 8)), 0.1)
    with pytest.raises(ValueError, match="image"):
        hessian_metric(np.zeros(8))
    with pytest.raises(ValueError, match="n"):
        scale_to_budget(np.broadcast_to(np.eye(2), (4, 4, 2, 2)), 0)
