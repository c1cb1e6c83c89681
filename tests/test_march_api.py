"""Behaviour of :func:`geodesia.march` and :class:`geodesia.Front`: basics, Voronoi labels,
stopping rules. Small grids only."""

from __future__ import annotations

import numpy as np
import pytest
from march_helpers import euclid, smooth_cost

import geodesia
from geodesia import Front, IsotropicMetric, State, march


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


