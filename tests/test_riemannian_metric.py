"""Riemannian metrics and Selling's decomposition (groundwork of the anisotropic solver)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import geodesia
from geodesia.metrics import RiemannianMetric, selling_decomposition


def random_spd(rng, d, kappa_max):
    q, _ = np.linalg.qr(rng.normal(size=(d, d)))
    lam = np.exp(rng.uniform(-np.log(kappa_max), np.log(kappa_max), d))
    return q @ np.diag(lam) @ q.T


def reconstruct(rho, v):
    return np.einsum("...k,...ki,...kj->...ij", rho, v, v)


@pytest.mark.parametrize("d", [2, 3])
def test_selling_reproduces_the_tensor(d):
    rng = np.random.default_rng(d)
    D = np.stack([random_spd(rng, d, 100.0) for _ in range(500)])  # anisotropy up to 100
    rho, v = selling_decomposition(D)
    assert rho.shape == (500, d * (d + 1) // 2) and v.shape == (500, d * (d + 1) // 2, d)
    assert v.dtype == np.int32 and np.all(rho >= 0)
    np.testing.assert_allclose(reconstruct(rho, v), D, rtol=0, atol=1e-11 * np.abs(D).max())


def test_selling_of_identity_is_the_axes():
    rho, v = selling_decomposition(np.eye(2))
    used = {tuple(abs(x) for x in row) for row, r in zip(v, rho) if r > 0}
    assert used == {(1, 0), (0, 1)}


def test_selling_offsets_grow_with_anisotropy():
    theta = 0.3
    q = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    sizes = []
    for kappa in (1.0, 10.0, 100.0):
        D = q @ np.diag([kappa**2, 1.0]) @ q.T
        rho, v = selling_decomposition(D)
        sizes.append(np.abs(v[rho > 0]).max())
        np.testing.assert_allclose(reconstruct(rho, v), D, atol=1e-10 * kappa**2)
    assert sizes[0] <= sizes[1] <= sizes[2] and sizes[2] > 1


@settings(max_examples=200, deadline=None)
@given(st.integers(2, 3), st.floats(0, 2 * np.pi), st.floats(0, 4), st.integers(0, 2**31))
def test_selling_property(d, angle, log_kappa, seed):
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.normal(size=(d, d)))
    lam = np.exp(np.linspace(0, log_kappa, d)) * (1 + angle)
    D = q @ np.diag(lam) @ q.T
    rho, v = selling_decomposition(D)
    assert np.all(rho >= 0)
    np.testing.assert_allclose(reconstruct(rho, v), D, atol=1e-10 * lam.max())


def test_metric_stencils_are_in_index_space():
    H = np.broadcast_to(np.diag([4.0, 1.0]), (5, 6, 2, 2))
    m = RiemannianMetric(H, spacing=(0.5, 2.0))
    rho, v = m.stencils()
    # index-space dual: diag(1/4, 1) / spacing^2 = diag(1, 0.25)
    np.testing.assert_allclose(reconstruct(rho, v)[2, 3], np.diag([1.0, 0.25]), atol=1e-12)
    assert m.shape == (5, 6) and m.spacing == (0.5, 2.0)


@pytest.mark.parametrize(
    "tensors, match",
    [
        (np.ones((4, 4, 2)), "shape"),
        (np.ones((4, 4, 3, 3)), "shape"),
        (np.ones((4, 4, 4, 4, 4)), "shape"),
        (np.zeros((0, 3, 2, 2)), "empty"),
    ],
)
def test_metric_bad_shapes(tensors, match):
    with pytest.raises(ValueError, match=match):
        RiemannianMetric(tensors)


def test_metric_bad_values_name_count_and_index():
    H = np.tile(np.eye(2), (3, 4, 1, 1))
    bad = H.copy()
    bad[1, 2] = [[1.0, 0.5], [0.2, 1.0]]
    with pytest.raises(ValueError, match=r"1 tensor\(s\) are not symmetric, the first at \(1, 2\)"):
        RiemannianMetric(bad)
    bad = H.copy()
    bad[2, 3] = [[1.0, 2.0], [2.0, 1.0]]
    with pytest.raises(ValueError, match=r"not positive definite, the first at \(2, 3\)"):
        RiemannianMetric(bad)
    bad = H.copy()
    bad[0, 1, 0, 0] = np.nan
    with pytest.raises(ValueError, match=r"non-finite entries, the first at \(0, 1\)"):
        RiemannianMetric(bad)
    bad = H.copy()
    bad[0, 0] = np.diag([1e8, 1.0])
    with pytest.raises(ValueError, match="anisotropy bound"):
        RiemannianMetric(bad)
    with pytest.raises(TypeError, match="tensors"):
        RiemannianMetric(np.full((2, 2, 2, 2), "a"))


def test_selling_rejects_bad_input():
    with pytest.raises(ValueError, match="tensors"):
        selling_decomposition(np.eye(4))
    with pytest.raises(ValueError, match="positive definite"):
        selling_decomposition(-np.eye(3))


def test_stencils_are_built_once_and_reused():
    import geodesia

    H = np.broadcast_to(np.array([[3.0, 1.0], [1.0, 2.0]]), (20, 30, 2, 2))
    m = RiemannianMetric(H)
    assert m.stencil_bytes == 0
    a = geodesia.march(m, [[4, 5]])
    held = m.stencil_set
    assert m.stencil_bytes > 0
    b = geodesia.march(m, [[4, 5]], mask=np.ones((20, 30), bool))  # walls are per march
    assert m.stencil_set is held
    np.testing.assert_array_equal(a.distance, b.distance)


def test_threads_on_a_fresh_metric_build_its_stencils_once():
    """The stencils are built lazily, on first use, with the GIL released: threads that reach
    the build together must share one build (the metric's lock; without it each of 8 threads
    got its own in 10 of 10 tries), and marches started together on a fresh metric give the
    results of the same marches one after another."""
    from concurrent.futures import ThreadPoolExecutor
    from threading import Barrier

    H = np.broadcast_to(np.array([[3.0, 1.0], [1.0, 2.0]]), (100, 100, 2, 2))
    seeds = [[[10, 20]], [[50, 50]], [[90, 5]], [[40, 80]]] * 2
    alone = [geodesia.march(RiemannianMetric(H), s).distance for s in seeds]
    for _ in range(5):
        metric = RiemannianMetric(H)
        start = Barrier(len(seeds))

        def build(_, metric=metric, start=start):
            start.wait()  # all threads reach the lazy build at once
            return metric.stencil_set

        with ThreadPoolExecutor(max_workers=len(seeds)) as pool:
            held = list(pool.map(build, seeds))
        assert all(h is held[0] for h in held)
    metric = RiemannianMetric(H)
    start = Barrier(len(seeds))

    def work(s):
        start.wait()
        return geodesia.march(metric, s).distance

    with ThreadPoolExecutor(max_workers=len(seeds)) as pool:
        together = list(pool.map(work, seeds))
    for a, b in zip(alone, together, strict=True):
        np.testing.assert_array_equal(a, b)


def test_edges_option_is_checked_and_ghost_cells_are_cropped():
    H = np.broadcast_to([[10.0, 3.0], [3.0, 1.0]], (20, 30, 2, 2))
    with pytest.raises(ValueError, match="edges"):
        RiemannianMetric(H, edges="reflect")
    ghost = RiemannianMetric(H)
    assert ghost.ghost_cells() == ((1, 1), (3, 3))
    tensors = np.pad(ghost.tensors, ((1, 1), (3, 3), (0, 0), (0, 0)), mode="edge")
    front = geodesia.march(ghost, [[10, 15]], labels=True, targets=[[2, 3]])
    assert front.distance.shape == front.labels.shape == front.state.shape == (20, 30)
    assert front.accepted == int((front.state == geodesia.State.ACCEPTED).sum())
    # the same as marching the padded field by hand and cropping
    manual = geodesia.march(RiemannianMetric(tensors, edges="wall"), [[11, 18]], targets=[[3, 6]])
    acc = front.state == geodesia.State.ACCEPTED
    np.testing.assert_allclose(front.distance[acc], manual.distance[1:-1, 3:-3][acc], rtol=0, atol=1e-12)
    assert RiemannianMetric(H, edges="wall").ghost_cells() == ((0, 0), (0, 0))


@pytest.mark.parametrize("d", [2, 3])
def test_ghost_cells_are_the_reach_of_the_edge_stencils(d):
    """Per axis and side: the longest component along that axis of an offset (rho > 0) of
    the points on that face, here recomputed from the stencils of a varying field on a
    stretched grid."""
    rng = np.random.default_rng(3)
    shape = (9, 11, 7)[:d]
    a = rng.normal(size=(*shape, d, d))
    H = np.einsum("...ij,...kj->...ik", a, a) * 20 + np.eye(d)
    spacing = (0.5, 1.0, 2.0)[:d]
    metric = RiemannianMetric(H, spacing=spacing, max_anisotropy=1e4)
    rho, off = metric.stencils()
    reach = np.where(rho[..., None] > 0, np.abs(off), 0)
    expected = tuple(
        (int(np.take(reach, 0, axis=ax)[..., ax].max()), int(np.take(reach, n - 1, axis=ax)[..., ax].max()))
        for ax, n in enumerate(shape)
    )
    assert metric.ghost_cells() == expected and max(max(p) for p in expected) > 1
