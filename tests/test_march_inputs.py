"""march: spacing and input types, distance_at, the GIL, iterative vs fast marching, and
regressions. Small grids only."""

from __future__ import annotations

import os
import threading
import time

import numpy as np
import pytest
from march_helpers import euclid, random_cost, smooth_cost

from geodesia import IsotropicMetric, march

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


def _it_cases():
    cases = []
    for shape, seed in [((14, 15), (4, 6)), ((9, 1), (3, 0)), ((6, 7, 8), (2, 3, 4)), ((5, 5, 5), (0, 0, 0))]:
        for order in (1, 2):
            cases.append(pytest.param(shape, seed, order, id=f"{'x'.join(map(str, shape))}-o{order}"))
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


@pytest.mark.parametrize("shape, seed, order", _it_cases())
def test_iterative_agrees_with_fast_marching_unfactored(shape, seed, order):
    _iterative_vs_fm(shape, seed, order, False)


@pytest.mark.parametrize("shape, seed, order", _it_cases())
def test_iterative_refuses_factoring_and_defaults_to_the_unfactored_scheme(shape, seed, order):
    """The factored system has several fixed points where its update is not causal (the
    sweeps settled 0.49 away from fast marching on 14x15, or did not converge in 3-D):
    factoring=True is refused, and by default the iterative scheme is unfactored."""
    cost = random_cost(shape, np.random.default_rng(sum(shape)))
    with pytest.raises(ValueError, match="factoring: the iterative scheme solves the unfactored system only"):
        march(cost, [seed], order=order, factoring=True, method="iterative")
    it = march(cost, [seed], order=order, method="iterative")
    fm = march(cost, [seed], order=order, factoring=False)
    assert it.stop == "complete"
    np.testing.assert_allclose(it.distance, fm.distance, rtol=0, atol=1e-10)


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
