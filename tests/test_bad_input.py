"""Bad input to :func:`geodesia.march`: a ValueError or TypeError naming the argument,
never another exception, never a crash (property tests: test_march_properties.py).
"""

from __future__ import annotations

import numpy as np
import pytest

from geodesia import IsotropicMetric, RiemannianMetric, march

ONE = np.ones((5, 6))
S = [[1, 1]]


def raises(exc, match, *args, **kwargs):
    with pytest.raises(exc, match=match) as info:
        march(*args, **kwargs)
    return str(info.value)


# ---------------------------------------------------------------------------------------
# cost values


def test_cost_nan_names_count_and_first_index():
    c = ONE.copy()
    c[3, 4] = c[1, 2] = np.nan
    msg = raises(ValueError, "cost", c, S)
    assert "NaN" in msg
    assert "2" in msg and "(1, 2)" in msg  # count, first index in C order


def test_cost_nan_3d_first_index():
    c = np.ones((3, 4, 5))
    c[2, 3, 4] = np.nan
    msg = raises(ValueError, "cost", c, [[0, 0, 0]])
    assert "NaN" in msg and "1" in msg and "(2, 3, 4)" in msg


def test_cost_nan_even_under_the_mask():
    c = ONE.copy()
    c[4, 5] = np.nan
    mask = np.ones(ONE.shape, bool)
    mask[4, 5] = False
    raises(ValueError, "NaN", c, S, mask=mask)


@pytest.mark.parametrize("bad", [0.0, -0.0, -1.0, -np.inf, -1e-300])
def test_cost_non_positive(bad):
    c = ONE.copy()
    c[2, 4] = bad
    msg = raises(ValueError, "cost", c, S)
    assert "> 0" in msg and "(2, 4)" in msg


def test_cost_non_positive_count():
    c = ONE.copy()
    c[0, 3] = 0
    c[1, 0] = -2
    c[4, 4] = -np.inf
    msg = raises(ValueError, "cost", c, S)
    assert "3 value(s)" in msg and "(0, 3)" in msg


@pytest.mark.parametrize("method", ["fast_marching", "iterative"])
def test_cost_errors_with_iterative_method_too(method):
    c = ONE.copy()
    c[0, 0] = np.nan
    raises(ValueError, "cost", c, S, method=method)


# ---------------------------------------------------------------------------------------
# cost shape and dtype


@pytest.mark.parametrize("shape", [(0,), (0, 3), (3, 0, 2)])
def test_cost_empty(shape):
    raises(ValueError, "cost", np.ones(shape), [[0] * len(shape)])


def test_cost_0d():
    raises(ValueError, "cost", np.array(1.0), [[0]])


@pytest.mark.parametrize("bad", [1.0, np.float64(1.0), 3, None, "abc", b"ab", {"a": 1}, object()])
def test_cost_python_scalar_or_none(bad):
    with pytest.raises((TypeError, ValueError), match="metric|cost"):
        march(bad, [[0]])


def test_cost_4d():
    raises(ValueError, "cost", np.ones((2, 2, 2, 2)), [[0, 0, 0, 0]])


@pytest.mark.parametrize(
    "arr",
    [
        ONE.astype(np.complex128),
        ONE.astype(object),
        ONE.astype(bool),
        np.full((5, 6), "a"),
        np.zeros((5, 6), dtype="datetime64[s]"),
    ],
    ids=["complex", "object", "bool", "str", "datetime"],
)
def test_cost_dtype(arr):
    raises(TypeError, "cost", arr, S)


def test_cost_ragged_list():
    raises(TypeError, "cost", [[1.0, 2.0], [1.0]], [[0, 0]])


def test_metric_constructor_validates_too():
    with pytest.raises(TypeError, match="cost"):
        IsotropicMetric(ONE.astype(complex))
    with pytest.raises(ValueError, match="cost"):
        IsotropicMetric(np.ones((2, 2, 2, 2)))


# ---------------------------------------------------------------------------------------
# mask


def test_mask_shape_mismatch():
    msg = raises(ValueError, "mask", ONE, S, mask=np.ones((6, 5), bool))
    assert "(6, 5)" in msg and "(5, 6)" in msg


@pytest.mark.parametrize("bad", [np.ones((5, 6)), np.full((5, 6), 2), np.full((5, 6), -1), np.full((5, 6), "x")])
def test_mask_not_boolean(bad):
    raises(TypeError, "mask", ONE, S, mask=bad)


# ---------------------------------------------------------------------------------------
# seeds


@pytest.mark.parametrize("bad", [[[5, 0]], [[0, 6]], [[-0.1, 0]], [[4.0, 5.0001]], [[1, 1], [2, -3]]])
def test_seeds_outside_grid(bad):
    msg = raises(ValueError, "seeds", ONE, bad)
    assert "outside" in msg


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_seeds_not_finite(bad):
    msg = raises(ValueError, "seeds", ONE, [[1, 1], [bad, 0]])
    assert "finite" in msg and "seeds[1]" in msg


@pytest.mark.parametrize("bad", [[[1, 1, 1]], [1], [1, 2, 3], np.zeros((1, 1, 2))])
def test_seeds_wrong_dimension(bad):
    raises(ValueError, "seeds", ONE, bad)


def test_seeds_wrong_dimension_1d_and_3d():
    raises(ValueError, "seeds", np.ones(7), [[1, 2]])
    raises(ValueError, "seeds", np.ones((3, 3, 3)), [[1, 2]])


def test_seed_inside_infinite_cost_wall():
    c = ONE.copy()
    c[2, 2] = np.inf
    raises(ValueError, "seeds", c, [[2, 2]])
    # second seed: the message names it
    msg = raises(ValueError, "seeds", c, [[0, 0], [2, 2]])
    assert "seeds[1]" in msg


def test_seed_outside_mask():
    mask = np.ones(ONE.shape, bool)
    mask[2, 2] = False
    raises(ValueError, "seeds", ONE, [[2, 2]], mask=mask)


def test_subvoxel_seed_in_a_cell_of_walls():
    c = ONE.copy()
    c[1:3, 1:3] = np.inf
    raises(ValueError, "seeds", c, [[1.5, 1.5]])


def test_seed_in_a_boolean_region_touching_a_wall():
    c = ONE.copy()
    c[2, 2] = np.inf
    region = np.zeros(ONE.shape, bool)
    region[2, 1:4] = True
    raises(ValueError, "seeds", c, region)


@pytest.mark.parametrize("bad", [[], np.zeros((0, 2))])
def test_seeds_empty(bad):
    raises(ValueError, "seeds", ONE, bad)


def test_seeds_empty_boolean_region():
    raises(ValueError, "seeds", ONE, np.zeros(ONE.shape, bool))


def test_seeds_boolean_region_wrong_shape():
    raises(ValueError, "seeds", ONE, np.ones((2, 2), bool))


@pytest.mark.parametrize("bad", ["ab", [["a", "b"]], [[None, 1]], [[1 + 1j, 0]]])
def test_seeds_not_numeric(bad):
    raises(TypeError, "seeds", ONE, bad)


def test_seeds_ragged_list_names_the_argument():
    with pytest.raises((TypeError, ValueError), match="seeds"):
        march(ONE, [[1], [1, 2]])


# ---------------------------------------------------------------------------------------
# seed_values


@pytest.mark.parametrize("bad", [np.nan, np.inf, [0.0, np.nan]])
def test_seed_values_not_finite(bad):
    raises(ValueError, "seed_values", ONE, [[0, 0], [1, 1]], seed_values=bad)


@pytest.mark.parametrize("bad", [[1.0, 2.0, 3.0], [[1.0, 2.0]], np.zeros((5, 6))])
def test_seed_values_wrong_length(bad):
    raises(ValueError, "seed_values", ONE, [[0, 0], [1, 1]], seed_values=bad)


def test_seed_values_not_numeric():
    raises(TypeError, "seed_values", ONE, S, seed_values="a")


# ---------------------------------------------------------------------------------------
# spacing


@pytest.mark.parametrize(
    "bad", [np.nan, np.inf, -np.inf, 0, 0.0, -1, (1.0, np.nan), (1.0, 0.0), (1.0, -2.0), (np.inf, 1.0)]
)
def test_spacing_bad_values(bad):
    raises(ValueError, "spacing", ONE, S, spacing=bad)
    with pytest.raises(ValueError, match="spacing"):
        IsotropicMetric(ONE, spacing=bad)


@pytest.mark.parametrize("bad", [(1.0,), (1.0, 2.0, 3.0), [[1.0, 1.0]], ()])
def test_spacing_wrong_length(bad):
    raises(ValueError, "spacing", ONE, S, spacing=bad)


@pytest.mark.parametrize("bad", ["abc", [1.0, "a"], [None, 1.0], 1j])
def test_spacing_not_numeric(bad):
    raises(TypeError, "spacing", ONE, S, spacing=bad)


@pytest.mark.parametrize("bad", ["abc", (1.0, 2.0, 3.0), [[1.0, 2.0, 3.0]]])
def test_spacing_with_metric_bad_names_the_argument(bad):
    m = IsotropicMetric(ONE, spacing=(1.0, 2.0))
    with pytest.raises((TypeError, ValueError), match="spacing"):
        march(m, S, spacing=bad)


@pytest.mark.parametrize("bad", [np.nan, (1.0, np.nan), (2.0, 1.0), (1.0,)])
def test_spacing_with_metric_conflict(bad):
    m = IsotropicMetric(ONE, spacing=(1.0, 2.0))
    raises(ValueError, "spacing", m, S, spacing=bad)


# ---------------------------------------------------------------------------------------
# order, method, max_distance, targets, tol, max_sweeps


@pytest.mark.parametrize("bad", [3, 0, -1, 1.5, "2", True, False])
def test_order(bad):
    raises(ValueError, "order", ONE, S, order=bad)


@pytest.mark.parametrize("bad", ["foo", "", "ITERATIVE", "fast marching", None, 1])
def test_method(bad):
    raises(ValueError, "method", ONE, S, method=bad)


@pytest.mark.parametrize("bad", [np.nan, -1, -1e-12, -np.inf])
def test_max_distance_bad_value(bad):
    raises(ValueError, "max_distance", ONE, S, max_distance=bad)


@pytest.mark.parametrize("bad", ["abc", None, [1.0, 2.0], {}])
def test_max_distance_not_a_number(bad):
    raises(TypeError, "max_distance", ONE, S, max_distance=bad)


@pytest.mark.parametrize("bad", [[[5, 0]], [[0, -1]], [[1, 1], [9, 9]], [[2.0, 5.5]]])
def test_targets_outside_grid(bad):
    msg = raises(ValueError, "targets", ONE, S, targets=bad)
    assert "outside" in msg


@pytest.mark.parametrize("bad", [[[np.nan, 0]], [[1, 1, 1]], [], np.zeros((0, 2))])
def test_targets_bad(bad):
    raises(ValueError, "targets", ONE, S, targets=bad)


def test_targets_not_numeric():
    raises(TypeError, "targets", ONE, S, targets=[["a", "b"]])


@pytest.mark.parametrize("bad", [np.nan, -1.0, "a", None])
def test_tol(bad):
    raises(ValueError, "tol", ONE, S, method="iterative", tol=bad)


@pytest.mark.parametrize("bad", [0, -1, 1.5, "a", None])
def test_max_sweeps(bad):
    raises(ValueError, "max_sweeps", ONE, S, method="iterative", max_sweeps=bad)


# ---------------------------------------------------------------------------------------
# extreme but valid costs (documented: any W > 0, inf for walls)


@pytest.mark.parametrize("order", [1, 2])
def test_tiny_cost_gives_non_negative_scaled_distances(order):
    w = 1e-300
    f = march(np.full((3, 3), w), [[1, 1]], order=order)
    ref = march(np.ones((3, 3)), [[1, 1]], order=order)
    assert np.all(f.distance >= 0)
    np.testing.assert_allclose(f.distance, w * ref.distance, rtol=1e-9)


@pytest.mark.parametrize("w", [1e200, 1e300])
def test_huge_cost_gives_finite_scaled_distances(w):
    f = march(np.full(5, w), [[2]])
    np.testing.assert_allclose(f.distance, w * np.array([2.0, 1, 0, 1, 2]), rtol=1e-12)


def test_cost_scaling_moderate_range_is_exact():
    base = march(np.ones((4, 5)), [[1, 2]])
    for w in (1e-100, 1e-10, 1e10, 1e100):
        f = march(np.full((4, 5), w), [[1, 2]])
        np.testing.assert_allclose(f.distance, w * base.distance, rtol=1e-12)


@pytest.mark.parametrize("v", [-1.7e308, 1e300, -1e200])
def test_huge_seed_values_are_finite_or_rejected(v):
    try:
        f = march(np.ones((3, 3)), [[1, 1]], seed_values=v)
    except ValueError as exc:
        assert "seed_values" in str(exc)
        return
    assert np.all(np.isfinite(f.distance)) and np.all(f.distance >= v)


@pytest.mark.parametrize("kw", [{"cost": 1.7e308}, {"spacing": 1.7e308}])
def test_largest_costs_no_nan(kw):
    """Distances past the largest double (3.4e308 two cells away) are an error naming the
    cost, not inf values marked ACCEPTED (issue 15)."""
    with pytest.raises(ValueError, match="cost: distances exceed the floating-point range"):
        march(np.full(3, kw.get("cost", 1.0)), [[0]], spacing=kw.get("spacing"))
    f = march(np.full(2, kw.get("cost", 1.0)), [[0]], spacing=kw.get("spacing"))  # 1.7e308 fits
    assert f.distance.tolist() == [0.0, 1.7e308] and f.accepted == 2


@pytest.mark.parametrize("ndim, exponent", [(2, 155), (2, 300), (2, -300), (3, 150), (3, -150)])
def test_huge_and_tiny_tensors_are_rescaled(ndim, exponent):
    """Entries of 1e155 (2D) or 1e150 (3D) left most points unreached with stop='complete';
    the core now works on tensors scaled by a power of two (exact)."""
    shape = (9,) * ndim
    base = np.diag(np.arange(1.0, ndim + 1))
    base[0, 1] = base[1, 0] = 0.4
    ref = march(RiemannianMetric(np.broadcast_to(base, shape + (ndim, ndim)).copy()), [[4] * ndim])
    w = 10.0**exponent
    f = march(RiemannianMetric(np.broadcast_to(w * base, shape + (ndim, ndim)).copy()), [[4] * ndim])
    assert f.stop == "complete" and f.accepted == ref.accepted == 9**ndim
    np.testing.assert_allclose(f.distance, np.sqrt(w) * ref.distance, rtol=1e-12)
    p = f.geodesic([0] * ndim)
    assert p.points[-1].tolist() == [4.0] * ndim
    assert p.geodesic_length == pytest.approx(f.distance[(0,) * ndim], rel=1e-12)


def test_tiny_cost_and_tiny_spacing_error_or_result_is_sensible():
    try:
        f = march(np.full(3, 1e-300), [[0]], spacing=1e-300)
    except ValueError as exc:
        assert "seed_values" not in str(exc)
        return
    assert f.distance[0] == 0.0 and not np.any(np.isnan(f.distance))
