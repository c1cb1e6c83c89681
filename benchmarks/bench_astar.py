#!/usr/bin/env python
"""Point-to-point speed-ups of minimal_path: stopping at the target, cropping (roi) and the
goal-directed (A*) heuristic, with their effect on the path.

    python benchmarks/bench_astar.py [--out benchmarks/RESULTS_astar.md]

Cases: a constant cost on 1024^2 (the heuristic's best case), the vesselness cost of the
bundled 2D vessel image upsampled to 1024^2, and a 160^3 synthetic vessel tree. For each
variant: time of the trace (march + backtrack, median of 3), grid points accepted, and the
path's largest deviation from the exact one (whole-grid fast marching, no heuristic), in
grid cells, with the relative change of its geodesic length.
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

import geodesia
from geodesia.grid import leg_targets, march_toward
from geodesia.data import load_sample, synthetic_vessel_tree

HERE = Path(__file__).resolve().parent


def cases():
    yield "constant cost, 1024^2", geodesia.IsotropicMetric(np.ones((1024, 1024))), [[100.0, 100.0], [900.0, 700.0]]
    from scipy.ndimage import zoom

    img = zoom(load_sample("vessels2d"), 4, order=1)
    m = geodesia.metrics.vesselness(img, sigmas=(4, 8, 12), bright=True)
    yield "vessel image (vesselness cost), 1024^2", m, [[520.0, 40.0], [300.0, 980.0]]
    tree = synthetic_vessel_tree((160, 160, 160), (1.0, 1.0, 1.0), seed=3)
    m3 = geodesia.metrics.vesselness(tree.image, sigmas=(1.5, 3.0, 4.5), bright=True)
    c = tree.centerlines[0]
    yield "vessel tree (vesselness cost), 160^3", m3, [c[int(0.1 * len(c))], c[int(0.9 * len(c))]]


def accepted(metric, pts, heuristic, roi):
    """Grid points the leg's march accepts (one leg)."""
    a, b = (np.asarray(p, float) for p in pts)
    shape = np.asarray(metric.shape)
    around = leg_targets(a, shape)
    if heuristic > 0:
        return march_toward(metric, b, a, targets=around, order=2, weight=heuristic).accepted
    if roi is None:
        return geodesia.march(metric, [b], targets=around).accepted
    return None


def run(metric, pts, **kw):
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        p = geodesia.minimal_path(metric, pts, **kw)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), p


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(HERE / "RESULTS_astar.md"))
    args = ap.parse_args(argv)
    lines = [
        "# Point-to-point speed-ups: target stop, roi, A* heuristic",
        "",
        f"Run {dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M} UTC on {platform.node()} ({os.cpu_count()} cores), "
        "`python benchmarks/bench_astar.py`. Deviation: largest distance (grid cells) from the path's samples to "
        "the exact path (whole grid, no heuristic); length: relative change of the geodesic length.",
        "",
        "| case | variant | time (s) | time / exact | points accepted | deviation (cells) | length change |",
        "|---|---|---|---|---|---|---|",
    ]
    variants = [("exact (whole grid, stop at target)", {}), ("roi='auto'", {"roi": "auto"})] + [
        (f"heuristic={w}", {"heuristic": w}) for w in (0.5, 0.9, 1.0)
    ]
    for name, metric, pts in cases():
        base_t, base = run(metric, pts)
        tree = cKDTree(base.resample(0.1 * min(metric.spacing)).points)
        for label, kw in variants:
            t, p = (base_t, base) if not kw else run(metric, pts, **kw)
            dev = tree.query(p.points)[0].max()
            n = accepted(metric, pts, kw.get("heuristic", 0.0), kw.get("roi"))
            lines.append(
                f"| {name} | {label} | {t:.3f} | {t / base_t:.2f} | {'' if n is None else f'{n:,}'} | {dev:.2f} "
                f"| {p.geodesic_length / base.geodesic_length - 1:+.2e} |"
            )
            print(lines[-1], flush=True)
    Path(args.out).write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
