"""march: walls, seed values, restarts and seed regions. Small grids only."""

from __future__ import annotations

import numpy as np
import pytest
from march_helpers import smooth_cost

from geodesia import State, march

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
    if method == "iterative" and factoring:  # the iterative scheme is the unfactored one
        with pytest.raises(ValueError, match="factoring"):
            march(cost, seeds, method=method, factoring=factoring)
        return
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


@pytest.mark.parametrize("factoring", [True, False, None])
def test_adjacent_seeds_order2_1d(factoring):
    """The one-sided second difference (4 u1 - u2) / 3 read two seeds' frozen values across
    the kink between them: 1.333 for 1 at x = 2 with factoring (issue 15)."""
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


