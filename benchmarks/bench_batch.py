#!/usr/bin/env python
"""Throughput of ``geodesia batch`` on 20 volumes of 128^3 with 1 and 2 workers.

    python benchmarks/bench_batch.py [--files 20] [--size 128] [--metric vesselness] [--out benchmarks/RESULTS_batch.md]

Each volume is a synthetic vessel tree (NIfTI, spacing 1.2 x 1 x 1) with a points file on
its trunk; the task is ``trace`` (metric + march + backtrack + SWC). The command runs as a
subprocess, cluster start-up included, so the times are what a user waits.
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--files", type=int, default=20)
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--metric", default="vesselness")
    ap.add_argument("--out", default=str(HERE / "RESULTS_batch.md"))
    args = ap.parse_args(argv)
    from geodesia.data import synthetic_vessel_tree
    from geodesia.io import Image, write_image

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        src, pts = Path(tmp) / "in", Path(tmp) / "pts"
        src.mkdir()
        pts.mkdir()
        for k in range(args.files):
            tree = synthetic_vessel_tree((args.size,) * 3, (1.2, 1.0, 1.0), seed=k)
            write_image(src / f"v{k:02d}.nii.gz", Image(tree.image, (1.2, 1.0, 1.0)))
            c = tree.centerlines[0]
            (pts / f"v{k:02d}.csv").write_text("z,y,x\n" + "\n".join(",".join(f"{v:.3f}" for v in c[i]) for i in (2, -3)))
        for workers in (1, 2):
            out = Path(tmp) / f"out{workers}"
            cmd = [sys.executable, "-m", "geodesia.cli", "-q", "batch", str(src / "*.nii.gz"), "--task", "trace",
                   "--points-from", str(pts), "-o", str(out), "--workers", str(workers), "--metric", args.metric,
                   "--sigmas", "1.5,3"]
            t0 = time.perf_counter()
            r = subprocess.run(cmd, capture_output=True, text=True, check=False)
            wall = time.perf_counter() - t0
            done = len(list(out.glob("*.swc")))
            rows.append((workers, wall, done, r.returncode))
            print(f"{workers} worker(s): {wall:.1f} s, {done} traces, exit {r.returncode}", flush=True)
    base = rows[0][1]
    lines = [
        f"# Batch throughput: {args.files} volumes of {args.size}^3, task trace ({args.metric} cost, 2 scales)",
        "",
        f"Run {dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M} UTC on {platform.node()} ({os.cpu_count()} cores), "
        f"`python benchmarks/bench_batch.py --files {args.files} --size {args.size} --metric {args.metric}`; "
        "wall time of the whole command, LocalCluster start-up included.",
        "",
        "| workers | wall time (s) | files / minute | speed-up | traces written |",
        "|---|---|---|---|---|",
    ]
    for workers, wall, done, _ in rows:
        lines.append(f"| {workers} | {wall:.1f} | {60 * done / wall:.1f} | {base / wall:.2f} | {done}/{args.files} |")
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0 if all(r[3] == 0 for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
