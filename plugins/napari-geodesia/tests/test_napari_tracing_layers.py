"""The tracing widget's layers, opened through napari's plugin machinery (issue 17): removed
layers, Cancel, multiscale images, sizes, units and keys."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import distance_to, plugin_widget, tube_image

pytestmark = pytest.mark.viewer

TIMEOUT = 60_000  # ms


def _centre_at(centre: np.ndarray, x: float) -> np.ndarray:
    return centre[np.argmin(np.abs(centre[:, 1] - x))]


def _started(viewer, qtbot, layer, metric="intensity"):
    widget = plugin_widget(viewer, "Trace vessels")
    widget._image.value = layer
    widget.fields.metric.value = metric
    widget._start.native.click()  # a Qt slot: an exception here aborts a plain PyQt6 program
    qtbot.waitUntil(lambda: widget.session is not None and widget.session.metric is not None, timeout=TIMEOUT)
    return widget


def _click(widget, qtbot, point) -> None:
    widget.binding.points.add(np.asarray(point, dtype=float))
    qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)


def _layer_names(viewer) -> list[str]:
    return [x.name for x in viewer.layers]


def test_a_removed_waypoints_layer_comes_back_with_the_session(make_napari_viewer, qtbot):
    viewer = make_napari_viewer()
    img, centre = tube_image()
    layer = viewer.add_image(img, name="tube", scale=(0.5, 0.25))
    widget = _started(viewer, qtbot, layer)
    for x in (20, 110):
        _click(widget, qtbot, _centre_at(centre, x))
    viewer.layers.remove(widget.binding.points)
    assert "waypoints: tube" not in viewer.layers
    widget._start.native.click()  # raised ValueError (a removed layer made active)
    points = widget.binding.points
    assert points in viewer.layers and len(points.data) == 2 and viewer.layers.selection.active == points
    assert tuple(points.scale) == (0.5, 0.25) and points.mode == "add"
    _click(widget, qtbot, _centre_at(centre, 200))  # tracing goes on, on the same trace
    assert len(widget.session.waypoints()) == 3 and len(widget.binding.shapes.data) == 1
    assert distance_to(centre, widget.binding.shapes.data[0]).mean() < 1.0
    viewer.layers.remove(widget.binding.points)
    widget.undo()  # any edit brings it back too
    assert widget.binding.points in viewer.layers and len(widget.binding.points.data) == 2
    assert _layer_names(viewer).count("traces: tube") == 1


def test_cancel_stops_a_long_leg_for_good(make_napari_viewer, qtbot, monkeypatch):
    from napari_geodesia import _tracing_widget

    monkeypatch.setattr(_tracing_widget, "SYNC_VOXELS", 0)  # legs in a worker
    viewer = make_napari_viewer()
    img, centre = tube_image()
    widget = _started(viewer, qtbot, viewer.add_image(img, name="tube"))
    session, compute, calls = widget.session, widget.session.compute_leg, []

    def slow_leg(a, b, progress=None):  # a leg of 10 s, cancellable at each report as a march is
        calls.append(1)
        for k in range(1000):
            progress(k / 1000)
            __import__("time").sleep(0.01)
        return compute(a, b, progress)

    monkeypatch.setattr(session, "compute_leg", slow_leg)
    widget.binding.points.add(_centre_at(centre, 20))
    widget.binding.points.add(_centre_at(centre, 200))
    qtbot.waitUntil(lambda: widget.busy and bool(calls), timeout=TIMEOUT)
    widget.jobs.cancel_button.native.click()
    qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)
    qtbot.wait(400)  # the leg came back 50 ms after Cancel, and its path was drawn
    assert not widget.busy and len(calls) == 1
    assert len(widget.binding.shapes.data) == 0 and session.legs_computed == 0
    assert "cancelled" in widget.jobs.status.value
    monkeypatch.setattr(session, "compute_leg", compute)
    widget.start()  # Start traces it again
    qtbot.waitUntil(lambda: not widget.busy and len(widget.binding.shapes.data) == 1, timeout=TIMEOUT)


def test_a_multiscale_image_is_traced_at_full_resolution(make_napari_viewer, qtbot):
    viewer = make_napari_viewer()
    img, centre = tube_image()
    layer = viewer.add_image([img, img[::2, ::2].copy()], multiscale=True, name="pyramid", scale=(0.5, 0.25))
    widget = _started(viewer, qtbot, layer)
    assert widget.session.shape == img.shape and widget.session.metric.spacing == (0.5, 0.25)
    for x in (20, 220):  # x = 220 lies outside the second level (120 columns)
        _click(widget, qtbot, _centre_at(centre, x))
    assert "outside" not in widget.jobs.status.value and len(widget.session.waypoints()) == 2
    assert distance_to(centre, widget.paths()[0].points).mean() < 1.0
    assert widget.binding.shapes.metadata["geodesia"]["shape"] == list(img.shape)


def test_removing_an_image_while_its_metric_computes_cancels_it_and_its_layers(make_napari_viewer, qtbot):
    viewer = make_napari_viewer()
    layer = viewer.add_image(np.random.default_rng(0).random((96, 128, 128)).astype(np.float32), name="noise")
    widget = plugin_widget(viewer, "Trace vessels")
    widget._image.value = layer
    widget.fields.sigmas.value = "1, 2, 3, 4, 5, 6"  # vesselness: seconds
    widget._start.native.click()
    assert widget.busy and "waypoints: noise" in viewer.layers
    viewer.layers.remove(layer)
    qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)
    qtbot.wait(200)
    assert _layer_names(viewer) == [] and widget.binding is None and not widget._bindings
    assert "'noise' was removed: its job was cancelled" in widget.jobs.status.value
    assert not widget._metrics._items


def test_marker_and_line_sizes_follow_the_image_diagonal(make_napari_viewer, qtbot):
    from napari_geodesia._display import LINE_FRACTION, MARKER_FRACTION

    viewer = make_napari_viewer()
    big = viewer.add_image(np.zeros((2336, 3504), np.uint8), name="fundus", scale=(0.005, 0.005))
    small = viewer.add_image(np.zeros((48, 64, 64), np.float32), name="volume", scale=(1.5, 1.0, 1.0))
    widget = plugin_widget(viewer, "Trace vessels")
    for layer in (big, small):
        widget._image.value = layer
        widget.fields.metric.value = "intensity"
        widget.start()
        qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)
        world = float(np.linalg.norm(np.asarray(layer.data.shape) * layer.scale))  # the diagonal, world units
        points, shapes = widget.binding.points, widget.binding.shapes
        assert np.allclose(points.current_size * points.scale[-1], MARKER_FRACTION * world)
        assert shapes.current_edge_width * shapes.scale[-1] == pytest.approx(LINE_FRACTION * world)
    assert viewer.layers["waypoints: fundus"].current_size == pytest.approx(MARKER_FRACTION * np.hypot(2336, 3504))  # 50 pixels


def test_units_are_named_in_the_labels_and_the_status(make_napari_viewer, qtbot):
    viewer = make_napari_viewer()
    img, centre = tube_image()
    layer = viewer.add_image(img, name="tube", scale=(0.5, 0.25), units=("mm", "mm"))
    widget = _started(viewer, qtbot, layer)
    labels = widget.native.findChildren(__import__("qtpy.QtWidgets", fromlist=["QLabel"]).QLabel)
    texts = [x.text() for x in labels]
    assert "scales (millimeter)" in texts and "snap radius (grid cells)" in texts, texts
    for x in (20, 200):
        _click(widget, qtbot, _centre_at(centre, x))
    assert "millimeter long" in widget.jobs.status.value
    seg = plugin_widget(viewer, "Geodesic segmentation")
    seg._image.value = layer
    assert seg._max.label == "max geodesic distance (cost x millimeter)"


def test_keys_on_the_waypoints_layer(make_napari_viewer, qtbot):
    from qtpy.QtCore import Qt

    viewer = make_napari_viewer()
    img, centre = tube_image()
    widget = _started(viewer, qtbot, viewer.add_image(img, name="tube"))
    canvas = viewer.window._qt_viewer.canvas.native

    def key(k, mod=Qt.KeyboardModifier.NoModifier):
        qtbot.keyClick(canvas, k, mod)
        qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)

    for x in (20, 80, 140):
        _click(widget, qtbot, _centre_at(centre, x))
    key(Qt.Key.Key_Backspace)  # delete the last waypoint
    assert len(widget.session.waypoints()) == 2 and len(widget.binding.points.data) == 2
    key(Qt.Key.Key_Return)  # finish: the next click starts a new trace
    assert widget.session.current is None
    _click(widget, qtbot, _centre_at(centre, 170))
    assert len(widget.session.traces) == 2 and len(widget.session.waypoints()) == 1
    key(Qt.Key.Key_N)  # new trace
    assert len(widget.session.traces) == 3 and len(widget.session.waypoints()) == 0
    key(Qt.Key.Key_S, Qt.KeyboardModifier.ShiftModifier)  # snapping off, then back on
    assert widget._snap.value == 0 and widget.session.snap == 0
    key(Qt.Key.Key_S, Qt.KeyboardModifier.ShiftModifier)
    assert widget._snap.value == 2.0 and widget.session.snap == 2.0
    key(Qt.Key.Key_Z, Qt.KeyboardModifier.ControlModifier)  # undo the new trace
    assert len(widget.session.traces) == 2
    widget.binding.points.selected_data = {0}
    key(Qt.Key.Key_Backspace)  # with a selection: napari's own meaning, the selected points go
    assert len(widget.binding.points.data) == 2 and len(widget.session.waypoints(widget.session.traces[0])) == 1
    from napari_geodesia._tracing_widget import SHORTCUTS

    assert all(k.replace("Control", "Ctrl").replace("-", "+").lower() in widget.tooltip.lower() for k in SHORTCUTS)


def test_save_swc_and_file_save_write_the_same_nodes_and_the_reader_brings_them_back(make_napari_viewer, qtbot, tmp_path):
    from geodesia.io import read_swc

    viewer = make_napari_viewer()
    img, centre = tube_image()
    layer = viewer.add_image(img, name="tube", scale=(0.5, 0.25), translate=(10.0, -4.0))
    widget = _started(viewer, qtbot, layer)
    for x in (15, 110, 220):
        _click(widget, qtbot, _centre_at(centre, x))
    widget.new_trace()
    for x in (60, 150):
        _click(widget, qtbot, _centre_at(centre, x) + [6.0, 0.0])
    button, menu = tmp_path / "button.swc", tmp_path / "menu.swc"
    widget._file.value = button
    widget._save.native.click()
    shapes = widget.binding.shapes
    viewer.layers.selection.active = shapes
    viewer.layers.save(str(menu), selected=True, plugin="napari-geodesia")  # File > Save Selected Layers
    a, b = read_swc(button), read_swc(menu)
    assert len(a) == sum(len(d) for d in shapes.data) and np.array_equal(a, b)
    assert f"{len(a)} nodes" in widget.jobs.status.value
    opened = viewer.open(str(menu), plugin="napari-geodesia")
    traces, nodes = opened
    assert traces.name == "traces: menu" and type(traces).__name__ == "Shapes" and type(nodes).__name__ == "Points"
    world = [d * shapes.scale + shapes.translate for d in shapes.data]  # where the traces are drawn
    assert len(traces.data) == 2 and all(np.allclose(t, w, atol=1e-4) for t, w in zip(traces.data, world, strict=True))
    traces.selected_data = {1}
    traces.remove_selected()  # edit with napari's tools, save again: the edit is in the file
    viewer.layers.selection.active = traces
    viewer.layers.save(str(tmp_path / "edited.swc"), selected=True, plugin="napari-geodesia")
    assert len(read_swc(tmp_path / "edited.swc")) == len(shapes.data[0])


def test_layer_keys_see_through_proxies():
    from napari_geodesia._common import layer_key, same_layer

    class Proxy:  # what napari's PublicOnlyProxy exposes: the wrapped object
        def __init__(self, wrapped):
            self.__wrapped__ = wrapped

    layer = object()
    assert layer_key(Proxy(layer)) == layer_key(layer) == id(layer)
    assert same_layer(Proxy(layer), Proxy(layer)) and not same_layer(layer, object()) and not same_layer(None, None)
