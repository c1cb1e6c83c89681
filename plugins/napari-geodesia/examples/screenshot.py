#!/usr/bin/env python
"""Screenshots of the tracing widget at work, for the README.

    xvfb-run -a python plugins/napari-geodesia/examples/screenshot.py [--out docs]

Opens the bundled 2D vessel image in napari with the *Trace vessels* widget, computes the
vesselness metric, clicks a few waypoints along three vessels (through the waypoints
Points layer, as a mouse click in add mode does) and saves the window as
``napari_trace.png``. Then the same on the bundled 3D vessel tree (1.5 x 1 x 1 mm voxels):
the trunk clicked in 3D view (each waypoint the brightest voxel along the viewing ray),
two branches from their true centreline points, seen from an oblique camera:
``napari_trace3d.png``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

# clicks (index coordinates) along three vessels of sample_data/vessels2d.png; the
# widget's snapping moves each to the best-response pixel nearby
CLICKS_2D = [
    [(6, 89), (95, 96), (188, 104)],
    [(46, 4), (62, 125), (80, 250)],
    [(40, 10), (98, 75), (128, 150), (156, 232)],
]


def wait(widget, app, timeout: float = 300.0) -> None:
    """Process Qt events until the widget's workers are done."""
    t0 = time.perf_counter()
    while widget.busy:
        app.processEvents()
        time.sleep(0.01)
        if time.perf_counter() - t0 > timeout:
            raise TimeoutError("the widget is still busy")
    for _ in range(20):
        app.processEvents()


def trace_2d(out: Path) -> Path:
    import napari
    from qtpy.QtWidgets import QApplication

    from geodesia.data import load_sample
    from napari_geodesia._tracing_widget import TracingWidget

    viewer = napari.Viewer(show=True, title="napari-geodesia: click-to-trace")
    app = QApplication.instance()
    viewer.window.resize(1400, 900)
    image = viewer.add_image(load_sample("vessels2d"), name="vessels", colormap="gray")
    widget = TracingWidget(viewer)
    viewer.window.add_dock_widget(widget, name="Trace vessels", area="right")
    widget._image.value = image
    widget.fields.metric.value = "vesselness"
    widget.fields.sigmas.value = "1, 2, 3"
    widget._snap.value = 3.0
    widget.start()
    wait(widget, app)
    for k, trace in enumerate(CLICKS_2D):
        if k:
            widget.new_trace()
        for p in trace:
            widget.binding.points.add(np.asarray(p, dtype=float))
            wait(widget, app)
    viewer.layers.selection.active = widget.binding.points
    viewer.reset_view()
    wait(widget, app)
    path = out / "napari_trace.png"
    viewer.screenshot(str(path), canvas_only=False, flash=False)
    print(f"wrote {path}: {len(widget.paths())} traces, last click to path {1000 * widget.last_latency:.0f} ms")
    viewer.close()
    return path


def trace_3d(out: Path) -> Path:
    import napari
    from qtpy.QtWidgets import QApplication

    from geodesia.data import load_vessel_tree
    from napari_geodesia._tracing_widget import TracingWidget

    tree = load_vessel_tree()
    viewer = napari.Viewer(show=True, title="napari-geodesia: 3D tracing")
    app = QApplication.instance()
    viewer.window.resize(1400, 900)
    image = viewer.add_image(tree.image, name="vessel tree", scale=tree.spacing, colormap="gray", rendering="mip", opacity=0.7)
    widget = TracingWidget(viewer)
    viewer.window.add_dock_widget(widget, name="Trace vessels", area="right")
    widget._image.value = image
    widget.fields.metric.value = "vesselness"
    widget.fields.sigmas.value = "1.5, 2.5, 3.5"
    widget.start()
    wait(widget, app)
    viewer.dims.ndisplay = 3
    camera = getattr(getattr(viewer, "scene", None), "camera", None) or viewer.camera
    camera.set_view_direction((1.0, 0.0, 0.0), up_direction=(0.0, -1.0, 0.0))
    # the trunk is clicked as a user would in 3D: rays along the first axis, each waypoint
    # the brightest voxel on its ray; the branches at their true centreline points
    for k, line in enumerate(tree.centerlines[i] for i in (0, 1, 4)):
        if k:
            widget.new_trace()
            widget._ray.value = False
        for f in (0.1, 0.5, 0.9):
            c = line[int(f * (len(line) - 1))]
            widget.binding.points.add(np.array([0.0, c[1], c[2]]) if k == 0 else c)
            wait(widget, app)
    viewer.reset_view()
    camera.angles = (20.0, -40.0, 110.0)
    camera.zoom *= 1.2
    wait(widget, app)
    path = out / "napari_trace3d.png"
    viewer.screenshot(str(path), canvas_only=False, flash=False)
    print(f"wrote {path}: {len(widget.paths())} traces")
    viewer.close()
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[3] / "docs")
    parser.add_argument("--only", choices=["2d", "3d"], default=None)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    if args.only in (None, "2d"):
        trace_2d(args.out)
    if args.only in (None, "3d"):
        trace_3d(args.out)


if __name__ == "__main__":
    main()
