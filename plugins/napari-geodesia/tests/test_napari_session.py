"""The tracing model without napari or Qt: legs, cache, undo/redo, snapping, metrics."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import geodesia as geo
from conftest import distance_to, tube_image
from geodesia.data import synthetic_vessel_tree
from napari_geodesia import MetricCache, MetricSpec, TracingSession
from napari_geodesia._metrics import Cancelled, as_scalar_image, parse_sigmas


@pytest.fixture(scope="module")
def tube():
    img, centre = tube_image()
    metric = MetricSpec("vesselness", sigmas=(1.0, 2.0, 3.0)).compute(img, spacing=(0.5, 0.5))
    return img, centre, metric


def _on_curve(centre: np.ndarray, x: float) -> np.ndarray:
    return centre[np.argmin(np.abs(centre[:, 1] - x))]


def test_trace_follows_the_tube_in_physical_units(tube):
    _, centre, metric = tube
    s = TracingSession(metric, metric_key="tube")
    t = s.new_trace()
    for x in (10, 120, 230):
        s.add_waypoint(_on_curve(centre, x))
    assert len(s.pending_legs()) == 2
    path = s.path(t)
    assert s.legs_computed == 2
    d = distance_to(centre, path.points)
    assert d.max() < 1.5 and d.mean() < 0.6, (d.mean(), d.max())
    # physical units: spacing 0.5, so the length is about half the index length
    idx_len = np.linalg.norm(np.diff(path.points, axis=0), axis=1).sum()
    assert path.length == pytest.approx(0.5 * idx_len)
    assert path.grid.spacing == (0.5, 0.5)
    assert path.radii is not None and np.all(path.radii > 0)
    assert path.waypoints.tolist()[0] == 0 and path.waypoints[-1] == len(path.points) - 1


def test_only_changed_legs_are_recomputed_and_undo_recomputes_nothing(tube):
    _, centre, metric = tube
    s = TracingSession(metric)
    for x in (10, 80, 150):
        s.add_waypoint(_on_curve(centre, x))
    s.path()
    assert s.legs_computed == 2
    s.add_waypoint(_on_curve(centre, 220))  # one new leg at the end
    assert len(s.pending_legs()) == 1
    s.path()
    assert s.legs_computed == 3
    s.move_waypoint(1, _on_curve(centre, 90))  # a middle waypoint: its two legs
    assert len(s.pending_legs()) == 2
    s.path()
    assert s.legs_computed == 5
    assert s.undo() and s.pending_legs() == [] and s.path() is not None
    assert s.redo() and s.pending_legs() == []
    assert s.legs_computed == 5


def test_undo_removes_the_last_leg_and_redo_restores_it(tube):
    _, centre, metric = tube
    s = TracingSession(metric)
    for x in (10, 100, 200):
        s.add_waypoint(_on_curve(centre, x))
    full = s.path()
    assert s.undo()
    shorter = s.path()
    assert len(shorter.waypoints) == 2 and shorter.points[-1] == pytest.approx(_on_curve(centre, 100))
    assert shorter.length < full.length
    assert s.undo() and s.path() is None  # one waypoint: no path
    assert s.undo() and s.traces == []  # the first click also started the trace
    assert not s.undo()
    assert s.redo() and s.redo() and s.redo() and not s.redo()
    assert s.path().length == pytest.approx(full.length)


def test_several_traces_delete_and_select(tube):
    _, centre, metric = tube
    s = TracingSession(metric)
    a = s.new_trace()
    s.add_waypoint(_on_curve(centre, 10))
    s.add_waypoint(_on_curve(centre, 60))
    b = s.new_trace()
    s.add_waypoint(_on_curve(centre, 150))
    s.add_waypoint(_on_curve(centre, 200))
    assert s.traces == [a, b] and s.current == b
    pts, ids = s.all_waypoints()
    assert pts.shape == (4, 2) and ids.tolist() == [a, a, b, b]
    assert set(s.paths(compute=True)) == {a, b}
    s.select(a)
    s.add_waypoint(_on_curve(centre, 100))
    assert len(s.waypoints(a)) == 3 and len(s.waypoints(b)) == 2
    s.delete_trace(b)
    assert s.traces == [a] and s.current == a
    s.undo()
    assert s.traces == [a, b]
    with pytest.raises(ValueError, match="no trace 99"):
        s.select(99)


def test_snapping_moves_a_click_onto_the_tube(tube):
    _, centre, metric = tube
    s = TracingSession(metric, snap=4)
    on = _on_curve(centre, 60)
    p = s.add_waypoint(on + [3.0, 0.0])
    assert distance_to(centre, p[None])[0] < 1.0
    assert np.allclose(p, np.round(p))  # a grid point


def test_bad_points_and_missing_metric():
    s = TracingSession(geo.IsotropicMetric(np.ones((10, 12))))
    with pytest.raises(ValueError, match="outside the image"):
        s.add_waypoint([3, 40])
    with pytest.raises(ValueError, match="2 finite index"):
        s.add_waypoint([3, 4, 5])
    assert s.traces == [] and not s.can_undo  # a refused click changes nothing
    s2 = TracingSession(ndim=2)
    s2.add_waypoint([1, 1])
    s2.add_waypoint([5, 5])
    with pytest.raises(RuntimeError, match="no metric"):
        s2.compute_leg(*s2.pending_legs()[0])
    with pytest.raises(ValueError, match="expected a 2D metric"):
        s2.set_metric(geo.IsotropicMetric(np.ones((4, 4, 4))))
    with pytest.raises(ValueError, match="give a metric"):
        TracingSession()


def test_wall_between_points_raises_a_clear_error():
    cost = np.ones((20, 20))
    cost[:, 10] = np.inf
    s = TracingSession(geo.IsotropicMetric(cost))
    s.add_waypoint([5, 2])
    s.add_waypoint([5, 17])
    with pytest.raises(ValueError, match="cannot be reached"):
        s.path()


def test_3d_leg_on_the_vessel_tree():
    tree = synthetic_vessel_tree((40, 64, 64), spacing=(1.5, 1.0, 1.0), n_branches=1, seed=2)
    metric = MetricSpec("intensity", p=2).compute(tree.image, tree.spacing)
    trunk = tree.centerlines[0]
    s = TracingSession(metric, snap=1.5)
    s.add_waypoint(trunk[len(trunk) // 5])
    s.add_waypoint(trunk[4 * len(trunk) // 5])
    path = s.path()
    assert path.points.shape[1] == 3 and path.grid.spacing == (1.5, 1.0, 1.0)
    inside = tree.mask[tuple(np.rint(path.points).astype(int).T)]
    assert inside.mean() > 0.95  # inside the tube (intensity cost: it may cut bends)
    assert np.mean(distance_to(trunk, path.points)) < 2.0


def test_metric_spec_and_cache():
    img = np.random.default_rng(0).random((16, 16))
    cache = MetricCache(maxsize=2)
    seen = []
    for name in ("intensity", "background removal", "vesselness", "gradient"):
        m = cache.get_or_compute("layer", MetricSpec(name, sigmas=(1, 2)), img, (2.0, 1.0), progress=seen.append)
        assert isinstance(m, geo.IsotropicMetric) and m.spacing == (2.0, 1.0) and np.all(m.cost > 0)
    assert cache.computed == 4 and seen[-1] == 1.0
    m = cache.get_or_compute("layer", MetricSpec("gradient", sigmas=(1, 2)), img, (2.0, 1.0))
    assert cache.computed == 4  # cached
    cache.invalidate("layer")
    assert cache.get(MetricCache.key("layer", MetricSpec("gradient", sigmas=(1, 2)), (2.0, 1.0), None)) is None
    with pytest.raises(ValueError, match="metric: expected one of"):
        MetricSpec("frangi3000")
    with pytest.raises(ValueError, match="sigmas"):
        parse_sigmas("1, x")
    with pytest.raises(TypeError, match="multiscale"):
        as_scalar_image([img, img[::2, ::2]])


def test_vesselness_can_be_cancelled_from_its_progress_callback():
    img = np.random.default_rng(0).random((32, 32))

    def stop(fraction: float) -> None:
        if fraction > 0:
            raise Cancelled

    with pytest.raises(Cancelled):
        MetricSpec("vesselness", sigmas=(1, 2, 3)).compute(img, (1.0, 1.0), progress=stop)


def test_core_and_model_import_without_napari_or_qt():
    code = (
        "import sys, geodesia, napari_geodesia; "
        "bad = [m for m in sys.modules if m.split('.')[0] in ('napari', 'qtpy', 'PyQt5', 'PyQt6', 'PySide6', 'magicgui')]; "
        "assert not bad, bad"
    )
    src = str(__import__("pathlib").Path(__file__).resolve().parents[1] / "src")
    env = dict(__import__("os").environ, PYTHONPATH=src)
    subprocess.run([sys.executable, "-c", code], check=True, env=env, timeout=300)


def test_leg_box_size_estimates_the_crop():
    s = TracingSession(geo.IsotropicMetric(np.ones((100, 120))))
    a, b = np.array([50.0, 10.0]), np.array([50.0, 30.0])
    assert s.leg_box_size(a, b) == (67 - 34) * 47  # margin 16 around the two points
    s.roi = None
    assert s.leg_box_size(a, b) == 100 * 120
    s.roi = 0
    assert s.leg_box_size(a, b) == 1 * 21
    with pytest.raises(RuntimeError, match="no metric"):
        TracingSession(ndim=2).leg_box_size(a, b)


def test_finish_closes_the_trace_and_the_next_waypoint_starts_another():
    s = TracingSession(geo.IsotropicMetric(np.ones((20, 30))))
    s.add_waypoint([5, 2])
    s.add_waypoint([5, 20])
    s.finish()
    assert s.current is None and len(s.traces) == 1
    s.add_waypoint([10, 4])
    assert len(s.traces) == 2 and len(s.waypoints()) == 1
    assert s.undo() and len(s.traces) == 1  # the new trace and its waypoint were one edit


def test_display_sizes_are_fractions_of_the_physical_diagonal():
    from napari_geodesia._display import LINE_FRACTION, MARKER_FRACTION, display_sizes

    marker, line = display_sizes((2336, 3504), (0.005, 0.005))
    assert marker == pytest.approx(MARKER_FRACTION * np.hypot(2336, 3504))  # in pixels of the image
    assert line == pytest.approx(LINE_FRACTION * np.hypot(2336, 3504))
    m3, _ = display_sizes((64, 96, 96), (1.5, 1.0, 1.0))
    assert m3 * 1.0 == pytest.approx(MARKER_FRACTION * np.linalg.norm([96, 96, 96]))  # world units / scale[-1]
    with pytest.raises(ValueError, match="one value per axis"):
        display_sizes((10, 10), (1.0,))
    with pytest.raises(ValueError, match="positive"):
        display_sizes((10, 10), (1.0, 0.0))

