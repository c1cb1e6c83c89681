"""The segmentation widget and the plugin's contributions in a headless napari viewer."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia as geo
from conftest import skip_or_fail

pytestmark = pytest.mark.viewer

TIMEOUT = 60_000


def test_points_seeds_give_distance_and_voronoi_layers_with_the_image_scale(make_napari_viewer, qtbot):
    from napari_geodesia._segmentation_widget import SegmentationWidget

    viewer = make_napari_viewer()
    img = np.ones((40, 60), np.float32)
    layer = viewer.add_image(img, scale=(2.0, 1.0), translate=(5.0, 0.0), name="flat")
    # seeds given in world coordinates through a Points layer with its own (identity) scale
    seeds = viewer.add_points(np.array([[5.0 + 2 * 20, 10.0], [5.0 + 2 * 20, 50.0]]), name="seeds")
    w = SegmentationWidget(viewer)
    w._image.value, w._seeds.value = layer, seeds
    w.run()
    qtbot.waitUntil(lambda: not w.busy, timeout=TIMEOUT)
    dist = viewer.layers["geodesic distance: flat"]
    labels = viewer.layers["geodesic regions: flat"]
    assert tuple(dist.scale) == (2.0, 1.0) and tuple(labels.translate) == (5.0, 0.0)
    assert labels.data[20, 5] == 1 and labels.data[20, 55] == 2
    d = dist.data  # a uniform cost: distances in physical units, spacing (2, 1)
    assert d[20, 10] == pytest.approx(0.0, abs=1e-9)
    assert d[25, 10] == pytest.approx(d[20, 20], rel=1e-6)  # 5 rows = 10 columns = 10 units
    w._max.value = float(d[25, 10]) * 0.6  # threshold: re-run updates the same layers
    w.run()
    qtbot.waitUntil(lambda: not w.busy, timeout=TIMEOUT)
    assert labels.data[0, 30] == 0 and np.isnan(viewer.layers["geodesic distance: flat"].data[0, 30])
    assert len([x for x in viewer.layers if x.name.startswith("geodesic")]) == 2


def test_labels_seeds_keep_their_values(make_napari_viewer, qtbot):
    from napari_geodesia._segmentation_widget import SegmentationWidget

    viewer = make_napari_viewer()
    layer = viewer.add_image(np.ones((30, 30), np.float32), scale=(0.5, 0.5))
    seeds = np.zeros((30, 30), np.int32)
    seeds[3:6, 3:6] = 5
    seeds[24:27, 24:27] = 9
    lab = viewer.add_labels(seeds, scale=(0.5, 0.5), name="scribbles")
    w = SegmentationWidget(viewer)
    w._image.value, w._seeds.value = layer, lab
    w.run()
    qtbot.waitUntil(lambda: not w.busy, timeout=TIMEOUT)
    out = w.result.labels
    assert out[0, 0] == 5 and out[29, 29] == 9
    bad = viewer.add_labels(np.zeros((10, 10), np.int32), name="wrong grid")
    w._seeds.value = bad
    w.run()
    assert "must have the shape" in w.jobs.status.value


def test_plugin_contributions_load_in_napari(make_napari_viewer, tmp_path):
    pytest.importorskip("npe2")
    from npe2 import PluginManager

    if PluginManager.instance().get_manifest("napari-geodesia") is None:  # pragma: no cover
        skip_or_fail("napari-geodesia is not installed (its manifest is not registered)")
    viewer = make_napari_viewer()
    layers = viewer.open_sample("napari-geodesia", "vessel_tree_3d")
    assert tuple(layers[0].scale) == (1.5, 1.0, 1.0)
    _dock, widget = viewer.window.add_plugin_dock_widget("napari-geodesia", "Trace vessels")
    assert type(widget).__name__ == "TracingWidget"
    f = tmp_path / "vol.nrrd"
    geo.io.write_image(f, np.zeros((4, 5, 6), np.float32), spacing=(3.0, 2.0, 1.0))
    [opened] = viewer.open(str(f), plugin="napari-geodesia")
    assert tuple(opened.scale) == (3.0, 2.0, 1.0)
