"""Bad input to the metric builders: messages that name the argument, and hypothesis
property tests (random, mostly invalid input only works or raises ValueError / TypeError)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from geodesia.metrics import (
    background_removal_cost,
    dti_metric,
    first_fundamental_form,
    gradient_cost,
    height_field_metric,
    intensity_cost,
    structure_tensor_metric,
    vesselness,
    vesselness_filter,
)

BUILDERS = {
    "intensity": lambda img, **kw: intensity_cost(img, **kw),
    "gradient": lambda img, **kw: gradient_cost(img, 1.0, **kw),
    "background": lambda img, **kw: background_removal_cost(img, 2.0, **kw),
    "vesselness": lambda img, **kw: vesselness(img, [1.0, 2.0], **kw),
    "vesselness_filter": lambda img, **kw: vesselness_filter(img, [1.0], **kw),
    "structure_tensor": lambda img, **kw: structure_tensor_metric(img, 1.0, 1.0, **kw),
}


@pytest.mark.parametrize("name", BUILDERS)
def test_wrong_ndim_nan_dtype_and_spacing(name):
    build = BUILDERS[name]
    with pytest.raises(ValueError, match=r"image: expected a 2-D or 3-D array, got 1 dimension"):
        build(np.ones(5))
    with pytest.raises(ValueError, match=r"image: expected a 2-D or 3-D array, got 4 dimension"):
        build(np.ones((2, 3, 4, 5)))
    img = np.ones((6, 7))
    img[2, 3] = img[4, 1] = np.nan
    with pytest.raises(ValueError, match=r"image: contains 2 NaN value\(s\), the first at index \(2, 3\)"):
        build(img)
    img[:] = 1.0
    img[5, 6] = np.inf
    with pytest.raises(ValueError, match=r"image: contains 1 infinite value\(s\), the first at index \(5, 6\)"):
        build(img)
    with pytest.raises(TypeError, match="image: expected a real numeric array"):
        build(np.ones((4, 4), dtype=complex))
    with pytest.raises(TypeError, match="image"):
        build([[1.0, 2.0], [3.0]])
    with pytest.raises(ValueError, match="image: the array is empty"):
        build(np.ones((0, 4)))
    with pytest.raises(ValueError, match="spacing"):
        build(np.ones((4, 4)), spacing=(1.0, -1.0))
    with pytest.raises(ValueError, match="spacing"):
        build(np.ones((4, 4)), spacing=(1.0, 1.0, 1.0))
    build(np.eye(5, dtype=bool))  # booleans are 0 / 1


@pytest.mark.parametrize("sigma", [0.0, -1.0, math.nan, math.inf])
def test_non_positive_scales(sigma):
    img = np.ones((6, 6))
    with pytest.raises(ValueError, match="sigma: must be finite and > 0"):
        gradient_cost(img, sigma)
    with pytest.raises(ValueError, match="sigma: must be finite and > 0"):
        background_removal_cost(img, sigma)
    with pytest.raises(ValueError, match="sigmas: scales must be finite and > 0"):
        vesselness(img, [1.0, sigma])
    with pytest.raises(ValueError, match="rho: must be finite and > 0"):
        structure_tensor_metric(img, 1.0, sigma)
    with pytest.raises(ValueError, match="eps: must be finite and > 0"):
        intensity_cost(img, eps=sigma)


def test_other_arguments():
    img = np.ones((6, 6))
    with pytest.raises(ValueError, match="sigmas: scales must be distinct"):
        vesselness(img, [1.0, 1.0])
    with pytest.raises(ValueError, match="sigmas: expected one or more"):
        vesselness(img, [])
    with pytest.raises(TypeError, match="sigmas"):
        vesselness(img, "big")
    with pytest.raises(ValueError, match="method"):
        vesselness(img, [1.0], method="meijering")
    with pytest.raises(TypeError, match="bright"):
        vesselness(img, [1.0], bright="yes")
    with pytest.raises(TypeError, match="progress"):
        vesselness(img, [1.0], progress=3)
    with pytest.raises(ValueError, match="target"):
        intensity_cost(img, "middle")
    with pytest.raises(TypeError, match="target"):
        intensity_cost(img, [1.0])
    with pytest.raises(ValueError, match="p: must be non-zero"):
        gradient_cost(img, 1.0, p=0)
    with pytest.raises(ValueError, match="p: the cost underflows"):
        background_removal_cost(np.eye(8), 1.0, p=1e4, eps=0.5)
    with pytest.raises(ValueError, match="float32 range"):
        vesselness_filter(np.eye(8) * 1e35, [1.0])


SPECIAL = [math.nan, math.inf, -math.inf, 0.0, -1.0, 1e300, -1e300, 1e-300, 1.0, 2.5]
elements = st.one_of(st.sampled_from(SPECIAL), st.floats(-10, 10), st.floats(allow_nan=True, allow_infinity=True))
images = hnp.arrays(np.float64, hnp.array_shapes(min_dims=1, max_dims=4, min_side=1, max_side=6), elements=elements)
numbers = st.one_of(st.sampled_from([math.nan, math.inf, -1.0, 0.0, 1e-300, 1e300]), st.floats(-5, 5))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(img=images, name=st.sampled_from(sorted(BUILDERS)), eps=numbers, spacing=st.one_of(st.none(), numbers))
def test_random_input_works_or_raises(img, name, eps, spacing):
    kw = {"spacing": spacing}
    if name not in ("vesselness_filter", "structure_tensor"):
        kw["eps"] = eps
    try:
        out = BUILDERS[name](img, **kw)
    except (ValueError, TypeError):
        return
    arrays = [out.cost] if hasattr(out, "cost") else [out.tensors] if hasattr(out, "tensors") else [out.response, out.radius]
    for a in arrays:
        assert not np.isnan(a).any()
    if hasattr(out, "cost"):
        assert np.all(out.cost > 0)


@settings(max_examples=40, deadline=None)
@given(arr=hnp.arrays(np.float64, hnp.array_shapes(min_dims=2, max_dims=5, min_side=1, max_side=5), elements=elements))
def test_random_tensors_and_surfaces_work_or_raise(arr):
    for build in (dti_metric, first_fundamental_form, height_field_metric):
        try:
            m = build(arr)
        except (ValueError, TypeError):
            continue
        ev = np.linalg.eigvalsh(m.tensors)
        assert np.all(ev > 0)


finite_images = hnp.arrays(
    np.float64, hnp.array_shapes(min_dims=2, max_dims=3, min_side=3, max_side=9), elements=st.floats(-100, 100)
)


@settings(max_examples=30, deadline=None)
@given(img=finite_images, eps=st.floats(1e-3, 1.0), p=st.floats(0.25, 3.0), alpha=st.floats(1.0, 30.0))
def test_valid_images_keep_the_documented_bounds(img, eps, p, alpha):
    m = intensity_cost(img, eps=eps, p=p)
    assert np.all(m.cost >= eps) and np.all(m.cost <= eps + 1 + 1e-12)
    v = vesselness(img, [0.7, 1.4], eps=eps, p=p)
    assert np.all(v.cost >= (1 + eps) ** -p * (1 - 1e-12)) and np.all(v.cost <= eps**-p * (1 + 1e-12))
    r = v.radius
    c = 1.0 if img.ndim == 2 else np.sqrt(2.0)
    assert np.all((r == 0) | ((r >= c * 0.7 * (1 - 1e-9)) & (r <= c * 1.4 * (1 + 1e-9))))
    st_m = structure_tensor_metric(img, 1.0, 1.0, alpha=alpha)
    ev = np.linalg.eigvalsh(st_m.tensors)
    assert np.all(ev > 0) and np.all(np.sqrt(ev[..., -1] / ev[..., 0]) <= alpha * (1 + 1e-9))


def test_scales_that_overflow_in_samples_are_value_errors():
    """sigma / spacing overflows to inf for a subnormal spacing: a ValueError naming sigma
    (scipy would raise OverflowError)."""
    with pytest.raises(ValueError, match="sigma: 1.0 is inf samples along axis 0"):
        structure_tensor_metric(np.zeros((1, 1)), 1.0, 1.0, spacing=2.2e-311)
    with pytest.raises(ValueError, match="sigma"):
        vesselness(np.random.default_rng(0).random((4, 4)), [1.0], spacing=(1e-320, 1.0))
