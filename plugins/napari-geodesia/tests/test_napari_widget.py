"""The tracing widget in a real (headless) napari viewer: clicks, worker, undo, 3D picks.

The widget is opened through napari's plugin machinery (:func:`conftest.plugin_widget`), as
the Plugins menu opens it: it then sees the viewer and its layers through proxies."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import distance_to, plugin_widget, tube_image
from geodesia.data import synthetic_vessel_tree

pytestmark = pytest.mark.viewer

TIMEOUT = 60_000  # ms


def _centre_at(centre: np.ndarray, x: float) -> np.ndarray:
    return centre[np.argmin(np.abs(centre[:, 1] - x))]


@pytest.fixture
def traced(make_napari_viewer, qtbot):
    """A viewer with the tube image (spacing 0.5 x 0.25), the widget and its metric ready."""
    viewer = make_napari_viewer()
    img, centre = tube_image()
    layer = viewer.add_image(img, name="tube", scale=(0.5, 0.25), translate=(10.0, -4.0))
    widget = plugin_widget(viewer, "Trace vessels")
    widget._image.value = layer
    widget.fields.metric.value = "vesselness"
    widget.fields.sigmas.value = "0.5, 1"  # physical units: 2-4 pixels across
    widget.start()
    qtbot.waitUntil(lambda: widget.session is not None and widget.session.metric is not None, timeout=TIMEOUT)
    return viewer, widget, layer, centre


def _click(widget, qtbot, point) -> None:
    """What a click in add mode does: Points.add at the data coordinates."""
    widget.binding.points.add(np.asarray(point, dtype=float))
    qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)


@pytest.mark.parametrize("in_worker", [False, True], ids=["small legs at once", "legs in a worker"])
def test_clicks_trace_a_path_on_the_vessel_with_the_image_scale(traced, qtbot, monkeypatch, in_worker):
    from napari_geodesia import _tracing_widget

    if in_worker:
        monkeypatch.setattr(_tracing_widget, "SYNC_VOXELS", 0)
    viewer, widget, layer, centre = traced
    for x in (15, 110, 220):
        _click(widget, qtbot, _centre_at(centre, x))
    shapes = widget.binding.shapes
    assert shapes in viewer.layers and len(shapes.data) == 1 and shapes.shape_type == ["path"]
    assert tuple(shapes.scale) == tuple(layer.scale) and tuple(shapes.translate) == tuple(layer.translate)
    assert tuple(widget.binding.points.scale) == tuple(layer.scale)
    pts = shapes.data[0]
    d = distance_to(centre, pts)
    assert d.mean() < 0.6 and d.max() < 1.5, (d.mean(), d.max())
    path = widget.paths()[0]
    assert path.grid.spacing == (0.5, 0.25) and path.grid.origin == (10.0, -4.0)
    # physical points are where napari draws the shape in world coordinates
    drawn = path.physical_points[np.isin(np.arange(len(path.points)), np.unique(np.r_[np.arange(0, len(path.points), 4), path.waypoints, len(path.points) - 1]))]
    assert np.allclose(drawn, pts * layer.scale + layer.translate)
    assert widget.session.legs_computed == 2
    assert widget.last_latency is not None and widget.last_latency < 5.0


@pytest.mark.parametrize("in_worker", [False, True], ids=["small legs at once", "legs in a worker"])
def test_undo_removes_the_last_leg_and_redo_brings_it_back(traced, qtbot, monkeypatch, in_worker):
    from napari_geodesia import _tracing_widget

    if in_worker:
        monkeypatch.setattr(_tracing_widget, "SYNC_VOXELS", 0)
    _, widget, _, centre = traced
    for x in (15, 110, 220):
        _click(widget, qtbot, _centre_at(centre, x))
    full = widget.binding.shapes.data[0].copy()
    widget.undo()
    qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)
    shorter = widget.binding.shapes.data[0]
    assert len(widget.binding.points.data) == 2
    assert len(shorter) < len(full) and np.allclose(shorter[-1], _centre_at(centre, 110), atol=1.5)
    assert np.allclose(full[: len(shorter)], shorter)  # the first leg is untouched
    widget.redo()
    qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)
    assert np.allclose(widget.binding.shapes.data[0], full)
    assert widget.session.legs_computed == 2  # undo/redo recomputed nothing


def test_delete_and_drag_waypoints_and_several_traces(traced, qtbot, tmp_path):
    _, widget, _, centre = traced
    for x in (15, 80, 140):
        _click(widget, qtbot, _centre_at(centre, x))
    points = widget.binding.points
    points.selected_data = {1}
    points.remove_selected()  # the middle waypoint: one straight leg replaces two
    qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)
    assert len(widget.session.waypoints()) == 2 and len(widget.binding.shapes.data) == 1
    widget.new_trace()
    _click(widget, qtbot, _centre_at(centre, 170))
    _click(widget, qtbot, _centre_at(centre, 230))
    assert len(widget.binding.shapes.data) == 2 and len(widget.session.traces) == 2
    data = np.array(points.data)
    data[-1] = _centre_at(centre, 210)  # drag the last waypoint
    points.data = data
    qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)
    assert np.allclose(widget.binding.shapes.data[1][-1], _centre_at(centre, 210), atol=2.5)
    widget.save_swc(tmp_path / "t.swc")
    from geodesia.io import read_swc

    rows = read_swc(tmp_path / "t.swc")
    assert len(rows) == sum(len(d) for d in widget.binding.shapes.data)  # the nodes drawn: one truth with File > Save
    widget.delete_trace()
    qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)
    assert len(widget.binding.shapes.data) == 1


def test_a_3d_click_goes_to_the_brightest_voxel_along_the_ray(make_napari_viewer, qtbot, monkeypatch):
    viewer = make_napari_viewer()
    tree = synthetic_vessel_tree((32, 48, 48), n_branches=0, noise=0.02, seed=3)
    layer = viewer.add_image(tree.image, scale=tree.spacing, name="tree")
    widget = plugin_widget(viewer, "Trace vessels")
    widget._image.value = layer
    widget.fields.metric.value = "intensity"
    widget.start()
    qtbot.waitUntil(lambda: widget.session is not None and widget.session.metric is not None, timeout=TIMEOUT)
    from napari_geodesia import _tracing_widget

    monkeypatch.setattr(_tracing_widget, "SYNC_VOXELS", 0)  # 3D legs go to the worker
    viewer.dims.ndisplay = 3
    viewer.camera.set_view_direction((1.0, 0.0, 0.0), up_direction=(0.0, -1.0, 0.0))  # along the first axis
    trunk = tree.centerlines[0]
    clicks = [trunk[len(trunk) // 4], trunk[3 * len(trunk) // 4]]
    for c in clicks:
        # a click lands on the near face of the volume, not on the vessel
        widget.binding.points.add(np.array([0.0, c[1], c[2]]))
        qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)
    wp = widget.session.waypoints()
    assert all(tree.mask[tuple(np.rint(p).astype(int))] for p in wp), wp
    assert len(widget.binding.shapes.data) == 1 and widget.binding.shapes.data[0].shape[1] == 3
    assert tuple(widget.binding.shapes.scale) == tree.spacing


def test_bad_click_is_reported_not_raised(traced, qtbot):
    _, widget, _, _ = traced
    widget.binding.points.add(np.array([500.0, 500.0]))
    qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)
    assert "outside the image" in widget.jobs.status.value
    assert len(widget.binding.points.data) == 0  # the refused point is taken back


def test_metric_computation_can_be_cancelled(make_napari_viewer, qtbot):
    viewer = make_napari_viewer()
    layer = viewer.add_image(np.random.default_rng(0).random((96, 128, 128)).astype(np.float32))
    widget = plugin_widget(viewer, "Trace vessels")
    widget._image.value = layer
    widget.fields.sigmas.value = "1, 2, 3, 4, 5, 6"
    widget.start()
    assert widget.jobs.busy
    widget.jobs.cancel()
    qtbot.waitUntil(lambda: not widget.jobs.busy, timeout=TIMEOUT)
    assert "cancelled" in widget.jobs.status.value and widget.session.metric is None


def test_trace_on_a_filtered_layer_while_viewing_the_raw_one(make_napari_viewer, qtbot):
    from geodesia.metrics import vesselness_filter
    viewer = make_napari_viewer()
    img, centre = tube_image(seed=1)
    raw = viewer.add_image(img, name="raw", scale=(0.5, 0.5))
    filtered = viewer.add_image(vesselness_filter(img, sigmas=(1.0, 2.0), spacing=(0.5, 0.5)).response, name="vesselness", scale=(0.5, 0.5))
    widget = plugin_widget(viewer, "Trace vessels")
    widget._image.value, widget._source.value = raw, filtered
    widget.fields.metric.value = "intensity"  # cheap: bright on the filtered layer = on the vessel
    widget.fields.p.value = 2.0
    widget.start()
    qtbot.waitUntil(lambda: widget.session is not None and widget.session.metric is not None, timeout=TIMEOUT)
    for x in (20, 200):
        _click(widget, qtbot, _centre_at(centre, x))
    assert widget.binding.image is raw and widget.binding.shapes.name == "traces: raw"
    assert distance_to(centre, widget.paths()[0].points).mean() < 1.0
    other = viewer.add_image(np.zeros((10, 10)), name="small")
    widget._source.value = other  # a layer on another grid is refused with a message
    widget.start()
    assert "must have the shape" in widget.jobs.status.value


def test_deleted_traces_layer_comes_back_and_new_data_drop_the_metric(traced, qtbot):
    viewer, widget, layer, centre = traced
    _click(widget, qtbot, _centre_at(centre, 20))
    viewer.layers.remove(widget.binding.shapes)
    _click(widget, qtbot, _centre_at(centre, 90))
    assert widget.binding.shapes in viewer.layers and len(widget.binding.shapes.data) == 1
    assert tuple(widget.binding.shapes.scale) == tuple(layer.scale)
    key = next(iter(widget._metrics._items))
    layer.data = layer.data[::-1].copy()  # the user replaced the image: its metric is stale
    assert widget._metrics.get(key) is None


def test_a_job_cancelled_from_inside_reports_and_frees_the_bar(make_napari_viewer, qtbot):
    """The path where the computation itself stops (its progress callable raises) before
    the worker sees quit(): it must end as a reported error, not hang the job bar."""
    from napari_geodesia._common import JobBar

    bar = JobBar()
    results = []

    def slow(progress):
        for k in range(200):
            progress(k / 200)
            __import__("time").sleep(0.01)
        return "finished"

    bar.run(slow, done=results.append, always=lambda: results.append("always"), what="slow job")
    bar._cancel.set()  # no quit(): only the progress callable notices
    qtbot.waitUntil(lambda: not bar.busy, timeout=TIMEOUT)
    qtbot.waitUntil(lambda: "always" in results, timeout=TIMEOUT)
    assert "cancelled" in bar.status.value and "finished" not in results


def test_a_dask_layer_is_traced_with_the_lazy_vesselness(make_napari_viewer, qtbot):
    """A dask (or zarr) layer is never read whole: the metric is a LazyVesselness that
    filters the boxes around the clicked legs only, and the trace follows the tube as on
    the in-memory image."""
    import dask.array as da

    from geodesia.metrics import LazyVesselness

    viewer = make_napari_viewer()
    img, centre = tube_image((160, 720))
    layer = viewer.add_image(da.from_array(img, chunks=64), name="lazy tube", scale=(0.5, 0.25))
    widget = plugin_widget(viewer, "Trace vessels")
    widget._image.value = layer
    widget.fields.metric.value = "vesselness"
    widget.fields.sigmas.value = "0.5, 1"
    widget.start()
    qtbot.waitUntil(lambda: widget.session is not None and widget.session.metric is not None, timeout=TIMEOUT)
    metric = widget.session.metric
    assert isinstance(metric, LazyVesselness) and metric.computed == 0
    assert len(metric.calibration_boxes) == 8 and metric.gamma is not None and metric.vmax is not None  # calibrated
    for x in (300, 360, 420):
        _click(widget, qtbot, _centre_at(centre, x))
    d = distance_to(centre, widget.binding.shapes.data[0])
    assert d.mean() < 0.6 and d.max() < 1.5, (d.mean(), d.max())
    assert 0 < metric.computed < 0.5 * img.size  # only the legs' boxes were filtered
    path = widget.paths()[0]
    assert path.radii is not None and len(path.radii) == len(path.points)
