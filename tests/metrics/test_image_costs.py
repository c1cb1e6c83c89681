"""Isotropic costs from image values: intensity, gradient and background removal."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia
from geodesia.metrics import (
    IsotropicMetric,
    background_removal_cost,
    gradient_cost,
    intensity_cost,
)

from .synth import bar2d


def test_intensity_cost_formula_and_target():
    rng = np.random.default_rng(0)
    img = rng.uniform(10, 50, (6, 7, 8))
    m = intensity_cost(img, p=2.0, eps=1e-3, spacing=(2.0, 1.0, 0.5))
    f = (img - img.min()) / (img.max() - img.min())
    np.testing.assert_allclose(m.cost, 1e-3 + (1 - f) ** 2)
    assert m.spacing == (2.0, 1.0, 0.5)
    c = 30.0
    m = intensity_cost(img, c, normalize=False)
    np.testing.assert_allclose(m.cost, 1e-3 + np.abs(img - c))
    m = intensity_cost(img, c)
    np.testing.assert_allclose(m.cost, 1e-3 + np.abs(f - (c - img.min()) / (img.max() - img.min())))
    np.testing.assert_allclose(intensity_cost(img, "min").cost, 1e-3 + f)


def test_constant_images_give_uniform_costs():
    img = np.full((5, 6), 7.0)
    np.testing.assert_allclose(intensity_cost(img, eps=0.5).cost, 0.5)
    np.testing.assert_allclose(gradient_cost(img, 1.0, eps=0.1, p=-1).cost, 10.0)
    np.testing.assert_allclose(background_removal_cost(img, 2.0, eps=0.1, p=2).cost, 100.0)


def test_gradient_cost_edges_and_physical_sigma():
    img = np.zeros((30, 40))
    img[:, 20:] = 1.0
    avoid = gradient_cost(img, 1.0, p=1.0, eps=0.01)
    follow = gradient_cost(img, 1.0, p=-1.0, eps=0.01)
    assert avoid.cost.max() == pytest.approx(1.01) and avoid.cost[0, 0] == pytest.approx(0.01)
    assert np.argmax(avoid.cost[15]) in (19, 20) and np.argmin(follow.cost[15]) in (19, 20)
    # physical sigma and units: the smoothed step's derivative is the Gaussian density
    for spacing, n in ((1.0, 40), (0.5, 80), (0.25, 160)):
        step = np.zeros((12, n))
        step[:, n // 2 :] = 1.0
        x = np.arange(n) * spacing
        edge = (n // 2 - 0.5) * spacing
        w = gradient_cost(step, 2.0, spacing=(1.0, spacing), eps=0.01, normalize=False).cost[6]
        gauss = np.exp(-((x - edge) ** 2) / 8.0) / np.sqrt(8 * np.pi)
        inner = np.abs(x - edge) < 8
        np.testing.assert_allclose(w[inner], 0.01 + gauss[inner], atol=2e-3)
    # edge-following: a minimal front travels along the edge faster than across flat ground
    d = geodesia.march(follow, [[0, 20]]).distance
    assert d[29, 20] < d[0, 5]


def test_background_removal_cost_on_bright_and_dark_lines():
    img = bar2d(1.5, shape=(20, 41)) * 0.5 + 0.3
    bright = background_removal_cost(img, 4.0, eps=0.01)
    assert isinstance(bright, IsotropicMetric)
    assert bright.cost[10, 20] == pytest.approx(1 / 1.01, rel=0.02) and bright.cost[10, 2] == pytest.approx(100.0)
    dark = background_removal_cost(1.0 - img, 4.0, bright=False, eps=0.01)
    np.testing.assert_allclose(dark.cost, bright.cost, rtol=1e-9)
    f = (img - img.min()) / (img.max() - img.min())
    from scipy import ndimage as ndi

    ft = np.maximum(f - ndi.gaussian_filter(f, 4.0, mode="reflect", truncate=5.0), 0)
    np.testing.assert_allclose(bright.cost, (0.01 + ft / ft.max()) ** -1.0, rtol=1e-9)
