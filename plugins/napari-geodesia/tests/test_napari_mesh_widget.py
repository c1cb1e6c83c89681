"""The Mesh image widget in a real (headless) napari viewer, opened as the Plugins menu
opens it: the mesh and the approximation come back over the image, in its geometry."""

from __future__ import annotations

import numpy as np
import pytest
from napari.layers import Image, Surface

from conftest import plugin_widget
from geodesia.meshing import cartoon_image

pytestmark = pytest.mark.viewer

TIMEOUT = 60_000  # ms


def test_meshing_an_image_layer_shows_the_mesh_and_its_approximation(make_napari_viewer, qtbot):
    viewer = make_napari_viewer()
    img = cartoon_image(96, seed=1)
    layer = viewer.add_image(img, name="cartoon", scale=(0.5, 0.5), translate=(3.0, -2.0))
    widget = plugin_widget(viewer, "Mesh image")
    widget._layer.value = layer
    widget._vertices.value = 400
    widget.run()
    qtbot.waitUntil(lambda: not widget.busy and widget.result is not None, timeout=TIMEOUT)
    m = widget.result
    assert m.n_vertices == 400 and m.raster.covered
    mesh, approx = viewer.layers["mesh: cartoon"], viewer.layers["approximation: cartoon"]
    assert isinstance(mesh, Surface) and isinstance(approx, Image)
    assert mesh.data[0].shape == (400, 2) and len(mesh.data[1]) == m.n_faces
    assert tuple(mesh.scale) == tuple(layer.scale) == tuple(approx.scale)
    assert tuple(approx.translate) == tuple(layer.translate)
    np.testing.assert_allclose(approx.data, m.render(), rtol=1e-6)
    assert m.psnr(img, peak=float(np.ptp(img))) > 20
    assert "400 vertices" in widget.jobs.status.value and "PSNR" in widget.jobs.status.value
    # a second run updates the same two layers
    widget._vertices.value = 200
    widget.run()
    qtbot.waitUntil(lambda: not widget.busy and widget.result.n_vertices == 200, timeout=TIMEOUT)
    assert len([x for x in viewer.layers if x.name.startswith(("mesh:", "approximation:"))]) == 2
    assert viewer.layers["mesh: cartoon"].data[0].shape == (200, 2)


def test_too_many_vertices_and_no_layer_are_reported(make_napari_viewer, qtbot):
    viewer = make_napari_viewer()
    widget = plugin_widget(viewer, "Mesh image")
    widget.run()
    assert "choose a 2-D image" in widget.jobs.status.value
    layer = viewer.add_image(np.random.default_rng(0).random((8, 8)), name="tiny")
    widget._layer.value = layer
    widget._vertices.value = 100
    widget.run()
    assert "more than the image's 64 pixels" in widget.jobs.status.value


def test_optimise_rounds_relocate_and_cancel_stops_them(make_napari_viewer, qtbot, monkeypatch):
    import threading

    from geodesia.meshing import relocate

    viewer = make_napari_viewer()
    img = cartoon_image(64, seed=2)
    layer = viewer.add_image(img, name="cartoon")
    widget = plugin_widget(viewer, "Mesh image")
    widget._layer.value, widget._vertices.value = layer, 120
    widget.run()
    qtbot.waitUntil(lambda: not widget.busy and widget.result is not None, timeout=TIMEOUT)
    first = widget.result
    widget._optimize.value = 6
    widget.run()
    qtbot.waitUntil(lambda: not widget.busy and widget.result is not first, timeout=TIMEOUT)
    plain = first.psnr(img)
    assert widget.result.psnr(img) > plain + 4.0  # measured +6.0 dB (64^2 cartoon, 120 vertices, 6 rounds)

    started, release = threading.Event(), threading.Event()
    real = relocate.move_gains

    def slow(*args, **kwargs):  # each round waits: the job is cancelled between rounds
        started.set()
        release.wait(0.05)
        return real(*args, **kwargs)

    monkeypatch.setattr(relocate, "move_gains", slow)
    widget._optimize.value = 40
    before = widget.result
    try:
        widget.run()
        qtbot.waitUntil(started.is_set, timeout=TIMEOUT)
        widget.jobs.cancel()
        qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)
    finally:
        release.set()
    assert widget.jobs.status.value == "mesh: cancelled" and widget.result is before
