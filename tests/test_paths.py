"""Minimal paths: exact cases, waypoints, cropping, radii, bad input and robustness."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import geodesia
from geodesia import IsotropicMetric, RiemannianMetric, minimal_path


def _segment_distance(points, a, b):
    """Distance of each point to the segment [a, b]."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    t = np.clip((points - a) @ (b - a) / np.dot(b - a, b - a), 0, 1)
    return np.linalg.norm(points - (a + t[:, None] * (b - a)), axis=1)


@pytest.mark.parametrize("spacing", [1.0, (0.5, 2.0)])
def test_constant_cost_gives_the_straight_segment(spacing):
    a, b = [3.3, 4.1], [40.7, 27.2]
    p = minimal_path(np.ones((45, 31)), [a, b], spacing=spacing)
    assert p.points[0].tolist() == a and p.points[-1].tolist() == b
    d = _segment_distance(p.points, a, b)
    assert d.max() < 0.1  # grid cells; measured 0.023 and 0.075 (the flow near the seed)
    exact = np.linalg.norm((np.array(b) - a) * np.broadcast_to(spacing, 2))
    assert p.length == pytest.approx(exact, rel=1e-4)
    assert p.geodesic_length == pytest.approx(exact, rel=1e-4)  # interpolated at the sub-voxel start
    assert p.discrete_steps == 0


def test_anisotropic_constant_metric_path_is_straight_not_the_gradient_line():
    """With H constant the geodesic is the straight segment; -grad u would bend it."""
    th = 0.5
    e = np.array([np.cos(th), np.sin(th)])
    H = 100 * np.outer(e, e) + (np.eye(2) - np.outer(e, e))  # anisotropy 10
    n = 61
    m = RiemannianMetric(np.broadcast_to(H, (n, n, 2, 2)))
    a, b = [10.0, 50.0], [50.0, 12.0]
    p = minimal_path(m, [a, b])
    d = _segment_distance(p.points, a, b)
    assert d.max() < 0.5  # below one grid cell; the gradient descent deviates by ~10 cells
    exact = np.sqrt((np.subtract(b, a)) @ H @ np.subtract(b, a))
    assert p.geodesic_length == pytest.approx(exact, rel=2e-2)


def _brachistochrone(n, riemannian):
    h = 2 * np.pi / (n - 1)
    z0 = min(h / 2, 0.01)
    nz = int(np.ceil((2.1 - z0) / h)) + 1
    z = z0 + h * np.arange(nz)
    if riemannian:
        m = RiemannianMetric((1 / z)[:, None, None, None] * np.eye(2) * np.ones((nz, n, 1, 1)), spacing=h, origin=(z0, 0))
    else:
        m = IsotropicMetric(np.broadcast_to((1 / np.sqrt(z))[:, None], (nz, n)), spacing=h, origin=(z0, 0))
    ta, tb = 0.2, 2 * np.pi - 0.4
    ends = [[1 - np.cos(t), t - np.sin(t)] for t in (ta, tb)]
    p = minimal_path(m, ends, physical=True)
    t = np.linspace(0, 2 * np.pi, 100_001)
    cycloid = np.stack([1 - np.cos(t), t - np.sin(t)], 1)
    from scipy.spatial import cKDTree

    dist, _ = cKDTree(cycloid).query(p.physical_points)
    return h, dist.max(), p.geodesic_length, np.sqrt(2) * (tb - ta)


@pytest.mark.parametrize("riemannian", [False, True])
def test_brachistochrone_follows_the_cycloid_and_converges(riemannian):
    """ANCHORS case 5: metric Id / z, minimal path = cycloid (t - sin t, 1 - cos t).

    Measured at 128 / 256 / 512 points per side, max distance to the cycloid and relative
    excess of the geodesic length over sqrt(2) (t_b - t_a): isotropic 1.61e-2 / 4.90e-3 /
    1.02e-3 and 1.28e-2 / 4.32e-3 / 6.9e-4; Riemannian 1.64e-2 / 3.60e-3 / 8.0e-4 and
    1.71e-2 / 5.80e-3 / 1.01e-3."""
    bounds = {  # n: (distance, length), about 1.4x the measured values
        False: {128: (2.2e-2, 1.75e-2), 256: (6.7e-3, 6e-3), 512: (1.4e-3, 9.5e-4)},
        True: {128: (2.2e-2, 2.3e-2), 256: (5e-3, 8e-3), 512: (1.1e-3, 1.4e-3)},
    }[riemannian]
    errors = []
    for n in (128, 256, 512):
        h, err, length, exact = _brachistochrone(n, riemannian)
        errors.append(err)
        assert err < bounds[n][0], (n, err)
        assert 0 < length / exact - 1 < bounds[n][1], (n, length / exact - 1)
    assert errors[2] < 0.2 * errors[0]


def test_waypoints_are_visited_in_order():
    cost = np.ones((40, 40))
    pts = [[5.0, 5.0], [5.0, 30.0], [30.0, 30.0], [30.0, 5.0]]
    p = minimal_path(cost, pts)
    assert p.points[p.waypoints].tolist() == pts
    assert p.geodesic_length == pytest.approx(75.0, rel=1e-9)
    assert p.length == pytest.approx(75.0, rel=1e-6)


def _maze():
    cost = np.ones((60, 80))
    cost[5:, 20] = np.inf  # a wall open at the top
    cost[:55, 50] = np.inf  # and one open at the bottom
    return cost


@pytest.mark.parametrize("roi", ["auto", 0.0, 3.0])
def test_cropped_legs_match_the_whole_grid(roi):
    cost = _maze()
    ends = [[30.0, 5.0], [30.0, 75.0]]
    full = minimal_path(cost, ends)
    crop = minimal_path(cost, ends, roi=roi)
    assert crop.geodesic_length == pytest.approx(full.geodesic_length, rel=1e-9)
    assert np.abs(crop.points.min(0) - full.points.min(0)).max() < 1e-6


def test_unreachable_points_and_walls_are_clear_errors():
    cost = np.ones((20, 20))
    cost[:, 10] = np.inf
    with pytest.raises(ValueError, match="cannot be reached"):
        minimal_path(cost, [[5, 2], [5, 17]])
    with pytest.raises(ValueError, match="cannot be reached"):
        minimal_path(cost, [[5, 10], [5, 2]])  # start in the wall
    with pytest.raises(ValueError, match="outside the grid"):
        minimal_path(cost, [[5, 2], [25, 2]])
    with pytest.raises(ValueError, match="at least 2"):
        minimal_path(cost, [[5, 2]])
    with pytest.raises(ValueError, match="step"):
        minimal_path(cost, [[5, 2], [6, 3]], step=2)
    with pytest.raises(ValueError, match="roi"):
        minimal_path(cost, [[5, 2], [6, 3]], roi=-1)
    with pytest.raises(ValueError, match="cost"):
        minimal_path(np.full((5, 5), np.nan), [[1, 1], [3, 3]])


def test_constant_and_one_point_paths():
    p = minimal_path(np.full((8, 8), 3.0), [[2, 2], [2, 2]])
    assert len(p) == 1 and p.geodesic_length == 0 and p.length == 0


def test_radii_are_sampled_from_the_metric():
    r = np.tile(np.linspace(1, 3, 21), (11, 1))
    m = IsotropicMetric(np.ones((11, 21))).with_radius(r)
    p = minimal_path(m, [[5, 0], [5, 20]])
    assert p.radii is not None
    np.testing.assert_allclose(p.radii, 1 + p.points[:, 1] / 10, atol=1e-12)
    q = p.resample(2.0)
    assert len(q) == 11 and q.radii is not None
    np.testing.assert_allclose(q.radii, 1 + q.points[:, 1] / 10, atol=1e-12)


def test_snapping_moves_points_onto_the_cheapest_voxel():
    cost = np.ones((30, 30))
    cost[:, 15] = 0.05  # a cheap vertical line
    p = minimal_path(cost, [[3, 13], [26, 17]], snap=3)
    assert p.points[0].tolist() == [3.0, 15.0] and p.points[-1].tolist() == [26.0, 15.0]
    assert np.allclose(p.points[:, 1], 15.0)


def test_backtrack_ends_at_the_seed_of_its_voronoi_cell():
    f = geodesia.march(np.ones((30, 30)), [[5.0, 5.0], [24.0, 24.0]], labels=True)
    p = f.geodesic([20, 27])
    assert p.points[-1].tolist() == [24.0, 24.0]
    q = geodesia.backtrack(f, [2, 9])
    assert q.points[-1].tolist() == [5.0, 5.0]
    with pytest.raises(TypeError, match="front"):
        geodesia.backtrack("front", [1, 1])


def test_3d_path_with_anisotropic_spacing():
    m = IsotropicMetric(np.ones((20, 30, 25)), spacing=(3.0, 1.0, 0.5))
    a, b = [2.0, 3.0, 4.0], [17.0, 25.0, 20.0]
    p = minimal_path(m, [a, b], roi="auto")
    d = _segment_distance(p.points, a, b)
    assert d.max() < 0.15  # grid cells, with a 6:1 aspect ratio; measured 0.092
    assert p.physical_points.shape[1] == 3


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**31 - 1),
    roughness=st.floats(0.0, 3.0),
    order=st.sampled_from([1, 2]),
    riemannian=st.booleans(),
)
def test_paths_always_end_at_the_target_and_descend(seed, roughness, order, riemannian):
    """Random rough metrics: never a hang, the path starts and ends where asked and stays
    below the start's distance at its vertices, except inside a stencil step: from a grid
    point the path may follow a Selling offset (a straight segment to another grid point, cut
    into pieces of at most 2 cells), and the bilinear interpolant of the distances at the
    pieces' ends is not a distance along that segment (it exceeded the start's value by 0.12
    and 0.16 in 2 of 1,540 random cases, found by a fresh run's random examples)."""
    rng = np.random.default_rng(seed)
    shape = (17, 19)
    cost = np.exp(roughness * rng.standard_normal(shape))
    if riemannian:
        a = rng.standard_normal(shape + (2, 2))
        metric = RiemannianMetric(np.einsum("...ij,...kj->...ik", a, a) + 0.2 * np.eye(2), max_anisotropy=1e4)
    else:
        metric = IsotropicMetric(cost)
    pts = rng.uniform(0, np.array(shape) - 1, size=(2, 2))
    p = minimal_path(metric, pts, order=order)
    assert np.allclose(p.points[0], pts[0]) and np.allclose(p.points[-1], pts[1])
    assert np.isfinite(p.geodesic_length) and p.geodesic_length >= 0
    f = geodesia.march(metric, [pts[1]], order=order)
    q = p.points[:-1]  # (interpolating at the seed itself is meaningless)
    u = f.distance_at(q)
    assert np.all(u[~_inside_stencil_steps(q)][1:] <= u[0] * (1 + 1e-9))


def _inside_stencil_steps(q: np.ndarray) -> np.ndarray:
    """Vertices strictly inside a straight run between two grid-point vertices of a path."""
    node = np.flatnonzero(np.all(q == np.round(q), axis=1))
    inside = np.zeros(len(q), bool)
    for i, j in zip(node[:-1], node[1:], strict=True):
        if j - i < 2:
            continue
        d, e = q[j] - q[i], q[i + 1 : j] - q[i]
        if np.all(np.abs(d[0] * e[:, 1] - d[1] * e[:, 0]) < 1e-9 * max(1.0, float(d @ d))):  # collinear
            inside[i + 1 : j] = True
    return inside


def test_backtrack_next_to_unreached_points_and_walls_ends_at_the_seed():
    """ITK's path filter stalls where the gradient vanishes next to unreached values (its
    issue #61): here the front stops at max_distance and paths start on its edge."""
    rng = np.random.default_rng(4)
    cost = np.exp(rng.standard_normal((60, 60)))
    cost[20:40, 30] = np.inf
    f = geodesia.march(cost, [[30.0, 10.0]], max_distance=40.0)
    edge = np.argwhere(np.isfinite(f.distance) & (f.distance > 0.9 * np.nanmax(np.where(np.isfinite(f.distance), f.distance, 0))))
    for start in edge[:: max(len(edge) // 25, 1)]:
        p = f.geodesic(start)
        assert p.points[-1].tolist() == [30.0, 10.0]
        assert len(p) < 2000


@pytest.mark.parametrize("order", [1, 2])
def test_goal_directed_march_with_zero_weight_is_the_exact_march(order):
    """astar.hpp with lambda = 0 reproduces fast marching (no factoring) bit for bit."""
    from geodesia.grid import march_toward

    rng = np.random.default_rng(1)
    m = IsotropicMetric(np.exp(0.5 * rng.standard_normal((60, 70))))
    a, b = np.array([5.0, 6.0]), np.array([50.0, 61.0])
    exact = geodesia.march(m, [b], order=order, factoring=False)
    f = march_toward(m, b, a, targets=a[None], order=order, weight=0.0)
    ok = np.isfinite(f.distance)
    np.testing.assert_array_equal(f.distance[ok], exact.distance[ok])
    assert ok[5, 6]


def test_heuristic_paths_end_where_asked_and_visit_fewer_points():
    from geodesia.grid import leg_targets, march_toward

    m = IsotropicMetric(np.ones((120, 120)))
    a, b = np.array([10.0, 10.0]), np.array([100.0, 90.0])
    for w in (0.5, 1.0):
        p = minimal_path(m, [a, b], heuristic=w)
        assert p.points[0].tolist() == a.tolist() and p.points[-1].tolist() == b.tolist()
        assert p.geodesic_length == pytest.approx(np.hypot(90, 80), rel=0.15)
    full = geodesia.march(m, [b], targets=leg_targets(a, m.shape))
    fast = march_toward(m, b, a, targets=leg_targets(a, m.shape), order=2, weight=1.0)
    assert fast.accepted < 0.5 * full.accepted
    cost = np.ones((40, 40))
    cost[:, 20] = np.inf
    with pytest.raises(ValueError, match="cannot be reached"):
        minimal_path(cost, [[5, 5], [5, 35]], heuristic=1.0)
    with pytest.raises(ValueError, match="lies in a wall"):
        minimal_path(cost, [[5, 5], [5, 20]], heuristic=1.0)
    with pytest.raises(ValueError, match="heuristic"):
        minimal_path(cost, [[5, 5], [6, 6]], heuristic=2.0)
    with pytest.raises(TypeError, match="heuristic"):
        minimal_path(cost, [[5, 5], [6, 6]], heuristic="fast")
    H = RiemannianMetric(np.broadcast_to(np.eye(2), (10, 10, 2, 2)))
    with pytest.raises(ValueError, match="isotropic"):
        minimal_path(H, [[1, 1], [8, 8]], heuristic=0.5)
    mask = np.ones((40, 40), bool)
    mask[:, 10] = False
    with pytest.raises(ValueError, match="cannot be reached"):
        minimal_path(np.ones((40, 40)), [[5, 5], [5, 35]], heuristic=0.5, mask=mask)


_JUNK = st.one_of(
    st.none(),
    st.text(max_size=3),
    st.floats(allow_nan=True, allow_infinity=True),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4),
    st.lists(st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), min_size=0, max_size=4), max_size=4),
)


@settings(max_examples=150, deadline=None)
@given(points=_JUNK, step=st.one_of(st.floats(allow_nan=True), st.text(max_size=2)), roi=st.one_of(st.none(), st.floats(allow_nan=True), st.text(max_size=4)))
def test_bad_path_arguments_raise_clear_errors(points, step, roi):
    """Junk points, steps and rois: ValueError or TypeError naming the argument, never a
    crash (the C++ layer only ever sees validated input)."""
    cost = np.ones((8, 9))
    try:
        minimal_path(cost, points, step=step, roi=roi)
    except (ValueError, TypeError) as exc:
        assert any(name in str(exc) for name in ("points", "step", "roi")), str(exc)


def test_progress_reports_legs_and_an_exception_cancels_the_trace():
    cost = np.ones((300, 300))
    seen = []
    minimal_path(cost, [[5, 5], [150, 150], [290, 290]], progress=seen.append)
    assert seen and seen[-1] == pytest.approx(1.0) and all(0 <= f <= 1 for f in seen)
    assert seen == sorted(seen)

    class Stop(Exception):
        pass

    def stop(fraction):
        raise Stop

    with pytest.raises(Stop):
        minimal_path(np.ones((1500, 1500)), [[5, 5], [1490, 1490]], progress=stop)
    with pytest.raises(TypeError, match="progress"):
        minimal_path(cost, [[5, 5], [6, 6]], progress=3)
