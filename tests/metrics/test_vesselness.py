"""Multiscale vesselness: radius calibration, the cost metric, and a cross-check with
scikit-image's Frangi filter."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia
from geodesia.data import synthetic_vessels_2d
from geodesia.metrics import (
    RADIUS_FACTOR,
    IsotropicMetric,
    Vesselness,
    vesselness,
    vesselness_filter,
)

from .synth import bar2d, cylinder3d

RADII = [1.5, 2.0, 3.0, 4.5, 6.0]  # in voxels of the coarsest cross-section axis
SIGMAS = np.geomspace(0.75, 8.0, 12)


@pytest.mark.parametrize(
    ("spacing", "blur"), [((1.0, 1.0), 0.0), ((1.0, 1.0), 0.5), ((0.5, 1.0), 0.0), ((1.0, 0.6), 0.5)]
)
def test_bar_radius_2d(spacing, blur):
    h = spacing[1]  # the bar runs along axis 0; its cross-section is sampled along axis 1
    for r in RADII:
        img = bar2d(r * h, spacing, blur=blur * h)
        v = vesselness_filter(img, SIGMAS * h, spacing=spacing)
        est = v.radius[7, 30]
        assert abs(est / (r * h) - 1) < 0.09, (r, est / h)  # measured at most 0.0645 (r = 2, blurred)
        assert v.scale[7, 30] == pytest.approx(est / RADIUS_FACTOR[2])


@pytest.mark.parametrize(
    ("spacing", "blur"), [((1.0, 1.0, 1.0), 0.0), ((2.0, 1.0, 1.0), 0.5), ((1.0, 0.7, 1.0), 0.0)]
)
def test_cylinder_radius_3d(spacing, blur):
    h = max(spacing[1:])
    for r in RADII:
        img = cylinder3d(r * h, spacing, blur=blur * h)
        v = vesselness_filter(img, SIGMAS * h, spacing=spacing)
        est = v.radius[3, 20, 20]
        assert abs(est / (r * h) - 1) < 0.1, (r, est / h)  # measured at most 0.0719 (r = 1.5)


def test_oblique_bar_on_anisotropic_grid():
    # a bar at 30 degrees (physical) through the centre, on a grid with spacing (1.0, 0.6)
    spacing, r = (1.0, 0.6), 3.0
    sub = 6
    y = ((np.arange(61 * sub) + 0.5) / sub - 0.5 - 30) * spacing[0]
    x = ((np.arange(81 * sub) + 0.5) / sub - 0.5 - 40) * spacing[1]
    d = np.abs(np.cos(np.pi / 6) * y[:, None] - np.sin(np.pi / 6) * x[None, :])
    img = (d <= r).reshape(61, sub, 81, sub).mean((1, 3))
    v = vesselness_filter(img, SIGMAS, spacing=spacing)
    assert abs(v.radius[30, 40] / r - 1) < 0.15


def test_dark_vessels_and_sato():
    img = bar2d(3.0)
    bright = vesselness_filter(img, [1, 2, 4])
    dark = vesselness_filter(1.0 - img, [1, 2, 4], bright=False)
    np.testing.assert_allclose(bright.response, dark.response, atol=1e-6)
    assert vesselness_filter(1.0 - img, [1, 2, 4]).response[7, 30] == 0  # wrong polarity
    sato = vesselness_filter(img, SIGMAS, method="sato")
    assert abs(sato.radius[7, 30] / 3.0 - 1) < 0.25
    assert sato.response[7, 30] > 10 * sato.response[7, 5]


def test_metric_carries_grid_radius_and_routes_along_the_vessel():
    img = bar2d(2.0, (0.5, 0.5), shape=(40, 41))
    m = vesselness(img, [0.5, 1, 2], spacing=(0.5, 0.5), origin=(1.0, 2.0), eps=1e-2, p=1)
    assert isinstance(m, IsotropicMetric) and m.spacing == (0.5, 0.5) and m.grid.origin == (1.0, 2.0)
    assert m.radius.shape == img.shape and m.radius[20, 20] == pytest.approx(2.0, rel=0.25)
    assert m.cost.min() == pytest.approx(1 / 1.01) and m.cost.max() <= 100.0 + 1e-9
    d = geodesia.march(m, [[0, 20]]).distance
    assert d[39, 20] < 25.0 < 10 * 25.0 < d[0, 0]  # 19.5 along at cost ~1 vs 10 across the background


def test_constant_image_and_progress():
    v = vesselness_filter(np.full((9, 9, 9), 3.7), [1, 2])
    assert not v.response.any() and not v.radius.any() and not v.scale.any()
    calls = []
    vesselness_filter(bar2d(2.0), [1, 2], progress=calls.append)
    assert calls == [0.5, 1.0]  # one Hessian pass per scale (automatic gamma from the kept terms)
    calls.clear()
    vesselness_filter(bar2d(2.0), [1, 2], gamma=0.1, progress=calls.append)
    assert calls == [0.5, 1.0]
    m = vesselness(np.zeros((5, 6)), [1.0], eps=0.1, p=2)
    np.testing.assert_allclose(m.cost, 100.0)
    assert isinstance(v, Vesselness)
    with pytest.raises(AttributeError):
        v.response = None  # frozen


def _corr(a, b):
    return float(np.corrcoef(a.ravel(), b.ravel())[0, 1])


def test_matches_skimage_frangi_scale_by_scale():
    frangi = pytest.importorskip("skimage.filters").frangi
    img = synthetic_vessels_2d((128, 128), seed=3)
    sigmas = [1.0, 1.5, 2.25, 3.4]
    gamma = 0.05  # ours, in scale-normalised units; skimage's Hessian is not normalised
    ours, theirs = [], []
    for s in sigmas:
        ours.append(vesselness_filter(img, [s], gamma=gamma).response)
        theirs.append(frangi(img, sigmas=[s], gamma=gamma / s**2, black_ridges=False, mode="reflect"))
        assert _corr(ours[-1], theirs[-1]) > 0.99
        assert np.abs(ours[-1] - theirs[-1]).max() < 4.8e-6 * theirs[-1].max()  # measured at most 3.42e-6 (max ~1)
    ours, theirs = np.array(ours), np.array(theirs)
    vessel = theirs.max(0) > 0.2 * theirs.max()
    same = np.argmax(ours, 0)[vessel] == np.argmax(theirs, 0)[vessel]
    assert same.mean() > 0.97
    # the multiscale filters with their own defaults agree broadly too (different gamma)
    assert _corr(vesselness_filter(img, sigmas).response, frangi(img, sigmas=sigmas, black_ridges=False)) > 0.8


@pytest.mark.parametrize("d", [2, 3])
def test_closed_form_eigenvalues_match_lapack(d):
    from geodesia.metrics._filters import sym_eigvals

    rng = np.random.default_rng(d)
    a = rng.normal(size=(4000, d, d)) * np.exp(rng.uniform(-5, 5, (4000, 1, 1)))
    a = a + np.swapaxes(a, 1, 2)
    a[:10] = np.eye(d) * 3.0  # degenerate: one triple eigenvalue
    a[10:20] = np.diag([1.0, 1.0, -2.0][:d])  # a double one
    iu = np.triu_indices(d)
    lam = sym_eigvals([a[:, i, j] for i, j in zip(*iu, strict=True)])
    ref = np.linalg.eigvalsh(a)
    scale = np.abs(ref).max(axis=1, keepdims=True)
    assert (np.abs(lam - ref) / scale).max() < 1e-9


def test_radius_between_voxels():
    # centreline half a voxel off the grid: the nearest voxel reads a little high
    worst = {}
    for r in RADII:
        v2 = vesselness_filter(bar2d(r, offset=0.5), SIGMAS)
        v3 = vesselness_filter(cylinder3d(r, offset=0.5), SIGMAS)
        worst[r] = max(abs(v2.radius[7, 30:32].mean() / r - 1), abs(v3.radius[3, 20:22, 20:22].mean() / r - 1))
    # measured: 0.208 at r = 1.5 (3D), at most 0.0317 from r = 2
    assert all(e < 0.045 for r, e in worst.items() if r >= 2) and worst[1.5] < 0.3, worst
