"""Property tests (hypothesis) of :func:`geodesia.march`: random, mostly invalid input only
works or raises ValueError / TypeError; valid input keeps the invariants of the scheme.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from geodesia import State, march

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
    # accepted points have finite distances (a distance past the largest double raises)
    np.testing.assert_array_equal(acc, fin)
    if kwargs["labels"]:
        assert f.labels.shape == shape and f.labels.dtype == np.int32
        np.testing.assert_array_equal(f.labels >= 0, acc)
        assert np.all(f.labels < len(f.seeds))
    else:
        assert f.labels is None


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(march_inputs())
def test_random_input_works_or_raises_value_or_type_error(inp):
    cost, seeds, kwargs = inp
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


@settings(max_examples=150, deadline=None)
@example(problem=_spike_problem(), order=2)
@example(problem=(np.array([[2.0, 0.5], [0.5, 0.5]]), (0, 0), (1.0, 1.0)), order=1)
@given(valid_problems(), st.sampled_from([1, 2]))
def test_valid_input_iterative_equals_fast_marching(problem, order):
    """The iterative scheme solves fast marching's discrete system: equal to 1e-9 wherever
    both apply (the unfactored scheme; factoring=True with the iterative method is refused:
    with a cost spike at the seed its sweeps did not converge, issue 15)."""
    cost, seed, spacing = problem
    f = march(cost, [seed], spacing=spacing, order=order, method="iterative", max_sweeps=2000)
    _check_valid(f, cost, seed, spacing, order)
    assert f.stop == "complete"
    fm = march(cost, [seed], spacing=spacing, order=order, factoring=False)
    np.testing.assert_allclose(f.distance, fm.distance, rtol=1e-9, atol=1e-9 * float(fm.distance.max()))
    with pytest.raises(ValueError, match="factoring"):
        march(cost, [seed], spacing=spacing, order=order, factoring=True, method="iterative")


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
