"""Riemannian marches: progress, cancellation, wide offsets, several factored seeds."""

from __future__ import annotations

import _thread
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import geodesia
from geodesia import RiemannianMetric, _core


def rotating_field(n: int, kappa: float, d: int = 2) -> np.ndarray:
    g = np.indices((n,) * d, dtype=float) / (n - 1)
    th = 2 * np.pi * g[0] + np.pi * g[1]
    if d == 2:
        v = np.stack([np.cos(th), np.sin(th)], -1)
    else:
        ph = np.pi * g[2] + 0.3
        v = np.stack([np.cos(th) * np.sin(ph), np.sin(th) * np.sin(ph), np.cos(ph)], -1)
    return (kappa**2 - 1) * v[..., :, None] * v[..., None, :] + np.eye(d)


def test_progress_callable_reaches_one():
    seen = []
    metric = RiemannianMetric(rotating_field(200, 5.0), spacing=1 / 199)
    front = geodesia.march(metric, [[100, 100]], progress=seen.append)
    assert seen and seen[-1] == 1.0 and all(0 <= v <= 1 for v in seen)
    np.testing.assert_array_equal(front.distance, geodesia.march(metric, [[100, 100]]).distance)


def test_progress_iterative_counts_sweeps():
    seen = []
    metric = RiemannianMetric(rotating_field(30, 3.0), spacing=1 / 29)
    front = geodesia.march(metric, [[15, 15]], order=1, method="iterative", factoring=False, progress=seen.append)
    assert seen[-1] == front.sweeps > 0


def test_cancel_stops_the_core():
    handle = _core.Progress()
    handle.cancel()
    n = 300  # > 16384 accepted points: the core looks at the flag
    metric = RiemannianMetric(rotating_field(n, 4.0), spacing=1 / (n - 1), edges="wall").precompute()
    with pytest.raises(_core.Cancelled):
        _core.march_riemann(
            stencils=metric.stencil_set, tensors=metric.tensors, seeds=np.array([[150.0, 150.0]]),
            seed_values=np.zeros(1), mask=None, targets=np.empty(0, np.int64), distance=np.empty((n, n)), labels=None,
            state=np.empty((n, n), np.uint8), order=2, factoring=True, max_distance=np.inf, iterative=False, tol=1e-12,
            max_sweeps=10, progress=handle,
        )


def test_ctrl_c_interrupts_a_long_tensor_march():
    metric = RiemannianMetric(rotating_field(1100, 10.0), spacing=1 / 1099, max_anisotropy=11).precompute()
    timer = threading.Timer(0.05, _thread.interrupt_main)
    t0 = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        for _ in range(50):  # tens of seconds of work unless interrupted
            geodesia.march(metric, [[550, 550]])
    assert time.perf_counter() - t0 < 2.0


def test_wide_offsets_take_the_int16_stencils():
    """Anisotropy 600 at 45 degrees: Selling offsets up to 151, beyond the int8 records;
    fast marching agrees with the sweeps of the same scheme, as with narrow stencils, and
    with the exact solution of the constant metric, u = sqrt(x^T M x), to the scheme's accuracy."""
    theta, kappa, n = 0.7836, 600.0, 303
    q = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    M = q @ np.diag([kappa**2, 1.0]) @ q.T / kappa
    wide = RiemannianMetric(np.broadcast_to(M, (n, n, 2, 2)), max_anisotropy=1e3)
    _, off = wide.stencils()
    assert np.abs(off).max() > 127
    x = np.indices((n, n), dtype=float) - n // 2
    exact = np.sqrt(np.einsum("i...,ij,j...->...", x, M, x))
    inner = exact > 0
    # measured (max |error| / max u, median relative error): order 1 0.079, 0.054; order 2 0.036, 0.012
    bounds = {1: (0.12, 0.081), 2: (0.054, 0.018)}
    for order in (1, 2):
        fm = geodesia.march(wide, [[n // 2, n // 2]], order=order, factoring=False)
        assert np.isfinite(fm.distance).all()
        if order == 1:  # the iterative scheme with a tensor metric is order 1 only
            it = geodesia.march(wide, [[n // 2, n // 2]], order=order, factoring=False, method="iterative")
            assert it.stop == "complete"
            np.testing.assert_allclose(it.distance, fm.distance, rtol=1e-12, atol=1e-14)
        err = np.abs(fm.distance - exact)
        assert err.max() / exact.max() < bounds[order][0], (order, err.max() / exact.max())
        assert np.median(err[inner] / exact[inner]) < bounds[order][1], (order, np.median(err[inner] / exact[inner]))
    narrow = RiemannianMetric(np.broadcast_to(np.diag([4.0, 1.0]), (n, n, 2, 2))).precompute()
    assert wide.stencil_bytes > narrow.stencil_bytes


@pytest.mark.parametrize("order", [1, 2])
def test_several_factored_seeds_do_not_need_labels(order):
    """The factoring centre at a point is its own seed, whether labels are asked or not."""
    metric = RiemannianMetric(rotating_field(60, 4.0), spacing=1 / 59)
    seeds = [[10.5, 12.25], [45, 40]]
    a = geodesia.march(metric, seeds, order=order, factoring=True)
    b = geodesia.march(metric, seeds, order=order, factoring=True, labels=True)
    np.testing.assert_array_equal(a.distance, b.distance)


def test_close_seeds_in_an_anisotropic_metric_get_no_wrong_seed_disc():
    """Order 2 freezes the points within 4 grid units of a point source; a disc point that
    is nearer another seed (anisotropy 10, seeds 11 grid units apart) must not be frozen."""
    n = 60
    H = np.broadcast_to(np.diag([100.0, 1.0]), (n, n, 2, 2))  # steps along axis 0 cost 10x
    metric = RiemannianMetric(H, spacing=1 / (n - 1))
    seeds = [[30, 27], [24, 18]]
    both = geodesia.march(metric, seeds, order=2, factoring=True).distance
    one = [geodesia.march(metric, [s], order=2, factoring=True).distance for s in seeds]
    assert np.abs(both - np.minimum(*one)).max() < 1e-3


def _dependents(metric: RiemannianMetric) -> np.ndarray:
    """How many stencils hold each grid point (its reverse stencil's length), walls at the edges."""
    rho, off = metric.stencils()
    shape = np.array(metric.shape)
    count = np.zeros(metric.shape, dtype=np.int64)
    x = np.indices(metric.shape).reshape(metric.ndim, -1).T
    for k in range(rho.shape[-1]):
        v = off[..., k, :].reshape(-1, metric.ndim)
        live = rho[..., k].reshape(-1) > 0
        for sign in (-1, 1):
            y = x + sign * v
            inside = live & np.all((y >= 0) & (y < shape), axis=1)
            np.add.at(count, tuple(y[inside].T), 1)
    return count


@pytest.mark.parametrize(("d", "n", "line"), [(2, 64, 8), (3, 24, 16)])
def test_long_reverse_stencils_spill_out_of_their_line(d, n, line):
    """A point's reverse stencil sits in one cache line of `line` slots, and the longer ones
    spill to a side list: with anisotropy 10 many points have more dependents than a line
    holds, and fast marching still agrees with the sweeps of the same scheme (order 1,
    causal: a dependent left out would show)."""
    metric = RiemannianMetric(rotating_field(n, 10.0, d), spacing=1 / (n - 1), edges="wall")
    count = _dependents(metric)
    assert (count > line - 1).mean() > 0.01 and count.max() > line
    seed = [[n // 2] * d]
    fm = geodesia.march(metric, seed, order=1, factoring=False)
    it = geodesia.march(metric, seed, order=1, factoring=False, method="iterative")
    assert it.stop == "complete" and np.isfinite(fm.distance).all()
    np.testing.assert_allclose(fm.distance, it.distance, rtol=0, atol=1e-13)


def test_concurrent_3d_marches_on_one_metric():
    """A 3D march keeps its queue values beside the stencil records, in the metric's
    stencils; a march that starts while another holds them works on a copy. Marches from
    several threads on one metric give the results of the same marches one after another."""
    n = 40
    metric = RiemannianMetric(rotating_field(n, 6.0, 3), spacing=1 / (n - 1)).precompute()
    seeds = [[[5, 7, 9]], [[30, 20, 10]], [[20, 20, 20]], [[12, 33, 25]]]
    alone = [geodesia.march(metric, s, order=2).distance for s in seeds]

    def work(k: int) -> np.ndarray:
        for _ in range(2):
            geodesia.march(metric, seeds[k], order=2)
        return geodesia.march(metric, seeds[k], order=2).distance

    with ThreadPoolExecutor(max_workers=len(seeds)) as pool:
        together = list(pool.map(work, range(len(seeds))))
    for a, b in zip(alone, together, strict=True):
        np.testing.assert_array_equal(a, b)
