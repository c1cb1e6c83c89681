"""Solver answers that came back wrong without a word, and resource blow-ups on small inputs
(issue 15): each is now the right answer or a clear error, refused up front."""

import numpy as np
import pytest

import geodesia
from geodesia import RiemannianMetric, State, march, minimal_path


def test_iterative_tensor_march_leaves_unreachable_points_unaccepted():
    """Points behind a closed wall were marked ACCEPTED with distance inf."""
    H = np.broadcast_to(np.array([[3.0, 1.0], [1.0, 2.0]]), (12, 12, 2, 2)).copy()
    mask = np.ones((12, 12), bool)
    mask[:, 6] = False
    for method in ("iterative", "fast_marching"):
        f = march(RiemannianMetric(H), [[3, 2]], mask=mask, method=method, order=1)
        assert f.stop == "complete"
        assert np.all(f.state[:, 7:] == State.FAR) and np.all(np.isinf(f.distance[:, 7:]))
        assert f.accepted == 12 * 6 == np.count_nonzero(f.state == State.ACCEPTED)


def test_sub_voxel_seeds_closer_than_four_cells_do_not_undershoot():
    """Unfactored order 2 (seeds < 4 cells apart) differenced two seeds' frozen cell corners
    across the kink between them: 1.029 for 1.361 on a 1 x 4 grid."""
    seeds = [[0.0, 0.3582273916864299], [0.0, 0.6390304634071294]]
    exact = np.min(np.abs(np.arange(4.0)[:, None] - np.array(seeds)[:, 1]), axis=1)
    for method in ("fast_marching", "iterative"):
        f = march(np.ones((1, 4)), seeds, order=2, method=method)
        np.testing.assert_allclose(f.distance[0], exact, atol=1e-12)
    rng = np.random.default_rng(0)
    for _ in range(200):  # never below the exact distance of a constant cost
        s = np.c_[np.zeros(3), rng.uniform(0, 3, 3)]
        f = march(np.ones((1, 4)), s, order=2)
        ex = np.min(np.abs(np.arange(4.0)[:, None] - s[:, 1]), axis=1)
        assert np.all(f.distance[0] >= ex - 1e-12)


def test_tiny_bucket_width_is_refused_up_front():
    cost = np.ones((20, 20))
    with pytest.raises(ValueError, match="bucket_width: 1e-09 would need about"):
        march(cost, [[0, 0]], bucket_width=1e-9)
    spread = np.exp(np.linspace(0, np.log(1e12), 400)).reshape(20, 20)  # 12 decades
    with pytest.raises(ValueError, match="use at least"):
        march(spread, [[0, 0]], bucket_width=1e-3)
    f = march(cost, [[0, 0]], bucket_width=0.5)  # fine: a few buckets
    assert f.stop == "complete"


def test_tiny_backtracking_step_is_refused():
    with pytest.raises(ValueError, match=r"step: expected a value in \[0.001, 1\]"):
        minimal_path(np.ones((10, 10)), [[1, 1], [8, 8]], step=1e-9)
    p = minimal_path(np.ones((10, 10)), [[1, 1], [1, 8]], step=1e-3)
    assert p.length == pytest.approx(7.0)


def test_scales_larger_than_the_image_are_refused():
    img = np.random.default_rng(0).random((24, 40, 40)).astype(np.float32)
    with pytest.raises(ValueError, match="sigma: 1e\\+06 is 1e\\+06 samples along axis 0, more than"):
        geodesia.metrics.vesselness(img, [1e6])
    with pytest.raises(ValueError, match="sigma: 100 is"):
        geodesia.metrics.gradient_cost(img[0], 100.0)


def test_remeshing_a_mesh_of_two_components_is_an_error():
    a = geodesia.TriMesh.icosphere(2)
    b = geodesia.TriMesh(a.vertices + [3.0, 0.0, 0.0], a.faces)
    two = geodesia.TriMesh(np.vstack([a.vertices, b.vertices]), np.vstack([a.faces, b.faces + a.n_vertices]))
    with pytest.raises(ValueError, match="mesh: has 2 connected components"):
        geodesia.geodesic_remesh(two, 40)


def test_riemannian_tensors_are_read_only():
    H = np.broadcast_to(np.eye(2), (5, 5, 2, 2)).copy()
    m = RiemannianMetric(H).precompute()
    with pytest.raises(ValueError, match="read-only"):
        m.tensors[0, 0] = 100 * np.eye(2)
    H[0, 0] = 100 * np.eye(2)  # the caller's array is a copy's source, not the metric's
    assert m.tensors[0, 0, 0, 0] == 1.0


@pytest.mark.parametrize("bad", [10**20, 10**6 + 1, -1, 2.5, True])
def test_absurd_relaxation_counts_are_refused_up_front(bad):
    """geodesic_lloyd(s, 10**20) and geodesic_remesh(mesh, n, relax=10**20) ran forever."""
    s = geodesia.farthest_point_sampling(geodesia.TriMesh.icosphere(2), 12)
    with pytest.raises(ValueError, match=r"^iterations: expected an integer in \[0, 1,000,000\]"):
        geodesia.geodesic_lloyd(s, bad)
    with pytest.raises(ValueError, match=r"^relax: expected an integer in \[0, 1,000,000\]"):
        geodesia.geodesic_remesh(geodesia.TriMesh.icosphere(2), 12, relax=bad)


def test_lloyd_stops_at_its_fixed_point():
    """Once no sample moves, more iterations change nothing: a large count returns at once
    with the result of the iterations that reached the fixed point."""
    s = geodesia.farthest_point_sampling(np.ones((30, 30)), 6)
    ten = geodesia.geodesic_lloyd(s, 30)
    many = geodesia.geodesic_lloyd(s, 10**6)
    np.testing.assert_array_equal(many.points, ten.points)
    np.testing.assert_array_equal(many.labels, ten.labels)


@pytest.mark.parametrize("seed", range(30))
def test_factored_order_2_stays_near_the_first_order_scheme_on_wild_costs(seed):
    """Costs jumping by e^7 between cells made the factored order-2 update (the default for a
    point source) land far above any other scheme: 4.66 where plain fast marching gives 0.154
    (rng seed 8), up to 71x plain order 1 on these 30 fields. It now falls back to the plain
    update when it exceeds a known neighbour's value by more than 1.5 W h; smooth costs are
    untouched (bit-identical on the smooth
    costs compared, single and two seeds, orders 1 and 2). Measured here: at most 1.39x plain
    order 1 (whose own first-order error it is) outside the seed's cell."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(6, 14))
    c = np.exp(3.5 * rng.standard_normal((n, n)))
    f = march(c, [(3, 2)]).distance
    first = march(c, [(3, 2)], order=1, factoring=False).distance
    far = np.ones(c.shape, bool)
    far[2:5, 1:4] = False  # the seed cell's points keep their point-source values by design
    assert np.all(f[far] <= 2.0 * first[far])


def _line_metric(shape, direction, k):
    """H = I + k v v^T everywhere: strongly anisotropic along v (unit)."""
    v = np.asarray(direction, float) / np.linalg.norm(direction)
    H = np.eye(len(v)) + k * np.outer(v, v)
    return np.broadcast_to(H, (*shape, *H.shape)).copy()


@pytest.mark.parametrize("method,order", [("fast_marching", 1), ("fast_marching", 2), ("iterative", 1)])
def test_a_one_cell_gap_in_a_mask_lets_an_anisotropic_front_through(method, order):
    """No offset of the stencil of H = I + 9 v v^T (v at 30 degrees) passes a one-cell gap
    without touching a wall's corner: the 4 points behind it stayed at inf. Beside walls a
    point now also takes the straight face steps, |e_r|_H = sqrt(H_rr)."""
    H = _line_metric((8, 3), [np.cos(np.pi / 6), np.sin(np.pi / 6)], 9.0)
    mask = np.ones((8, 3), bool)
    mask[1] = [False, True, False]
    f = march(RiemannianMetric(H), [[6, 1]], mask=mask, method=method, order=order)
    assert np.all(np.isfinite(f.distance[mask]))
    assert f.distance[1, 1] == pytest.approx(f.distance[2, 1] + np.sqrt(H[1, 1, 0, 0]), rel=1e-12)
    assert f.distance[0, 1] == pytest.approx(f.distance[1, 1] + np.sqrt(H[0, 1, 0, 0]), rel=1e-12)


@pytest.mark.parametrize("d", [2, 3])
def test_every_point_face_connected_to_the_seed_is_reached_through_a_random_mask(d):
    """Finite distance exactly where the mask connects a point to the seed by faces, for
    random masks and random line metrics of anisotropy up to 50 (60 cases per dimension)."""
    from scipy import ndimage

    rng = np.random.default_rng(d)
    shape = (9, 9) if d == 2 else (7, 7, 7)
    for _ in range(60):
        H = _line_metric(shape, rng.normal(size=d), rng.uniform(0, 50))
        mask = rng.uniform(size=shape) > rng.uniform(0.2, 0.5)
        seed = np.argwhere(mask)[rng.integers(np.count_nonzero(mask))]
        lab, _ = ndimage.label(mask)
        connected = lab == lab[tuple(seed)]
        for method in ("fast_marching", "iterative"):
            f = march(RiemannianMetric(H), [seed], mask=mask, method=method, order=1)
            np.testing.assert_array_equal(np.isfinite(f.distance), connected)


@pytest.mark.parametrize("order", [1, 2])
def test_rough_tensor_fronts_reach_every_masked_point_face_connected_to_a_seed(order):
    """Rough 3-D tensors (A A^T + 0.3 I), random masks, one to three seeds: finite distance
    exactly where a seed is face-connected. The fuzzer's case (9 x 5 x 5, two seeds, order
    2) left a point whose one open face neighbour had been accepted above the front (the 3-D
    layered scheme's final value exceeds its queue key) unreached."""
    from pathlib import Path

    from scipy import ndimage

    case = np.load(Path(__file__).parent / "data" / "fuzz_march_3637.npz")  # benchmarks/fuzz_reliability.py --repro march 3637
    lab, _ = ndimage.label(case["mask"])
    for labels in (False, True):
        f = march(RiemannianMetric(case["tensors"]), case["seeds"], seed_values=float(case["seed_values"]), mask=case["mask"],
                  order=order, labels=labels)  # fmt: skip
        np.testing.assert_array_equal(np.isfinite(f.distance), np.isin(lab, lab[tuple(case["seeds"].astype(int).T)]))
    rng = np.random.default_rng(37)
    for _ in range(40):
        shape = (9, 5, 5)
        a = rng.standard_normal((*shape, 3, 3))
        metric = RiemannianMetric(a @ a.swapaxes(-1, -2) + 0.3 * np.eye(3), max_anisotropy=1e5)
        mask = rng.random(shape) > rng.uniform(0.2, 0.4)
        seeds = np.argwhere(mask)[rng.choice(np.count_nonzero(mask), int(rng.integers(1, 4)), replace=False)]
        lab, _ = ndimage.label(mask)
        connected = np.isin(lab, lab[tuple(seeds.T)])
        f = march(metric, seeds.astype(float), mask=mask, order=order)
        np.testing.assert_array_equal(np.isfinite(f.distance), connected)
