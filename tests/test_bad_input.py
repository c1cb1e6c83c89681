"""Bad input to :func:`geodesia.march`: a ValueError or TypeError naming the argument,
never another exception, never a crash. Then property tests (hypothesis) on random input.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402

from geodesia import IsotropicMetric, State, march  # noqa: E402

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


@pytest.mark.parametrize("kw", [dict(cost=1.7e308), dict(spacing=1.7e308)])
def test_largest_costs_no_nan(kw):
    f = march(np.full(3, kw.get("cost", 1.0)), [[0]], spacing=kw.get("spacing"))
    assert not np.any(np.isnan(f.distance))
    assert f.distance[0] == 0.0


def test_tiny_cost_and_tiny_spacing_error_or_result_is_sensible():
    try:
        f = march(np.full(3, 1e-300), [[0]], spacing=1e-300)
    except ValueError as exc:
        assert "seed_values" not in str(exc)
        return
    assert f.distance[0] == 0.0 and not np.any(np.isnan(f.distance))


# ---------------------------------------------------------------------------------------
# hypothesis: random (mostly invalid) input never does anything but work or raise
# ValueError / TypeError

SPECIAL = [math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, 1e300, 1e-300, 5e-324, 1e308, 1.7e308, 1.0, 2.5]
cost_elements = st.one_of(
    st.sampled_from(SPECIAL),
    st.floats(min_value=0.1, max_value=10.0),
    st.floats(allow_nan=True, allow_infinity=True, width=64),
)
coord = st.one_of(
    st.integers(-2, 9).map(float),
    st.floats(min_value=-1.0, max_value=9.0),
    st.sampled_from([math.nan, math.inf, -math.inf, -0.0]),
)
shapes = hnp.array_shapes(min_dims=1, max_dims=3, min_side=1, max_side=8)


@st.composite
def march_inputs(draw):
    shape = draw(shapes)
    nd = len(shape)
    if draw(st.booleans()):
        cost = draw(hnp.arrays(np.float64, shape, elements=cost_elements))
    else:  # mostly valid costs with a few special values
        cost = draw(hnp.arrays(np.float64, shape, elements=st.floats(0.1, 10.0)))
        k = draw(st.integers(0, cost.size - 1))
        cost.flat[k] = draw(st.sampled_from(SPECIAL))
    kind = draw(st.sampled_from(["points", "points", "grid", "region", "wrongdim"]))
    if kind == "points":
        seeds = draw(st.lists(st.lists(coord, min_size=nd, max_size=nd), min_size=1, max_size=3))
    elif kind == "grid":
        seeds = [[draw(st.integers(0, n - 1)) for n in shape]]
    elif kind == "region":
        seeds = draw(hnp.arrays(bool, shape))
    else:
        seeds = draw(st.lists(st.lists(coord, min_size=nd + 1, max_size=nd + 1), min_size=1, max_size=2))
    mask = draw(st.one_of(st.none(), hnp.arrays(bool, shape), hnp.arrays(bool, (shape[0] + 1,))))
    kwargs = dict(
        mask=mask,
        order=draw(st.sampled_from([1, 2, 2, 3])),
        method=draw(st.sampled_from(["fast_marching", "iterative"])),
        factoring=draw(st.booleans()),
        labels=draw(st.booleans()),
        max_sweeps=50,
    )
    if draw(st.booleans()):
        kwargs["max_distance"] = draw(st.one_of(st.floats(0, 20), st.sampled_from([math.nan, -1.0, math.inf])))
    if draw(st.booleans()):
        kwargs["targets"] = draw(st.lists(st.lists(coord, min_size=nd, max_size=nd), min_size=1, max_size=2))
    if draw(st.booleans()):
        kwargs["spacing"] = draw(
            st.one_of(
                st.floats(1e-3, 1e3),
                st.lists(st.floats(1e-3, 1e3), min_size=nd, max_size=nd),
                st.sampled_from([0.0, -1.0, math.nan, math.inf]),
            )
        )
    if draw(st.booleans()):
        kwargs["seed_values"] = draw(st.floats(-10.0, 10.0) | st.sampled_from([math.nan, math.inf, 0.0]))
    return cost, seeds, kwargs


def _check_front(f, cost, kwargs):
    shape = cost.shape
    d = f.distance
    assert d.shape == shape and d.dtype == np.float64
    assert not np.any(np.isnan(d))
    assert f.state.shape == shape and f.state.dtype == np.uint8
    assert set(np.unique(f.state)) <= {State.FAR, State.TRIAL, State.ACCEPTED, State.WALL}
    fin = np.isfinite(d)
    # only accepted points have final (finite) distances; walls are inf
    assert np.all(f.state[fin] == State.ACCEPTED)
    wall = np.isinf(cost)
    if kwargs.get("mask") is not None:
        wall |= ~kwargs["mask"]
    assert np.all(f.state[wall] == State.WALL)
    assert np.all(np.isinf(d[wall]))
    assert np.all(f.state[~wall] != State.WALL)
    assert f.stop in ("complete", "targets", "max_distance", "max_sweeps")
    if f.method == "fast_marching" and "max_distance" in kwargs:
        assert np.all(d[fin] <= kwargs["max_distance"])
    acc = f.state == State.ACCEPTED
    finite_cost = cost[np.isfinite(cost)]
    if finite_cost.size and np.abs(finite_cost).max() < 1e300:
        # accepted points have finite distances (with huge costs a distance may overflow)
        np.testing.assert_array_equal(acc, fin)
    if kwargs["labels"]:
        assert f.labels.shape == shape and f.labels.dtype == np.int32
        np.testing.assert_array_equal(f.labels >= 0, acc)
        assert np.all(f.labels < len(f.seeds))
    else:
        assert f.labels is None


# Finite costs above 2**1023.5 (~1.27e308) give NaN today (test_largest_costs_no_nan, xfail):
# clip them here so that this test keeps guarding everything else. Remove the clip once fixed.
_CLIP_HUGE = False


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(march_inputs())
def test_random_input_works_or_raises_value_or_type_error(inp):
    cost, seeds, kwargs = inp
    if _CLIP_HUGE:
        cost = np.where(np.isfinite(cost) & (np.abs(cost) > 1.2e308), np.sign(cost) * 1e308, cost)
    try:
        f = march(cost, seeds, **kwargs)
    except (ValueError, TypeError):
        return
    _check_front(f, cost, kwargs)


# ---------------------------------------------------------------------------------------
# hypothesis: valid input (positive finite cost, no walls, a grid-point seed)


@st.composite
def valid_problems(draw, max_side=8, lo=1e-3, hi=1e3):
    shape = draw(hnp.array_shapes(min_dims=1, max_dims=3, min_side=1, max_side=max_side))
    costs = st.floats(min_value=lo, max_value=hi)
    if draw(st.booleans()):
        cost = draw(hnp.arrays(np.float64, shape, elements=costs))
    else:  # piecewise constant: a few distinct values
        vals = draw(st.lists(costs, min_size=1, max_size=3))
        idx = draw(hnp.arrays(np.int64, shape, elements=st.integers(0, len(vals) - 1)))
        cost = np.asarray(vals)[idx]
    seed = tuple(draw(st.integers(0, n - 1)) for n in shape)
    spacing = tuple(draw(st.sampled_from([0.25, 0.5, 1.0, 2.0, 3.7])) for _ in shape)
    return cost, seed, spacing


def lattice_bound(cost, seed, spacing):
    """Shortest lattice path from the seed, each step into q along axis k costing W(q) h_k."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    shape = cost.shape
    n = cost.size
    if n == 1:
        return np.zeros(shape)
    idx = np.arange(n).reshape(shape)
    w = cost.ravel()
    rows, cols, wts = [], [], []
    for k in range(len(shape)):
        a = np.take(idx, np.arange(shape[k] - 1), axis=k).ravel()
        b = np.take(idx, np.arange(1, shape[k]), axis=k).ravel()
        rows += [a, b]
        cols += [b, a]
        wts += [w[b] * spacing[k], w[a] * spacing[k]]
    g = coo_matrix((np.concatenate(wts), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)).tocsr()
    return dijkstra(g, indices=np.ravel_multi_index(seed, shape)).reshape(shape)


def _check_valid(f, cost, seed, spacing, order):
    d = f.distance
    assert np.all(np.isfinite(d)), (f.stop, f.sweeps)
    assert np.all(f.state == State.ACCEPTED)
    assert d[seed] == 0.0
    assert np.all(d >= 0), d.min()
    # no spurious local minimum: away from the seed every point has a neighbour at most as far
    p = np.pad(d, 1, constant_values=np.inf)
    nb = np.full(d.shape, np.inf)
    for k in range(d.ndim):
        for s in (0, 2):
            sl = tuple(slice(s, s + d.shape[j]) if j == k else slice(1, 1 + d.shape[j]) for j in range(d.ndim))
            nb = np.minimum(nb, p[sl])
    lm = d < nb
    lm[seed] = False
    assert not lm.any(), np.argwhere(lm)[:3].tolist()
    if f.method == "fast_marching":
        assert f.stop == "complete" and f.accepted == cost.size
    if order == 1 and f.method == "fast_marching":
        # the crude path bound max(W) |x - s|_1 (physical)
        idx = np.indices(cost.shape, dtype=np.float64)
        l1 = sum(np.abs(idx[k] - seed[k]) * spacing[k] for k in range(cost.ndim))
        slack = 1e-12 * cost.max() * sum(n * h for n, h in zip(cost.shape, spacing))
        assert np.all(d <= cost.max() * l1 * (1 + 1e-12) + slack)


def _pocket_problem():
    """Cost 112 with a few cost-1 pockets: order-2 iterative leaves a stale local minimum."""
    w = np.full((7, 3, 5), 112.0)
    for c in [(0, 0, 0), (2, 1, 4), (3, 0, 0), (4, 1, 1), (6, 2, 2)]:
        w[c] = 1.0
    return w, (0, 0, 1), (2.0, 3.7, 0.25)


@settings(max_examples=150, deadline=None)
@given(valid_problems(), st.sampled_from([1, 2]))
def test_valid_input_fast_marching_unfactored(problem, order):
    cost, seed, spacing = problem
    f = march(cost, [seed], spacing=spacing, order=order, factoring=False)
    _check_valid(f, cost, seed, spacing, order)


@settings(max_examples=100, deadline=None)
@given(valid_problems())
def test_valid_input_iterative_order1_unfactored(problem):
    cost, seed, spacing = problem
    f = march(cost, [seed], spacing=spacing, order=1, factoring=False, method="iterative", max_sweeps=200)
    _check_valid(f, cost, seed, spacing, 1)
    np.testing.assert_allclose(f.distance, march(cost, [seed], spacing=spacing, order=1, factoring=False).distance,
                               rtol=1e-12)


@settings(max_examples=100, deadline=None)
@example(problem=_pocket_problem())
@given(valid_problems())
def test_valid_input_iterative_order2_unfactored(problem):
    cost, seed, spacing = problem
    f = march(cost, [seed], spacing=spacing, order=2, factoring=False, method="iterative", max_sweeps=200)
    _check_valid(f, cost, seed, spacing, 2)


@settings(max_examples=200, deadline=None)
@example(problem=(np.array([[6.0, 1.0], [1.0, 1.0]]), (0, 0), (1.0, 1.0)), order=1)
@example(problem=(np.array([[6.0, 1.0], [1.0, 1.0]]), (0, 0), (1.0, 1.0)), order=2)
@given(valid_problems(), st.sampled_from([1, 2]))
def test_valid_input_factored_fast_marching(problem, order):
    cost, seed, spacing = problem
    f = march(cost, [seed], spacing=spacing, order=order, factoring=True)
    _check_valid(f, cost, seed, spacing, order)


def _spike_problem():
    w = np.ones((4, 6, 6))
    w[0, 3, 1] = 24.0
    return w, (0, 3, 1), (0.25, 0.25, 0.25)


@pytest.mark.xfail(
    reason="BUG: iterative + factoring with a cost spike at the seed does not converge "
    "(march(w, [[0, 3, 1]], spacing=0.25, method='iterative') with w = ones((4, 6, 6)), "
    "w[0, 3, 1] = 24: stop 'max_sweeps'), leaving spurious local minima",
    strict=True,
)
@settings(max_examples=150, deadline=None)
@example(problem=_spike_problem(), order=2)
@example(problem=(np.array([[2.0, 0.5], [0.5, 0.5]]), (0, 0), (1.0, 1.0)), order=1)
@given(valid_problems(), st.sampled_from([1, 2]))
def test_valid_input_factored_iterative(problem, order):
    cost, seed, spacing = problem
    f = march(cost, [seed], spacing=spacing, order=order, factoring=True, method="iterative", max_sweeps=200)
    _check_valid(f, cost, seed, spacing, order)
    assert f.stop == "complete"


@settings(max_examples=150, deadline=None)
@given(valid_problems(lo=0.8, hi=1.25), st.sampled_from([1, 2]))
def test_valid_input_factored_moderate_contrast(problem, order):
    cost, seed, spacing = problem
    f = march(cost, [seed], spacing=spacing, order=order)
    d = f.distance
    assert np.all(np.isfinite(d)) and d[seed] == 0.0 and np.all(d >= 0)
    assert f.stop == "complete"


@settings(max_examples=200, deadline=None)
@given(valid_problems(), st.booleans())
def test_order1_fast_marching_below_lattice_path_bound(problem, factoring):
    """Order 1: each update satisfies u(q) <= u(p) + W(q) h_k for a known neighbour p
    along axis k, so u is at most the shortest lattice path (step cost W(q) h_k)."""
    cost, seed, spacing = problem
    f = march(cost, [seed], spacing=spacing, order=1, factoring=factoring)
    bound = lattice_bound(cost, seed, spacing)
    # rounding: factoring adds and subtracts W(seed) |x - s|, so allow eps * that scale
    slack = 1e-12 * cost.max() * sum(n * h for n, h in zip(cost.shape, spacing))
    assert np.all(f.distance <= bound * (1 + 1e-9) + slack), np.max(f.distance - bound)
    if cost.ndim == 1:  # one path only: the 1-D solution is the bound
        np.testing.assert_allclose(f.distance, bound, rtol=1e-12, atol=slack)


@settings(max_examples=100, deadline=None)
@given(valid_problems(), st.sampled_from([1, 2]), st.booleans(), st.sampled_from([0.5, 2.0, 1024.0]))
def test_cost_scaling_is_linear(problem, order, factoring, k):
    cost, seed, spacing = problem
    a = march(cost, [seed], spacing=spacing, order=order, factoring=factoring)
    b = march(cost * k, [seed], spacing=spacing, order=order, factoring=factoring)
    np.testing.assert_allclose(b.distance, k * a.distance, rtol=1e-12, atol=1e-300)


@settings(max_examples=100, deadline=None)
@given(valid_problems(max_side=6), st.sampled_from([1, 2]), st.booleans())
def test_seed_value_offset_is_additive(problem, order, factoring):
    cost, seed, spacing = problem
    a = march(cost, [seed], spacing=spacing, order=order, factoring=factoring)
    b = march(cost, [seed], spacing=spacing, order=order, factoring=factoring, seed_values=7.0)
    scale = max(7.0, float(np.abs(a.distance).max()))
    np.testing.assert_allclose(b.distance, a.distance + 7.0, rtol=0, atol=1e-12 * scale)


@settings(max_examples=100, deadline=None)
@given(valid_problems(max_side=6), st.booleans(), st.sampled_from([1, 2]), st.data())
def test_max_distance_is_a_prefix_of_the_full_solve(problem, factoring, order, data):
    cost, seed, spacing = problem
    if factoring:  # see test_valid_input_factored: keep the contrast where factoring is causal
        cost = 1.0 + (cost - cost.min()) / max(1e-300, float(np.ptp(cost)))
    full = march(cost, [seed], spacing=spacing, factoring=factoring, order=order)
    r = data.draw(st.floats(0, float(full.distance.max())))
    f = march(cost, [seed], spacing=spacing, factoring=factoring, order=order, max_distance=r)
    fin = np.isfinite(f.distance)
    np.testing.assert_array_equal(fin, full.distance <= r)
    np.testing.assert_array_equal(f.distance[fin], full.distance[fin])


@settings(max_examples=100, deadline=None)
@given(valid_problems(max_side=6), st.booleans(), st.sampled_from([1, 2]), st.data())
def test_targets_values_equal_full_solve(problem, factoring, order, data):
    cost, seed, spacing = problem
    if factoring:
        cost = 1.0 + (cost - cost.min()) / max(1e-300, float(np.ptp(cost)))
    tgt = [data.draw(st.integers(0, 8 * (n - 1))) / 8 for n in cost.shape]
    full = march(cost, [seed], spacing=spacing, factoring=factoring, order=order)
    f = march(cost, [seed], spacing=spacing, factoring=factoring, order=order, targets=[tgt])
    assert f.stop in ("targets", "complete")
    np.testing.assert_array_equal(f.distance_at([tgt]), full.distance_at([tgt]))
    acc = f.state == State.ACCEPTED
    np.testing.assert_array_equal(f.distance[acc], full.distance[acc])
    assert np.all(np.isinf(f.distance[~acc]))
