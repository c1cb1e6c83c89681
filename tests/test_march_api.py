"""Behaviour of :func:`geodesia.march` and :class:`geodesia.Front` (public API).

Small grids only: the whole module runs in a few seconds.
"""

from __future__ import annotations

import os
import threading
import time

import numpy as np
import pytest

import geodesia
from geodesia import Front, IsotropicMetric, State, march

# ---------------------------------------------------------------------------------------
# helpers


def euclid(shape, seed, spacing=None):
    """Physical Euclidean distance from `seed` (index coordinates) to every grid point."""
    spacing = np.ones(len(shape)) if spacing is None else np.broadcast_to(np.asarray(spacing, float), (len(shape),))
    idx = np.indices(shape, dtype=np.float64)
    sq = sum(((idx[k] - seed[k]) * spacing[k]) ** 2 for k in range(len(shape)))
    return np.sqrt(sq)


def smooth_cost(shape, seed=0):
    """A smooth, strictly positive, variable cost (range about [0.5, 1.5])."""
    idx = np.indices(shape, dtype=np.float64)
    w = np.ones(shape)
    for k in range(len(shape)):
        w = w * np.cos(idx[k] / (5.0 + 2 * k) + seed)
    return 1.0 + 0.5 * w


def random_cost(shape, rng):
    return rng.uniform(0.5, 2.0, shape)


# ---------------------------------------------------------------------------------------
# Front basics


def test_front_fields_and_types():
    cost = np.ones((6, 7))
    f = march(cost, [[1, 2]])
    assert isinstance(f, Front)
    assert f.shape == (6, 7)
    assert f.distance.shape == (6, 7) and f.distance.dtype == np.float64
    assert f.state.shape == (6, 7) and f.state.dtype == np.uint8
    assert f.labels is None
    assert f.spacing == (1.0, 1.0)
    assert isinstance(f.metric, IsotropicMetric)
    assert f.seeds.shape == (1, 2) and f.seeds.dtype == np.float64
    assert f.seed_values.shape == (1,) and f.seed_values[0] == 0.0
    assert f.order == 2 and f.method == "fast_marching"
    assert f.stop == "complete"
    assert f.accepted == cost.size
    assert f.sweeps == 0
    assert np.all(f.reached)
    assert f.distance[1, 2] == 0.0
    assert geodesia.__version__


def test_seed_as_flat_vector():
    a = march(np.ones((5, 6)), [2, 3])
    b = march(np.ones((5, 6)), [[2, 3]])
    np.testing.assert_array_equal(a.distance, b.distance)
    assert a.seeds.shape == (1, 2)


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize(
    "shape, seed",
    [
        ((17,), (5.0,)),
        ((17,), (5.3,)),
        ((13, 11), (4.0, 7.0)),
        ((13, 11), (4.25, 6.5)),
        ((7, 8, 9), (3.0, 2.0, 5.0)),
        ((7, 8, 9), (3.5, 2.25, 4.75)),
    ],
)
def test_constant_cost_exact_1d_2d_3d(shape, seed, order):
    """Source factoring makes constant cost exact, sub-voxel seeds included."""
    f = march(np.full(shape, 2.0), [seed], order=order)
    assert f.stop == "complete"
    np.testing.assert_allclose(f.distance, 2.0 * euclid(shape, seed), rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("order", [1, 2])
def test_docstring_example_subvoxel_seed_anisotropic_spacing(order):
    f = march(np.ones((64, 64)), [[31.5, 20.25]], spacing=(0.5, 1.0), order=order)
    np.testing.assert_allclose(f.distance, euclid((64, 64), (31.5, 20.25), (0.5, 1.0)), rtol=1e-9, atol=1e-9)


def test_1d_variable_cost_is_exact_integral():
    """In 1-D with a grid-point seed the order-1 scheme is the left/right Riemann sum."""
    rng = np.random.default_rng(1)
    w = rng.uniform(0.5, 2.0, 30)
    f = march(w, [[10]], order=1, factoring=False)
    expect = np.zeros(30)
    expect[11:] = np.cumsum(w[11:])
    expect[:10] = np.cumsum(w[:10][::-1])[::-1]
    np.testing.assert_allclose(f.distance, expect, rtol=1e-12)


# ---------------------------------------------------------------------------------------
# labels: geodesic Voronoi partition


@pytest.mark.parametrize("order", [1, 2])
def test_labels_are_euclidean_voronoi_on_constant_cost(order):
    shape = (30, 40)
    seeds = np.array([[5.0, 7.0], [22.0, 31.0], [25.0, 3.0], [12.5, 20.25]])
    f = march(np.ones(shape), seeds, labels=True, order=order)
    assert f.labels is not None
    assert f.labels.shape == shape and f.labels.dtype == np.int32
    d = np.stack([euclid(shape, s) for s in seeds])
    near = np.argmin(d, axis=0)
    srt = np.sort(d, axis=0)
    # not a tie: the discrete fronts meet within a fraction of a cell of the bisector
    clear = srt[1] - srt[0] > 0.25
    assert clear.sum() > 0.9 * clear.size
    np.testing.assert_array_equal(f.labels[clear], near[clear])
    assert set(np.unique(f.labels)) == {0, 1, 2, 3}


def test_labels_3d_two_seeds():
    shape = (9, 10, 11)
    seeds = np.array([[1.0, 2.0, 3.0], [7.0, 8.0, 8.0]])
    f = march(np.ones(shape), seeds, labels=True)
    d = np.stack([euclid(shape, s) for s in seeds])
    clear = np.abs(d[0] - d[1]) > 0.25  # away from (near-)ties
    np.testing.assert_array_equal(f.labels[clear], np.argmin(d, axis=0)[clear])


def test_labels_minus_one_on_walls_and_unreached():
    cost = np.ones((20, 20))
    cost[:, 10] = np.inf  # a full wall: the right half is unreachable
    f = march(cost, [[5, 2], [15, 3]], labels=True)
    assert np.all(f.labels[:, 10:] == -1)
    assert np.all(f.labels[:, :10] >= 0)
    # with a stopping rule: unreached points are -1 as well
    g = march(np.ones((20, 20)), [[5, 2], [15, 3]], labels=True, max_distance=4.0)
    assert np.all((g.labels >= 0) == np.isfinite(g.distance))


def test_labels_with_iterative_method():
    shape = (15, 16)
    seeds = np.array([[2.0, 2.0], [12.0, 13.0]])
    f = march(np.ones(shape), seeds, labels=True, method="iterative")
    d = np.stack([euclid(shape, s) for s in seeds])
    clear = np.abs(d[0] - d[1]) > 1e-6
    np.testing.assert_array_equal(f.labels[clear], np.argmin(d, axis=0)[clear])


# ---------------------------------------------------------------------------------------
# targets


@pytest.mark.parametrize("order", [1, 2])
def test_targets_stop_early(order):
    cost = smooth_cost((41, 41))
    targets = np.array([[20.0, 25.0], [23.5, 21.25]])
    full = march(cost, [[20, 20]], order=order)
    f = march(cost, [[20, 20]], order=order, targets=targets)
    assert f.stop == "targets"
    assert f.accepted < cost.size
    acc = f.state == State.ACCEPTED
    assert acc.sum() == f.accepted
    # every grid point of each target's cell is final, equal to the full solve's value
    for t in targets:
        lo = np.floor(t).astype(int)
        for corner in np.ndindex(2, 2):
            c = tuple(np.minimum(lo + corner, 40))
            if np.all(np.abs(np.asarray(c) - t) < 1):
                assert acc[c]
                assert np.isfinite(f.distance[c])
    np.testing.assert_array_equal(f.distance[acc], full.distance[acc])
    np.testing.assert_array_equal(f.distance_at(targets), full.distance_at(targets))
    assert np.all(np.isfinite(f.distance_at(targets)))
    # points beyond: inf, state TRIAL or FAR
    assert np.all(np.isinf(f.distance[~acc]))
    assert set(np.unique(f.state[~acc])) <= {State.TRIAL, State.FAR}
    assert np.any(f.state == State.TRIAL) and np.any(f.state == State.FAR)
    # the far corner is certainly not reached
    assert np.isinf(f.distance[0, 0])


def test_target_on_the_seed_stops_at_once():
    f = march(np.ones((30, 30)), [[10, 10]], targets=[[10, 10]])
    assert f.stop == "targets"
    assert f.accepted <= 5
    assert f.distance[10, 10] == 0.0


def test_targets_3d():
    full = march(np.ones((12, 12, 12)), [[1, 1, 1]])
    f = march(np.ones((12, 12, 12)), [[1, 1, 1]], targets=[[3, 4, 2]])
    assert f.stop == "targets" and f.accepted < 12**3
    assert f.distance[3, 4, 2] == full.distance[3, 4, 2]


def test_iterative_ignores_targets():
    cost = smooth_cost((12, 13))
    a = march(cost, [[3, 3]], method="iterative", targets=[[4, 4]])
    b = march(cost, [[3, 3]], method="iterative")
    np.testing.assert_array_equal(a.distance, b.distance)
    assert np.all(np.isfinite(a.distance))


# ---------------------------------------------------------------------------------------
# max_distance


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("shape", [(40,), (41, 41), (13, 14, 15)])
def test_max_distance(shape, order):
    cost = smooth_cost(shape)
    seed = [s // 2 for s in shape]
    full = march(cost, [seed], order=order)
    r = 0.5 * np.max(full.distance)
    f = march(cost, [seed], order=order, max_distance=r)
    assert f.stop == "max_distance"
    fin = np.isfinite(f.distance)
    assert np.all(f.distance[fin] <= r)
    np.testing.assert_array_equal(fin, f.state == State.ACCEPTED)
    # every value below max_distance is the full solve's, and everything beyond is inf
    np.testing.assert_array_equal(fin, full.distance <= r)
    np.testing.assert_array_equal(f.distance[fin], full.distance[fin])
    assert set(np.unique(f.state[~fin])) <= {State.TRIAL, State.FAR}
    assert f.accepted == fin.sum()


def test_max_distance_zero_keeps_only_the_seed():
    f = march(np.ones((9, 9)), [[4, 4]], max_distance=0)
    assert np.isfinite(f.distance).sum() == 1 and f.distance[4, 4] == 0.0


def test_max_distance_beyond_everything_is_complete():
    full = march(np.ones((9, 9)), [[4, 4]])
    f = march(np.ones((9, 9)), [[4, 4]], max_distance=1e9)
    assert f.stop == "complete"
    np.testing.assert_array_equal(f.distance, full.distance)


def test_max_distance_iterative_applied_at_the_end():
    cost = smooth_cost((15, 15))
    full = march(cost, [[7, 7]], method="iterative")
    f = march(cost, [[7, 7]], method="iterative", max_distance=4.0)
    fin = np.isfinite(f.distance)
    assert np.all(f.distance[fin] <= 4.0)
    np.testing.assert_array_equal(fin, full.distance <= 4.0)
    np.testing.assert_allclose(f.distance[fin], full.distance[fin], rtol=1e-12, atol=1e-12)


# ---------------------------------------------------------------------------------------
# walls: mask and infinite cost


def _wall_with_gap(n=41, gap_row=30, col=20):
    cost = np.ones((n, n))
    cost[:, col] = np.inf
    cost[gap_row, col] = 1.0
    mask = np.isfinite(cost)
    return cost, mask


@pytest.mark.parametrize("order", [1, 2])
def test_wall_with_single_opening(order):
    cost, mask = _wall_with_gap()
    f = march(cost, [[10, 10]], order=order)
    assert f.stop == "complete"
    # the geodesic goes through the opening at (30, 20)
    opening = np.array([30.0, 20.0])
    src, dst = np.array([10.0, 10.0]), np.array([10.0, 30.0])
    exact = np.linalg.norm(opening - src) + np.linalg.norm(dst - opening)  # 2 sqrt(500) ~ 44.7
    d = f.distance[10, 30]
    assert d > 2 * np.linalg.norm(dst - src)  # nowhere near the straight line (20)
    assert 0.99 * exact <= d <= 1.05 * exact
    # the opening itself: close to the straight line from the seed (the front grazes the wall)
    np.testing.assert_allclose(f.distance[30, 20], np.linalg.norm(opening - src), rtol=0.03)
    # on the seed's side of the wall the wall does not matter
    np.testing.assert_allclose(f.distance[10, 15], 5.0, rtol=1e-9)
    # walls: state WALL, distance inf; everything else reached
    wall = ~mask
    assert np.all(f.state[wall] == State.WALL)
    assert np.all(np.isinf(f.distance[wall]))
    assert np.all(np.isfinite(f.distance[mask]))
    assert f.accepted == mask.sum()


@pytest.mark.parametrize("order", [1, 2])
def test_mask_walls_equal_infinite_cost_walls(order):
    cost, mask = _wall_with_gap()
    a = march(cost, [[10, 10]], order=order, labels=True)
    b = march(np.ones(cost.shape), [[10, 10]], order=order, labels=True, mask=mask)
    np.testing.assert_array_equal(a.distance, b.distance)
    np.testing.assert_array_equal(a.state, b.state)
    np.testing.assert_array_equal(a.labels, b.labels)
    assert np.all(b.labels[~mask] == -1)
    # an integer 0/1 mask is accepted as well
    c = march(np.ones(cost.shape), [[10, 10]], order=order, mask=mask.astype(np.int64))
    np.testing.assert_array_equal(b.distance, c.distance)


def test_mask_and_inf_cost_combined():
    cost = np.ones((10, 10))
    cost[2, :5] = np.inf
    mask = np.ones((10, 10), bool)
    mask[6, 3:] = False
    f = march(cost, [[0, 9]], mask=mask)
    wall = np.isinf(cost) | ~mask
    assert np.all(f.state[wall] == State.WALL)
    assert np.all(np.isinf(f.distance[wall]))
    assert np.all(np.isfinite(f.distance[~wall]))


def _sealed():
    cost = np.ones((20, 20))
    cost[10:15, 10] = cost[10:15, 14] = np.inf
    cost[10, 10:15] = cost[14, 10:15] = np.inf
    inside = np.zeros((20, 20), bool)
    inside[11:14, 11:14] = True
    return cost, inside


def test_sealed_region_stays_inf():
    cost, inside = _sealed()
    f = march(cost, [[0, 0]], labels=True)
    assert f.stop == "complete"
    assert np.all(np.isinf(f.distance[inside]))
    assert np.all(f.labels[inside] == -1)
    outside = np.isfinite(cost) & ~inside
    assert np.all(np.isfinite(f.distance[outside]))


@pytest.mark.parametrize("method", ["fast_marching", "iterative"])
def test_sealed_region_state_is_far_and_not_accepted(method):
    """Front.state doc: FAR = never reached (... or another connected component);
    only ACCEPTED points have final distances, and ``accepted`` counts them."""
    cost, inside = _sealed()
    f = march(cost, [[0, 0]], method=method)
    assert np.all(f.state[inside] == State.FAR)
    assert not np.any(f.reached[inside])
    assert f.accepted == np.isfinite(f.distance).sum()
    np.testing.assert_array_equal(f.reached, np.isfinite(f.distance))


# ---------------------------------------------------------------------------------------
# seed values


@pytest.mark.parametrize("factoring", [True, False])
@pytest.mark.parametrize("method", ["fast_marching", "iterative"])
def test_seed_values_constant_offset(method, factoring):
    cost = smooth_cost((20, 22))
    seeds = [[3, 4], [15.5, 17.25]]
    base = march(cost, seeds, method=method, factoring=factoring)
    for off in (3.25, [3.25, 3.25], np.array([3.25, 3.25])):
        f = march(cost, seeds, seed_values=off, method=method, factoring=factoring)
        np.testing.assert_allclose(f.distance, base.distance + 3.25, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(f.seed_values, [3.25, 3.25])


def test_seed_values_constant_offset_with_defaults():
    cost = smooth_cost((20, 22))
    seeds = [[3, 4], [15.5, 17.25]]
    base = march(cost, seeds)
    f = march(cost, seeds, seed_values=3.25)
    np.testing.assert_allclose(f.distance, base.distance + 3.25, rtol=0, atol=1e-12)


def test_seed_values_1d_two_seeds_exact():
    """u(x) = min_i (v_i + |x - s_i|) on constant cost in 1-D."""
    x = np.arange(40.0)
    s = np.array([5.0, 30.0])
    v = np.array([7.0, 0.5])
    f = march(np.ones(40), s[:, None], seed_values=v, labels=True)
    cand = v[:, None] + np.abs(x[None] - s[:, None])
    np.testing.assert_allclose(f.distance, cand.min(0), rtol=1e-12)
    clear = np.abs(cand[0] - cand[1]) > 1e-9
    np.testing.assert_array_equal(f.labels[clear], np.argmin(cand, 0)[clear])


@pytest.mark.parametrize("order", [1, 2])
def test_restart_without_factoring_reproduces_the_full_solve(order):
    """Seeding from a stopped front (accepted points, their values) continues it."""
    cost = smooth_cost((50, 50))
    full = march(cost, [[10, 10]], order=order, factoring=False)
    part = march(cost, [[10, 10]], order=order, factoring=False, max_distance=12.0)
    assert part.stop == "max_distance"
    r = march(cost, part.reached, seed_values=part.distance, order=order, factoring=False)
    far = full.distance > 20
    assert far.sum() > 500
    np.testing.assert_allclose(r.distance[far], full.distance[far], rtol=1e-3)


@pytest.mark.parametrize("order", [1, 2])
def test_restart_with_seed_points_list(order):
    cost = smooth_cost((50, 50))
    full = march(cost, [[10, 10]], order=order, factoring=False)
    part = march(cost, [[10, 10]], order=order, factoring=False, max_distance=12.0)
    pts = np.argwhere(part.reached)
    r = march(cost, pts, seed_values=part.distance[part.reached], order=order, factoring=False)
    far = full.distance > 20
    np.testing.assert_allclose(r.distance[far], full.distance[far], rtol=1e-3)


@pytest.mark.parametrize("order", [1, 2])
def test_restart_with_default_settings_is_accurate(order):
    """Restart from a region with the defaults (factoring is off for such seeds)."""
    cost = np.ones((60, 60))
    full = march(cost, [[10, 10]], order=order)  # exact here
    part = march(cost, [[10, 10]], order=order, max_distance=15.0)
    r = march(cost, part.reached, seed_values=part.distance, order=order)
    far = full.distance > 25
    np.testing.assert_allclose(r.distance[far], full.distance[far], rtol=1e-2)


# ---------------------------------------------------------------------------------------
# boolean seed masks (a region as seed)


def test_boolean_seed_region():
    shape = (20, 25)
    region = np.zeros(shape, bool)
    region[10, :] = True  # a line: plane waves on each side
    f = march(np.ones(shape), region, labels=True)
    assert f.seeds.shape == (25, 2)
    assert np.all(f.distance[region] == 0)
    np.testing.assert_allclose(f.distance, np.abs(np.arange(20.0) - 10)[:, None] * np.ones(shape), atol=1e-9)
    assert f.labels.min() >= 0 and f.labels.max() == 24


@pytest.mark.parametrize("factoring", [True, False])
def test_boolean_seed_region_1d_and_3d_order1(factoring):
    region = np.zeros(15, bool)
    region[[3, 4, 11]] = True
    f = march(np.ones(15), region, order=1, factoring=factoring)
    x = np.arange(15.0)
    np.testing.assert_allclose(f.distance, np.min(np.abs(x[:, None] - [3, 4, 11]), axis=1), atol=1e-12)
    region3 = np.zeros((6, 7, 8), bool)
    region3[2:4, 3:5, 4:6] = True
    g = march(np.ones((6, 7, 8)), region3, order=1, factoring=factoring)
    assert np.all(g.distance[region3] == 0) and np.all(g.distance[~region3] > 0.99)
    assert np.all(np.isfinite(g.distance))
    # next to a face of the block: distance 1
    assert g.distance[1, 3, 4] == pytest.approx(1.0) and g.distance[2, 3, 7] == pytest.approx(2.0)


_XF_ADJ = pytest.mark.xfail(
    reason="BUG: order 2 with factoring=True next to two adjacent seeds: the one-sided "
    "second-order stencil (4 u1 - u2) / 3 reads two frozen seed values across the kink between "
    "them; march(np.ones(15), [[3], [4]], factoring=True).distance[2] == 1.333 (exact 1)",
    strict=True,
)


@pytest.mark.parametrize("factoring", [pytest.param(True, marks=_XF_ADJ), False, None])
def test_adjacent_seeds_order2_1d(factoring):
    f = march(np.ones(15), [[3], [4]], order=2, factoring=factoring)
    x = np.arange(15.0)
    np.testing.assert_allclose(f.distance, np.minimum(np.abs(x - 3), np.abs(x - 4)), atol=1e-9)


def test_boolean_seed_block_order2_2d():
    from scipy.ndimage import distance_transform_edt

    region = np.zeros((30, 30), bool)
    region[12:16, 10:15] = True
    f = march(np.ones((30, 30)), region)  # defaults: order 2 (factoring off for a region)
    exact = distance_transform_edt(~region)
    # in front of the faces: plane waves, exact
    np.testing.assert_allclose(f.distance[5:12, 10:15], exact[5:12, 10:15], rtol=1e-9)
    np.testing.assert_allclose(f.distance[13:15, 16:30], exact[13:15, 16:30], rtol=1e-9)
    # off the corners: the unfactored discretisation error of a point source (< 0.4 here)
    np.testing.assert_allclose(f.distance, exact, atol=0.4)
    assert np.all(f.distance[region] == 0)


def test_boolean_seed_region_with_grid_shaped_seed_values():
    shape = (12, 12)
    region = np.zeros(shape, bool)
    region[2, 2] = region[9, 9] = True
    vals = np.zeros(shape)
    vals[2, 2], vals[9, 9] = 1.5, 4.0
    f = march(np.ones(shape), region, seed_values=vals)
    assert f.distance[2, 2] == 1.5 and f.distance[9, 9] == 4.0
    np.testing.assert_array_equal(f.seed_values, [1.5, 4.0])
    # per-seed values (in np.argwhere order) are accepted too
    g = march(np.ones(shape), region, seed_values=[1.5, 4.0])
    np.testing.assert_array_equal(f.distance, g.distance)


def test_boolean_seed_equals_point_list():
    cost = smooth_cost((15, 16))
    region = np.zeros((15, 16), bool)
    region[3, 4] = region[10, 12] = True
    a = march(cost, region, labels=True)
    b = march(cost, [[3, 4], [10, 12]], labels=True)
    np.testing.assert_array_equal(a.distance, b.distance)
    np.testing.assert_array_equal(a.labels, b.labels)


# ---------------------------------------------------------------------------------------
# spacing, metric objects, dtypes, copies


@pytest.mark.parametrize("order", [1, 2])
def test_spacing_through_metric_equals_spacing_argument(order):
    cost = smooth_cost((14, 15))
    m = IsotropicMetric(cost, spacing=(0.5, 2.0))
    a = march(m, [[3, 4]], order=order)
    b = march(cost, [[3, 4]], spacing=(0.5, 2.0), order=order)
    np.testing.assert_array_equal(a.distance, b.distance)
    assert a.spacing == (0.5, 2.0) == b.spacing
    assert a.metric is m
    # the same spacing passed again is not a conflict
    c = march(m, [[3, 4]], spacing=(0.5, 2.0), order=order)
    np.testing.assert_array_equal(a.distance, c.distance)


def test_scalar_spacing_broadcasts_and_scales():
    cost = smooth_cost((10, 11, 12))
    a = march(cost, [[2, 3, 4]], spacing=0.25)
    b = march(cost, [[2, 3, 4]])
    assert a.spacing == (0.25, 0.25, 0.25)
    np.testing.assert_allclose(a.distance, 0.25 * b.distance, rtol=1e-12)
    m = IsotropicMetric(cost, spacing=0.25)
    np.testing.assert_array_equal(march(m, [[2, 3, 4]], spacing=0.25).distance, a.distance)


def test_anisotropic_spacing_3d_exact():
    shape = (6, 7, 8)
    f = march(np.ones(shape), [[1.0, 2.0, 3.0]], spacing=(0.5, 1.0, 2.0))
    np.testing.assert_allclose(f.distance, euclid(shape, (1, 2, 3), (0.5, 1.0, 2.0)), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("bad", [(1.0, 2.0), 0.5, (0.5, 2.5), [1.0, 1.0]])
def test_conflicting_spacing_raises(bad):
    m = IsotropicMetric(np.ones((5, 6)), spacing=(0.5, 2.0))
    with pytest.raises(ValueError, match="spacing"):
        march(m, [[1, 1]], spacing=bad)


def test_no_copy_of_c_contiguous_float64_cost():
    cost = np.ones((8, 9))
    m = IsotropicMetric(cost)
    assert np.shares_memory(m.cost, cost)
    f = march(cost, [[1, 1]])
    assert np.shares_memory(f.metric.cost, cost)
    # the cost is not modified
    assert np.all(cost == 1.0)


def test_non_contiguous_and_fortran_cost_are_copied_and_work():
    base = smooth_cost((20, 30))
    ref = march(np.ascontiguousarray(base[::2, ::3]), [[2, 3]])
    f = march(base[::2, ::3], [[2, 3]])
    np.testing.assert_array_equal(f.distance, ref.distance)
    g = march(np.asfortranarray(base), [[2, 3]])
    np.testing.assert_array_equal(g.distance, march(base, [[2, 3]]).distance)
    assert f.metric.cost.flags.c_contiguous


@pytest.mark.parametrize(
    "dtype", [np.float32, np.float16, np.int8, np.int32, np.int64, np.uint8, np.uint16, ">f8"]
)
def test_other_numeric_dtypes_are_accepted(dtype):
    cost64 = np.arange(1, 31, dtype=np.float64).reshape(5, 6) % 7 + 1
    cost = cost64.astype(dtype)
    f = march(cost, [[2, 2]])
    ref = march(cost.astype(np.float64), [[2, 2]])
    np.testing.assert_array_equal(f.distance, ref.distance)
    assert f.metric.cost.dtype == np.float64


def test_nested_lists_as_cost():
    f = march([[1, 1, 1], [1, 2, 1]], [[0, 0]])
    assert f.distance.shape == (2, 3)
    assert f.distance[0, 2] == 2.0


def test_read_only_cost():
    cost = np.ones((6, 6))
    cost.setflags(write=False)
    f = march(cost, [[0, 0]])
    assert f.distance[0, 5] == 5.0


def test_single_point_grids():
    for shape in [(1,), (1, 1), (1, 1, 1)]:
        f = march(np.ones(shape), [[0] * len(shape)])
        assert f.distance.shape == shape and f.distance.item() == 0.0
    f = march(np.ones((1, 7)), [[0, 3]])
    np.testing.assert_allclose(f.distance[0], np.abs(np.arange(7) - 3))


# ---------------------------------------------------------------------------------------
# Front.distance_at


def test_distance_at():
    f = march(np.ones((5, 5)), [[0, 0]])
    assert float(f.distance_at([[0, 1.5]])[0]) == 1.5  # docstring example
    pts = np.argwhere(np.ones((5, 5), bool)).astype(float)
    np.testing.assert_allclose(f.distance_at(pts), f.distance.ravel(), rtol=1e-15)
    # multilinear interpolation in the middle of a cell and on the upper border
    mid = f.distance_at([[1.5, 2.5]])[0]
    np.testing.assert_allclose(mid, f.distance[1:3, 2:4].mean(), rtol=1e-14)
    assert f.distance_at([[4.0, 4.0]])[0] == f.distance[4, 4]
    assert f.distance_at([4.0, 2.5]).shape == (1,)


def test_distance_at_1d_3d():
    f = march(np.ones(10), [[2]])
    np.testing.assert_allclose(f.distance_at([[5.25], [0.5]]), [3.25, 1.5], rtol=1e-14)
    g = march(np.ones((5, 6, 7)), [[0, 0, 0]], order=1, factoring=False)
    val = g.distance_at([[1.5, 2.5, 3.5]])[0]
    np.testing.assert_allclose(val, g.distance[1:3, 2:4, 3:5].mean(), rtol=1e-14)


def test_distance_at_unreached_corner_is_inf():
    f = march(np.ones((10, 10)), [[0, 0]], max_distance=3.0)
    assert np.isfinite(f.distance[2, 2]) and np.isinf(f.distance[2, 3])
    assert np.isinf(f.distance_at([[2.0, 2.5]])[0])
    assert np.isfinite(f.distance_at([[2.0, 2.0]])[0])
    assert np.isfinite(f.distance_at([[1.5, 1.5]])[0])


def test_distance_at_rejects_outside_points():
    f = march(np.ones((5, 5)), [[0, 0]])
    with pytest.raises(ValueError, match="points"):
        f.distance_at([[5.5, 0]])
    with pytest.raises(ValueError, match="points"):
        f.distance_at([[np.nan, 0]])


# ---------------------------------------------------------------------------------------
# the GIL is released while solving


def _cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover
        return os.cpu_count() or 1


def _time_pair(fn):
    """(time of fn(); fn() in a row, time of fn() in two threads at once)."""
    t0 = time.perf_counter()
    fn()
    fn()
    sequential = time.perf_counter() - t0
    threads = [threading.Thread(target=fn) for _ in range(2)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return sequential, time.perf_counter() - t0


def test_gil_released_python_runs_during_a_march():
    """While a march runs in a thread, the main thread keeps executing Python code.

    Independent of the number of free cores: with the GIL held for the whole solve the
    main thread could not run a single bytecode until the march returned."""
    cost = smooth_cost((600, 600))
    march(cost, [[300, 300]])  # warm up
    started = threading.Event()

    def worker():
        started.set()
        march(cost, [[300, 300]])

    best = 0.0
    for _ in range(3):
        t = threading.Thread(target=worker)
        t.start()
        started.wait()
        ticks = []
        while t.is_alive():
            ticks.append(time.perf_counter())
            time.sleep(0.001)
        t.join()
        started.clear()
        if len(ticks) < 3:
            continue
        # how long the main thread went without running: one GIL-holding solve = one gap
        gaps = np.diff(ticks)
        busy = ticks[-1] - ticks[0]
        best = max(best, len(ticks))
        if gaps.max() < 0.5 * busy:
            return
    pytest.fail(f"the main thread was blocked while march ran (ticks: {best})")


@pytest.mark.skipif(_cpus() < 2, reason="needs 2 CPUs")
def test_gil_released_two_threads_run_concurrently():
    """Two marches in two threads take clearly less than twice one march (< 1.8x)."""
    cost = smooth_cost((600, 600))

    def run():
        march(cost, [[300, 300]])

    run()  # warm up
    ratios = []
    for _ in range(5):
        seq, par = _time_pair(run)
        ratios.append(par / seq)
        if ratios[-1] < 0.9:
            return
    # Not faster: either the GIL is held or the second core is busy with something else.
    # Calibrate with a GIL-free CPU-bound task (hashlib releases the GIL on big buffers).
    import hashlib

    data = os.urandom(1 << 24)

    def hash_it():
        for _ in range(4):
            hashlib.sha256(data).digest()

    seq, par = _time_pair(hash_it)
    if par / seq > 0.8:
        pytest.skip(f"no free second core (GIL-free calibration ratio {par / seq:.2f}; march {min(ratios):.2f})")
    pytest.fail(f"two threads took {ratios} x the sequential time (calibration: {par / seq:.2f})")


# ---------------------------------------------------------------------------------------
# iterative scheme vs fast marching


_XF_FACTORED = pytest.mark.xfail(
    reason="BUG: with factoring on a variable cost the iterative scheme and fast marching "
    "disagree: in 2-D it converges to another fixed point (max |diff| 0.49 on 14x15), in 3-D "
    "it may not converge (stop == 'max_sweeps', residual ~0.02-0.04) or differs by 0.19-0.55",
    strict=True,
)


def _it_cases(factoring):
    cases = []
    for shape, seed in [((14, 15), (4, 6)), ((9, 1), (3, 0)), ((6, 7, 8), (2, 3, 4)), ((5, 5, 5), (0, 0, 0))]:
        for order in (1, 2):
            marks = []
            if factoring and shape != (9, 1):
                marks = [_XF_FACTORED]
            cases.append(pytest.param(shape, seed, order, marks=marks, id=f"{'x'.join(map(str, shape))}-o{order}"))
    return cases


def _iterative_vs_fm(shape, seed, order, factoring):
    cost = random_cost(shape, np.random.default_rng(sum(shape)))
    fm = march(cost, [seed], order=order, factoring=factoring)
    it = march(cost, [seed], order=order, factoring=factoring, method="iterative")
    assert it.method == "iterative" and it.sweeps > 0
    assert it.stop == "complete", (it.stop, it.sweeps, it.residual)
    assert it.residual <= 1e-12
    assert np.all(np.isfinite(it.distance))
    np.testing.assert_allclose(it.distance, fm.distance, rtol=0, atol=1e-10)


@pytest.mark.parametrize("shape, seed, order", _it_cases(False))
def test_iterative_agrees_with_fast_marching_unfactored(shape, seed, order):
    _iterative_vs_fm(shape, seed, order, False)


@pytest.mark.parametrize("shape, seed, order", _it_cases(True))
def test_iterative_agrees_with_fast_marching_factored(shape, seed, order):
    _iterative_vs_fm(shape, seed, order, True)


def test_iterative_1d_and_multiple_seeds_order_1():
    cost = random_cost((25,), np.random.default_rng(3))
    fm = march(cost, [[4], [20]], order=1)
    it = march(cost, [[4], [20]], order=1, method="iterative")
    np.testing.assert_allclose(it.distance, fm.distance, rtol=0, atol=1e-10)
    cost2 = random_cost((12, 13), np.random.default_rng(4))
    fm = march(cost2, [[2, 2], [9, 10]], order=1, factoring=False)
    it = march(cost2, [[2, 2], [9, 10]], order=1, factoring=False, method="iterative")
    np.testing.assert_allclose(it.distance, fm.distance, rtol=0, atol=1e-10)


def test_iterative_max_sweeps_stop():
    cost = smooth_cost((30, 30))
    f = march(cost, [[0, 0]], method="iterative", max_sweeps=1)
    assert f.stop == "max_sweeps" and f.sweeps == 1
    assert f.residual > 0


# ---------------------------------------------------------------------------------------
# regressions for bugs found while writing these tests


@pytest.mark.parametrize("order", [1, 2])
def test_factoring_high_cost_seed_is_causal(order):
    f = march(np.array([[6.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0]]), [[0, 0]], order=order)
    d = f.distance
    assert np.all(d >= 0)
    assert d[1, 1] >= max(d[0, 1], d[1, 0])  # a point is never below all its neighbours
    assert d[0, 2] >= d[0, 1]  # 0.098 < 1.0 today
    # without factoring it is fine
    g = march(np.array([[6.0, 1.0], [1.0, 1.0]]), [[0, 0]], order=order, factoring=False)
    assert g.distance[1, 1] >= 1.0


def test_target_near_a_grid_point_is_reached():
    t = [[0.0, 1e-300]]
    f = march(np.ones((1, 2)), [[0, 0]], targets=t)
    assert np.isfinite(f.distance_at(t)[0])
