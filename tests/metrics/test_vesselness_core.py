"""The native vesselness core (issue 22) against the scipy.ndimage path it replaced: the same
responses to float32 round-off, the same best scales wherever a vessel responds, in 2-D and
3-D, isotropic and anisotropic, Frangi and Sato, with gamma given or automatic (kept terms or
two passes), on volumes thinner than the kernels; and the core's own argument checks."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia import _core
from geodesia._synthetic import synthetic_vessel_tree
from geodesia.metrics import _hessian, vesselness_filter

from . import scipy_vesselness
from .scipy_vesselness import vesselness_filter as scipy_vesselness_filter

RTOL_RESPONSE = 1e-5  # of the largest response: float32 sums (scipy sums in float64)
RTOL_SCALE = 1e-3  # relative, where the response is at least 1 % of the largest


def _tree() -> tuple[np.ndarray, tuple[float, float, float]]:
    tree = synthetic_vessel_tree((36, 52, 44), spacing=(1.5, 1.0, 1.0), seed=3)
    return tree.image, (1.5, 1.0, 1.0)


def _bars() -> np.ndarray:
    yy, xx = np.mgrid[:61, :53]
    img = np.exp(-((yy - 25 - 0.3 * xx) ** 2) / 8.0) + np.exp(-((xx - 30) ** 2) / 2.0)
    return img + 0.02 * np.random.default_rng(0).standard_normal(img.shape)


def _assert_same(new, old) -> None:
    top = float(old.response.max())
    assert top > 0
    assert np.abs(new.response - old.response).max() <= RTOL_RESPONSE * top
    on = old.response >= 1e-2 * top
    assert on.sum() > 50
    assert np.abs(new.scale[on] / old.scale[on] - 1).max() <= RTOL_SCALE
    # elsewhere (round-off responses) the best scale may differ, but rarely
    assert np.mean(np.abs(new.scale - old.scale) > 1e-3 * old.scale.max()) < 0.01
    np.testing.assert_allclose(new.radius, new.scale * (new.radius.max() / max(new.scale.max(), 1e-300)))


@pytest.mark.parametrize(
    ("method", "gamma", "bright"),
    [("frangi", None, True), ("frangi", 0.2, True), ("sato", None, True), ("frangi", None, False)],
)
def test_volume_matches_scipy_path(method, gamma, bright):
    img, h = _tree()
    if not bright:
        img = 1.0 - img
    kw = {"spacing": h, "method": method, "gamma": gamma, "bright": bright}
    _assert_same(vesselness_filter(img, [1.0, 2.0, 3.5], **kw), scipy_vesselness_filter(img, [1.0, 2.0, 3.5], **kw))


@pytest.mark.parametrize("method", ["frangi", "sato"])
def test_image_matches_scipy_path(method):
    img = _bars()
    kw = {"spacing": (0.7, 1.0), "method": method}
    _assert_same(vesselness_filter(img, [1, 2, 4], **kw), scipy_vesselness_filter(img, [1, 2, 4], **kw))


def test_thin_volume_reflects_as_scipy():
    """Axes shorter than the kernel radius (scipy's reflect repeats with period 2n)."""
    img, h = _tree()
    thin = np.ascontiguousarray(img[10:13])  # 3 slices, sigma 3 / 1.5 = 2 samples: radius 7
    new = vesselness_filter(thin, [1.5, 3.0], spacing=h)
    old = scipy_vesselness_filter(thin, [1.5, 3.0], spacing=h)
    assert np.abs(new.response - old.response).max() <= RTOL_RESPONSE * float(old.response.max())


def test_two_pass_gamma_equals_kept_terms(monkeypatch):
    """Frangi's automatic gamma without room to keep the terms: a norm pass, then the
    responses; bit for bit the kept-terms result, and the scipy path's two-pass one."""
    img, h = _tree()
    kept = vesselness_filter(img, [1.0, 2.0], spacing=h)
    steps: list[float] = []
    monkeypatch.setattr(_hessian, "KEEP_BYTES", 0)
    monkeypatch.setattr(scipy_vesselness, "_KEEP_BYTES", 0)
    two = vesselness_filter(img, [1.0, 2.0], spacing=h, progress=steps.append)
    np.testing.assert_array_equal(two.response, kept.response)
    np.testing.assert_array_equal(two.scale, kept.scale)
    assert steps == [0.25, 0.5, 0.75, 1.0]
    _assert_same(two, scipy_vesselness_filter(img, [1.0, 2.0], spacing=h))


def _call(**over):
    img = np.zeros((6, 7, 8), dtype=np.float32)
    kw = {
        "image": img,
        "spacing": np.ones(3),
        "sigma": 1.0,
        "sato": False,
        "alpha": 0.5,
        "beta": 0.5,
        "gamma": 1.0,
        "k": 0,
        "first": None,
        "s2": None,
        "best": None,
        "kbest": None,
        "before": None,
        "after": None,
        "prev": None,
    }
    kw.update(over)
    return _core.vesselness_scale(**kw)


@pytest.mark.parametrize(
    ("over", "exc"),
    [
        ({"best": np.zeros((6, 7, 8), np.float64), "kbest": np.zeros((6, 7, 8), np.int32)}, TypeError),
        ({"prev": np.zeros((6, 7, 16), np.float32)[:, :, ::2]}, TypeError),  # an output not contiguous
        ({"image": np.zeros(5, np.float32)}, ValueError),
        ({"image": np.zeros((0, 4), np.float32)}, ValueError),
        ({"spacing": np.ones(2)}, ValueError),
        ({"spacing": np.array([1.0, 0.0, 1.0])}, ValueError),
        ({"sigma": float("nan")}, ValueError),
        ({"sigma": 1e9}, ValueError),
        ({"first": np.zeros((6, 7, 8), np.float32)}, ValueError),  # s2 missing
        ({"first": np.zeros((6, 7, 9), np.float32), "s2": np.zeros((6, 7, 8), np.float32)}, ValueError),
        ({"best": np.zeros((6, 7, 8), np.float32)}, ValueError),  # the rest missing
        ({"k": -1}, ValueError),
        ({"scratch": np.zeros(3 * 6 * 7 * 8 - 1, np.float32)}, ValueError),  # 3 floats per voxel
        ({"scratch": np.zeros(3 * 6 * 7 * 8, np.float64)}, TypeError),
    ],
)
def test_core_checks_its_arguments(over, exc):
    with pytest.raises(exc):
        _call(**over)


def test_core_terms_of_a_constant_are_zero():
    first, s2 = np.ones((6, 7, 8), np.float32), np.ones((6, 7, 8), np.float32)
    assert _call(image=np.full((6, 7, 8), 3.0, np.float32), first=first, s2=s2) < 1e-20
    assert not first.any()
    assert float(s2.max()) < 1e-20


def _state(shape):
    return {
        "best": np.zeros(shape, np.float32),
        "kbest": np.zeros(shape, np.int32),
        "before": np.full(shape, np.nan, np.float32),
        "after": np.full(shape, np.nan, np.float32),
        "prev": np.zeros(shape, np.float32),
    }


def test_core_update_of_all_scales_matches_the_running_best():
    """vesselness_update folds K scales chunk by chunk: the running best of scipy_vesselness
    (_best_scale's rules) over the responses first * (1 - exp(-s2 / 2 gamma^2))."""
    rng = np.random.default_rng(1)
    shape = (3, 70000)  # more than one chunk of 2^16 voxels
    first = [np.where(rng.random(shape) < 0.3, rng.random(shape), 0).astype(np.float32) for _ in range(3)]
    s2 = [rng.random(shape).astype(np.float32) for _ in range(3)]
    got = _state(shape)
    _core.vesselness_update(first=first, s2=s2, gamma=0.4, sato=False, **got)
    resp = [f * (1 - np.exp(-q / np.float32(2 * 0.4**2))) for f, q in zip(first, s2, strict=True)]
    stack = np.stack([np.zeros(shape, np.float32), *resp])  # the initial best is 0
    k = np.argmax(stack, axis=0)  # the first maximum, as "v > best"
    kbest = np.maximum(k - 1, 0)
    best = np.take_along_axis(stack, k[None], 0)[0]
    pad = np.concatenate([stack, np.full((1, *shape), np.nan, np.float32)])
    before = np.where(k >= 2, np.take_along_axis(pad, np.maximum(k - 1, 0)[None], 0)[0], np.nan)
    after = np.take_along_axis(pad, (kbest + 2)[None], 0)[0]  # the next scale's (kbest 0 when none beat 0)
    np.testing.assert_array_equal(got["kbest"], kbest)
    np.testing.assert_allclose(got["best"], best, rtol=1e-6, atol=1.5e-7)  # 1 - exp(-s2 ...) in float32
    np.testing.assert_allclose(got["before"], before, rtol=1e-6, atol=1.5e-7)  # 1 - exp(-s2 ...) in float32
    np.testing.assert_allclose(got["after"], after, rtol=1e-6, atol=1.5e-7)  # 1 - exp(-s2 ...) in float32
    assert (kbest == 2).any() and (kbest == 0).any() and np.isfinite(after).any()


@pytest.mark.parametrize(
    "over",
    [{"first": [], "s2": []}, {"s2": [np.zeros((2, 3), np.float32)] * 2}, {"first": [np.zeros((2, 4), np.float32)]}],
)
def test_core_update_checks_its_arguments(over):
    kw = {"first": [np.zeros((2, 3), np.float32)], "s2": [np.zeros((2, 3), np.float32)], "gamma": 1.0, "sato": False}
    kw.update(over)
    with pytest.raises(ValueError):
        _core.vesselness_update(**kw, **_state((2, 3)))
