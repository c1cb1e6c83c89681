#!/usr/bin/env python
"""Riemannian fast marching timings (Selling stencils included) on Mirebeau's sizes.

    python benchmarks/bench_riemann.py [--repeat 3] [--out benchmarks/RESULTS_riemann.md]

HFM has no CPU build on PyPI, so its published CPU figures (hardware not stated) are the
reference: Riemann2 1001^2, anisotropy 10: 1.76 s with stencils; Riemann3 101^3: 6.09 s.
Each case runs in a fresh subprocess. The time of a first march includes building the
stencils; a second march on the same metric reuses them.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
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
    metric = geodesia.RiemannianMetric(H, spacing=1.0 / (n - 1), max_anisotropy=11)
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=str(HERE / "RESULTS_riemann.md"))
    args = ap.parse_args()
    env = dict(os.environ, OMP_NUM_THREADS="1")
    rows = []
    for name, n, d, hfm in CASES:
        for order in (1, 2):
            out = subprocess.run([sys.executable, "-c", WORKER, str(n), str(d), str(order), str(args.repeat)],
                                 capture_output=True, text=True, env=env, check=True)
            r = json.loads(out.stdout.strip().splitlines()[-1])
            rows.append((name, n, d, order, r, hfm))
            print(f"{name} {n}^{d} order {order}: {r['time']:.2f} s, {r['extra_mb']:.0f} MB extra")
    lines = [
        "# Riemannian fast marching (Selling stencils included in the time)",
        f"- {dt.date.today()}, {os.cpu_count()} cores, one thread, median of {args.repeat}; "
        "field: anisotropy 10 along a rotating direction, point source at the centre.",
        "- HFM: Mirebeau's published CPU figures (hardware not stated), not run here.",
        "- Peak RSS increase covers the whole loop: metric validation, outputs of two marches, stencils.",
        "",
        "| case | order | geodesia s | HFM s (published) | HFM / geodesia | geodesia s, stencils reused | stencil bytes per point | peak RSS increase MB | reached |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, n, d, order, r, hfm in rows:
        lines.append(f"| {name} {n}^{d} | {order} | {r['time']:.2f} | {hfm} | {hfm / r['time']:.2f} | {r['reuse']:.2f} | "
                     f"{r['stencil_bytes'] / r['points']:.0f} | {r['extra_mb']:.0f} | {r['reached']:.3f} |")
    Path(args.out).write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
