#!/usr/bin/env python
"""Interactivity of the tracing widget: time from a click to the path on screen.

    xvfb-run -a python plugins/napari-geodesia/benchmarks/bench_interactive.py \
        [--size2d 1024] [--size3d 256] [--legs 5] [--out plugins/napari-geodesia/benchmarks/RESULTS_interactive.md]

Cases (the metric is computed once beforehand and timed separately, as the widget caches it):

* 2D: a 1024^2 image with a bright sinuous vessel of known centreline (Gaussian profile,
  noise), vesselness metric; clicks every ~100 pixels of arc length along the vessel.
* 3D: the 256^3 synthetic vessel tree of ``benchmarks/bench_trace3d.py`` (6 branches,
  radii 2-5 voxels), vesselness metric; clicks every ~100 voxels along the trunk, viewed in
  3D (``ndisplay = 3``; the clicks are the centreline points themselves, ray picking off,
  so that every leg is ~100 voxels).

For each click: *latency* is the wall time from ``Points.add`` (what napari's add mode
calls on a mouse release) until the leg worker has finished, the traces layer holds the new
path and the canvas has been repainted (``QWidget.repaint`` on the vispy canvas, processing
the pending Qt events). *leg* is the same leg traced by the session model alone (no Qt):
``geodesia.minimal_path(metric, [a, b], roi="auto")`` through the leg cache. Medians and
maxima over the clicks; each leg is new (no cache hit).
"""

from __future__ import annotations

import argparse
import datetime as dt
import itertools
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def tube_2d(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """An n x n image with a bright sinuous vessel, and its centreline (index coords)."""
    from scipy.ndimage import distance_transform_edt

    rng = np.random.default_rng(seed)
    x = np.linspace(0.05 * n, 0.95 * n, 8 * n)
    y = n / 2 + 0.25 * n * np.sin(2 * np.pi * x / n * 1.5)
    centre = np.column_stack([y, x])
    line = np.ones((n, n), bool)
    line[np.clip(np.rint(y).astype(int), 0, n - 1), np.clip(np.rint(x).astype(int), 0, n - 1)] = False
    d = distance_transform_edt(line)
    img = 0.2 + 0.7 * np.exp(-(d**2) / (2 * 3.0**2)) + rng.normal(0, 0.05, (n, n))
    return img.astype(np.float32), centre


def clicks_along(curve: np.ndarray, spacing: float, count: int, start: float = 0.05) -> np.ndarray:
    """``count`` points of a polyline, ``spacing`` apart in arc length."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))])
    want = start * s[-1] + spacing * np.arange(count)
    if want[-1] > s[-1]:
        raise ValueError(f"the curve ({s[-1]:.0f} long) is too short for {count} clicks {spacing} apart")
    return np.stack([np.interp(want, s, curve[:, k]) for k in range(curve.shape[1])], axis=1)


def run_case(name: str, image: np.ndarray, spacing: tuple[float, ...], sigmas: str, clicks: np.ndarray, ndisplay: int) -> dict:
    import napari
    from qtpy.QtWidgets import QApplication

    from napari_geodesia import MetricCache, TracingSession
    from napari_geodesia._tracing_widget import TracingWidget

    viewer = napari.Viewer(show=True)
    app = QApplication.instance()
    layer = viewer.add_image(image, scale=spacing, name=name)
    widget = TracingWidget(viewer)
    viewer.window.add_dock_widget(widget)
    widget._image.value = layer
    widget.fields.metric.value = "vesselness"
    widget.fields.sigmas.value = sigmas
    widget._snap.value = 0.0
    widget._ray.value = False
    spec = widget.fields.spec()
    t0 = time.perf_counter()
    metric = spec.compute(image, spacing)
    t_metric = time.perf_counter() - t0
    widget._metrics.put(MetricCache.key(id(layer), spec, spacing, (0.0,) * image.ndim), metric)
    widget.start()
    viewer.dims.ndisplay = ndisplay
    canvas = viewer.window._qt_viewer.canvas.native

    def settle() -> float:
        """Wait for the worker and the redraw; returns the time spent in the last repaint."""
        while widget.busy:
            app.processEvents()
            time.sleep(0.0005)
        app.processEvents()
        t = time.perf_counter()
        canvas.repaint()
        app.processEvents()
        return time.perf_counter() - t

    settle()
    latencies, widget_latencies, paints = [], [], []
    for k, p in enumerate(clicks):
        t0 = time.perf_counter()
        widget.binding.points.add(p)
        paint = settle()
        if k:
            latencies.append(time.perf_counter() - t0)
            widget_latencies.append(widget.last_latency)
            paints.append(paint)
    path = widget.paths()[0]
    # the model alone, the same legs, fresh cache
    session = TracingSession(metric, snap=0.0, roi="auto")
    legs, lengths = [], []
    for a, b in itertools.pairwise(clicks):
        t0 = time.perf_counter()
        leg = session.compute_leg(a, b)
        legs.append(time.perf_counter() - t0)
        lengths.append(float(np.linalg.norm(np.diff(leg.points, axis=0), axis=1).sum()))
    viewer.close()
    return {
        "name": name,
        "shape": image.shape,
        "metric_s": t_metric,
        "latency": latencies,
        "widget": widget_latencies,
        "paint": paints,
        "leg": legs,
        "lengths": lengths,
        "vertices": len(path.points),
    }


def fmt(xs: list[float]) -> str:
    return f"{1000 * statistics.median(xs):.0f} / {1000 * max(xs):.0f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--size2d", type=int, default=1024)
    ap.add_argument("--size3d", type=int, default=256)
    ap.add_argument("--legs", type=int, default=5)
    ap.add_argument("--out", type=Path, default=HERE / "RESULTS_interactive.md")
    args = ap.parse_args()

    from geodesia.data import synthetic_vessel_tree

    results = []
    img, centre = tube_2d(args.size2d)
    results.append(run_case(f"2D {args.size2d}^2", img, (1.0, 1.0), "2, 3, 4", clicks_along(centre, 100.0, args.legs + 1), 2))
    print(results[-1]["name"], fmt(results[-1]["latency"]), flush=True)
    t0 = time.perf_counter()
    n = args.size3d
    tree = synthetic_vessel_tree((n,) * 3, (1.0, 1.0, 1.0), n_branches=6, radius=(2.0, 5.0), seed=0)
    t_tree = time.perf_counter() - t0
    trunk = tree.centerlines[0]
    legs3 = min(args.legs, int((np.linalg.norm(np.diff(trunk, axis=0), axis=1).sum() * 0.9) // 100))
    results.append(run_case(f"3D {n}^3", tree.image, tree.spacing, "1.5, 2.5, 4", clicks_along(trunk, 100.0, legs3 + 1), 3))
    print(results[-1]["name"], fmt(results[-1]["latency"]), flush=True)

    lines = [
        "# Tracing widget interactivity",
        "",
        (
            f"Run {dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M} UTC on {platform.node()} ({os.cpu_count()} cores, shared), "
            "napari under Xvfb (Mesa software OpenGL), "
            f"`xvfb-run -a python plugins/napari-geodesia/benchmarks/bench_interactive.py --size2d {args.size2d} --size3d {args.size3d} --legs {args.legs}`."
        ),
        "",
        (
            "Times in milliseconds, median / max over the clicks (each a new leg of ~100 voxels of arc length "
        "along the vessel). *Click to path on screen*: from `Points.add` (a click in add mode) to the leg "
        "traced in the worker, the traces layer redrawn and the canvas repainted. *Widget*: click to traces "
        "layer updated (the widget's `last_latency`). *Leg alone*: the session model without Qt "
        '(`minimal_path(metric, [a, b], roi="auto")`, march stopped at the target, cropped to the box). '
        "The metric (vesselness, computed once and cached by the widget) is not in these times."
        ),
        "",
        "| case | click to path on screen | widget | final repaint | leg alone | leg length (voxels) | metric (s, once) | target |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r, target in zip(results, ("100 ms", "1 s"), strict=True):
        lines.append(
            f"| {r['name']} ({len(r['latency'])} clicks) | {fmt(r['latency'])} | {fmt(r['widget'])} | {fmt(r['paint'])} | {fmt(r['leg'])} | "
            f"{statistics.median(r['lengths']):.0f} | {r['metric_s']:.1f} | under {target} |"
        )
    lines += ["", f"3D volume generation (not timed above): {t_tree:.1f} s.", ""]
    args.out.write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
