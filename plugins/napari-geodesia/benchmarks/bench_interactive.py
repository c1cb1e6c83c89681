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

For each click: the wall time from ``Points.add`` (what napari's add mode calls on a mouse
release) until the leg worker has finished, the traces layer holds the new path and Qt has
painted the window; the same with the viewer not shown (no painting: what the plugin
costs); and the same leg traced by the session model alone (no Qt):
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


def run_case(name: str, image: np.ndarray, spacing: tuple[float, ...], sigmas: str, clicks: np.ndarray, ndisplay: int, metric, *, show: bool) -> dict:
    """Click through ``clicks`` in a viewer (shown or not) and time each click."""
    import napari
    from qtpy.QtWidgets import QApplication

    from napari_geodesia import MetricCache
    from napari_geodesia._tracing_widget import TracingWidget

    viewer = napari.Viewer(show=show)
    viewer.window.resize(1400, 900)  # room for the canvas beside the dock widget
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
    widget._metrics.put(MetricCache.key(id(layer), spec, spacing, (0.0,) * image.ndim), metric)
    widget.start()
    viewer.dims.ndisplay = ndisplay

    draws = [0]
    viewer.window._qt_viewer.canvas._scene_canvas.events.draw.connect(lambda _e: draws.__setitem__(0, draws[0] + 1))
    native = viewer.window._qt_viewer.canvas.native
    forced = [0]

    def settle(expect_draw: bool = True) -> float:
        """Wait for the worker, then for the canvas to draw the new path (forcing a
        synchronous repaint if Qt has not drawn within 0.2 s); returns that last step's time."""
        while widget.busy:
            app.processEvents()
            time.sleep(0.0005)
        t = time.perf_counter()
        if show and expect_draw:
            before = draws[0]
            while draws[0] == before and time.perf_counter() - t < 0.2:
                app.processEvents()
            if draws[0] == before:
                forced[0] += 1
                native.repaint()
                app.processEvents()
            if draws[0] == before:
                raise RuntimeError(f"the canvas did not draw (draws {draws[0]}, visible {native.isVisible()}, ndisplay {viewer.dims.ndisplay})")
        else:
            app.processEvents()
        return time.perf_counter() - t

    settle(expect_draw=False)
    latencies, widget_latencies, paints = [], [], []
    for k, p in enumerate(clicks):
        t0 = time.perf_counter()
        widget.binding.points.add(p)
        paint = settle()
        if k:
            latencies.append(time.perf_counter() - t0)
            widget_latencies.append(widget.last_latency)
            paints.append(paint)
    n_vertices = len(widget.paths()[0].points)
    viewer.close()
    return {"latency": latencies, "widget": widget_latencies, "paint": paints, "vertices": n_vertices, "forced": forced[0], "draws": draws[0]}


def legs_alone(metric, clicks: np.ndarray) -> tuple[list[float], list[float]]:
    """The same legs traced by the session model alone (no Qt), fresh cache."""
    from napari_geodesia import TracingSession

    session = TracingSession(metric, snap=0.0, roi="auto")
    times, lengths = [], []
    for a, b in itertools.pairwise(clicks):
        t0 = time.perf_counter()
        leg = session.compute_leg(a, b)
        times.append(time.perf_counter() - t0)
        lengths.append(float(np.linalg.norm(np.diff(leg.points, axis=0), axis=1).sum()))
    return times, lengths


def measure(name: str, image: np.ndarray, spacing: tuple[float, ...], sigmas: str, clicks: np.ndarray, ndisplay: int) -> dict:
    from napari_geodesia import MetricSpec

    t0 = time.perf_counter()
    metric = MetricSpec("vesselness", sigmas).compute(image, spacing)
    t_metric = time.perf_counter() - t0
    hidden = run_case(name, image, spacing, sigmas, clicks, ndisplay, metric, show=False)
    shown = run_case(name, image, spacing, sigmas, clicks, ndisplay, metric, show=True)
    leg, lengths = legs_alone(metric, clicks)
    return {"name": name, "metric_s": t_metric, "hidden": hidden, "shown": shown, "leg": leg, "lengths": lengths}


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
    results.append(measure(f"2D {args.size2d}^2", img, (1.0, 1.0), "2, 3, 4", clicks_along(centre, 100.0, args.legs + 1), 2))
    print(results[-1]["name"], fmt(results[-1]["shown"]["latency"]), results[-1]["shown"]["forced"], results[-1]["shown"]["draws"], flush=True)
    t0 = time.perf_counter()
    n = args.size3d
    tree = synthetic_vessel_tree((n,) * 3, (1.0, 1.0, 1.0), n_branches=6, radius=(2.0, 5.0), seed=0)
    t_tree = time.perf_counter() - t0
    trunk = tree.centerlines[0]
    legs3 = min(args.legs, int((np.linalg.norm(np.diff(trunk, axis=0), axis=1).sum() * 0.9) // 100))
    results.append(measure(f"3D {n}^3", tree.image, tree.spacing, "1.5, 2.5, 4", clicks_along(trunk, 100.0, legs3 + 1), 3))
    print(results[-1]["name"], fmt(results[-1]["shown"]["latency"]), results[-1]["shown"]["forced"], results[-1]["shown"]["draws"], flush=True)

    lines = [
        "# Tracing widget interactivity",
        "",
        (
            f"Run {dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M} UTC on {platform.node()} ({os.cpu_count()} cores, shared), "
            "napari under Xvfb (Mesa software OpenGL), "
            f"`xvfb-run -a python plugins/napari-geodesia/benchmarks/bench_interactive.py --size2d {args.size2d} --size3d {args.size3d} --legs {args.legs}`."
        ),
        "",
        ("Times in milliseconds, median / max over the clicks; each click adds a new leg of about 100 voxels of "
        "arc length along the vessel (no cache hit)."),
        "",
        ("- *click to path on screen*: from `Points.add` (what a click in add mode calls) until the leg worker "
        "has finished, the traces layer is redrawn and Qt has painted the window (viewer shown, 3D cases in "
        "`ndisplay = 3`)."),
        ("- *final paint*: the last of those steps alone. Here OpenGL is Mesa's software rasteriser (llvmpipe) "
        "under Xvfb on 2 shared cores, so a frame of a 256^3 volume costs about as much as everything else; "
        "a GPU draws it in milliseconds."),
        ("- *no rendering*: the same clicks with the viewer not shown (worker, layer updates, no painting): "
        "what the plugin itself costs."),
        ('- *leg alone*: the session model without Qt (`minimal_path(metric, [a, b], roi="auto")`: the march '
        "stops at the target and is cropped to a box around the two points)."),
        "- the metric (vesselness, computed once and cached by the widget) is not in these times.",
        "",
        "| case | click to path on screen | final paint | no rendering | leg alone | leg length (voxels) | metric (s, once) | target |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r, target in zip(results, ("100 ms", "1 s"), strict=True):
        lines.append(
            f"| {r['name']} ({len(r['leg'])} clicks) | {fmt(r['shown']['latency'])} | {fmt(r['shown']['paint'])} | "
            f"{fmt(r['hidden']['latency'])} | {fmt(r['leg'])} | "
            f"{statistics.median(r['lengths']):.0f} | {r['metric_s']:.1f} | under {target} |"
        )
    lines += ["", f"3D volume generation (not timed above): {t_tree:.1f} s.", ""]
    args.out.write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
