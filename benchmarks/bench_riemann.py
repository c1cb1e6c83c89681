#!/usr/bin/env python
"""Riemannian fast marching timings (Selling stencils included) on Mirebeau's sizes.

    python benchmarks/bench_riemann.py [--repeat 5] [--edges extend|wall] [--baseline PYTHON] [--out FILE]

With --baseline (the interpreter of another geodesia build, e.g. main's), every case runs
alternately under both, one march per subprocess, and each column is a median: on a shared
machine only ratios measured in one run mean anything.

HFM has no CPU build on PyPI, so its published CPU figures (hardware not stated) are the
reference: Riemann2 1001^2, anisotropy 10: 1.76 s with stencils; Riemann3 101^3: 6.09 s.
Each case runs in a fresh subprocess. The time of a first march includes building the
stencils; a second march on the same metric reuses them. --edges picks the metric's edge
treatment (default "extend": ghost cells, which add points: 2 % at 1001^2, 23 % at 101^3
for this field; a baseline built before ghost cells existed ignores it).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
CASES = [("Riemann2", 1001, 2, 1.76), ("Riemann3", 101, 3, 6.09)]

WORKER = r"""
import json, resource, sys, time
import numpy as np
import geodesia
n, d, order, repeat = map(int, sys.argv[1:5])
edges = {"edges": sys.argv[5]} if "edges" in geodesia.RiemannianMetric.__init__.__code__.co_varnames else {}
g = np.indices((n,) * d, dtype=float) / (n - 1)
th = 2 * np.pi * g[0] + np.pi * g[1]
if d == 2:
    v = np.stack([np.cos(th), np.sin(th)], -1)
else:
    ph = np.pi * g[2] + 0.3
    v = np.stack([np.cos(th) * np.sin(ph), np.sin(th) * np.sin(ph), np.cos(ph)], -1)
H = 99.0 * v[..., :, None] * v[..., None, :] + np.eye(d)  # anisotropy 10, rotating
times, reuse = [], []
open("/proc/self/clear_refs", "w").write("5")
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
for _ in range(repeat):
    metric = geodesia.RiemannianMetric(H, spacing=1.0 / (n - 1), max_anisotropy=11, **edges)
    t = time.perf_counter()
    front = geodesia.march(metric, [[n // 2] * d], order=order)  # builds the stencils
    times.append(time.perf_counter() - t)
    t = time.perf_counter()
    geodesia.march(metric, [[n // 3] * d], order=order)  # reuses them
    reuse.append(time.perf_counter() - t)
extra = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
print(json.dumps({"time": sorted(times)[len(times) // 2], "reuse": sorted(reuse)[len(reuse) // 2],
                  "extra_mb": extra, "points": n**d, "stencil_bytes": metric.stencil_bytes,
                  "reached": float(np.isfinite(front.distance).mean())}))
"""


def _case(python: str, n: int, d: int, order: int, repeat: int, edges: str) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS="1")
    out = subprocess.run([python, "-c", WORKER, str(n), str(d), str(order), str(repeat), edges],
                         capture_output=True, text=True, env=env, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _median(runs: list[dict]) -> dict:
    r = dict(runs[0])
    for key in ("time", "reuse", "extra_mb"):
        r[key] = statistics.median(x[key] for x in runs)
    return r


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--baseline", help="python of a baseline geodesia build, timed alternately")
    ap.add_argument("--edges", choices=("extend", "wall"), default="extend", help="RiemannianMetric edges")
    ap.add_argument("--out", default=str(HERE / "RESULTS_riemann.md"))
    args = ap.parse_args()
    rows = []
    for name, n, d, hfm in CASES:
        for order in (1, 2):
            if args.baseline:
                runs, base = [], []
                for _ in range(args.repeat):
                    base.append(_case(args.baseline, n, d, order, 1, args.edges))
                    runs.append(_case(sys.executable, n, d, order, 1, args.edges))
                r, b = _median(runs), _median(base)
            else:
                r, b = _case(sys.executable, n, d, order, args.repeat, args.edges), None
            rows.append((name, n, d, order, r, b, hfm))
            extra = f", baseline {b['time']:.2f} s" if b else ""
            print(f"{name} {n}^{d} order {order}: {r['time']:.2f} s{extra}, {r['extra_mb']:.0f} MB extra")
    lines = [
        "# Riemannian fast marching (Selling stencils included in the time)",
        (
            f"- {dt.date.today()}, {os.cpu_count()} cores: the march on one thread, the stencils on all cores; median of {args.repeat}; "
            "field: anisotropy 10 along a rotating direction, point source at the centre; "
            f"edges={args.edges!r}."
        ),
        "- HFM: Mirebeau's published CPU figures (hardware not stated), not run here.",
        "- Peak RSS increase covers the whole loop: metric validation, outputs of two marches, stencils.",
    ]
    if args.baseline:
        lines.append(f"- Baseline: `{args.baseline}`, run alternately with this build (same machine, same load).")
    head = "| case | order | geodesia s | HFM s (published) | HFM / geodesia |"
    rule = "|---|---|---|---|---|"
    if args.baseline:
        head += " baseline s | baseline / geodesia |"
        rule += "---|---|"
    head += " geodesia s, stencils reused | stencil bytes per point | peak RSS increase MB | reached |"
    rule += "---|---|---|---|"
    lines += ["", head, rule]
    for name, n, d, order, r, b, hfm in rows:
        row = f"| {name} {n}^{d} | {order} | {r['time']:.2f} | {hfm} | {hfm / r['time']:.2f} |"
        if b:
            row += f" {b['time']:.2f} | {b['time'] / r['time']:.2f} |"
        row += f" {r['reuse']:.2f} | {r['stencil_bytes'] / r['points']:.0f} | {r['extra_mb']:.0f} | {r['reached']:.3f} |"
        lines.append(row)
    Path(args.out).write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
