"""This tree against another source tree of geodesia: the same public calls, timed in the
same run, and their results compared bit for bit.

    python benchmarks/bench_baseline.py --baseline-src OLD/src [--runs 7] [--repeat 3]

For a refactoring that must change no number (issue 14's layout): each case runs in a
fresh interpreter per tree, the trees taking turns ``--runs`` times; a run times the call
``--repeat`` times after one warm-up and keeps its median. The table gives the median over
the runs, the ratio baseline / this tree (> 1: this tree is faster) and whether the
SHA-256 of every output array (distances, labels, states, path points) is the same in
both trees. ``OLD/src`` is e.g. ``git worktree add /tmp/old COMMIT`` with its ``_core``
built and copied into ``/tmp/old/src/geodesia``. Writes ``RESULTS_baseline.md`` beside this
script.

Only names that both trees export are used (``march``, ``minimal_path``,
``RiemannianMetric``, ``TriMesh.icosphere``), so the script runs against any tree since
the layout change and the one before it.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
from datetime import date
from pathlib import Path

HERE = Path(__file__).resolve().parent
SRC = HERE.parent / "src"

# Each case: (name, setup, call). ``call`` returns the arrays to hash; ``setup`` builds the
# inputs once (outside the clock).
CASES = [
    (
        "march 2D isotropic 1001^2, order 2",
        "rng = np.random.default_rng(0); cost = 1 + ndi.gaussian_filter(rng.random((1001, 1001)), 8) * 4",
        "f = geo.march(cost, [[500.3, 499.7]], order=2); out = [f.distance, f.state]",
    ),
    (
        "march 3D isotropic 128^3, order 2, labels",
        "rng = np.random.default_rng(1); cost = 1 + ndi.gaussian_filter(rng.random((128,) * 3), 4) * 4",
        "f = geo.march(cost, [[20, 30, 40], [100, 90, 70]], order=2, labels=True); out = [f.distance, f.labels, f.state]",
    ),
    (
        "march 2D Riemannian 501^2, order 2",
        "t = np.linspace(0, np.pi, 501)[:, None] + 0 * np.linspace(0, 1, 501)[None];"
        " e = np.stack([np.cos(t), np.sin(t)], -1);"
        " H = 10 * e[..., :, None] * e[..., None, :] + 0.5 * np.eye(2); m = geo.RiemannianMetric(H); m.precompute()",
        "f = geo.march(m, [[250, 250]], order=2); out = [f.distance, f.state]",
    ),
    (
        "march 3D Riemannian 64^3, order 2",
        "rng = np.random.default_rng(2); A = rng.normal(size=(64, 64, 64, 3, 3)) * 0.3;"
        " H = A @ A.swapaxes(-1, -2) + np.eye(3); m = geo.RiemannianMetric(H); m.precompute()",
        "f = geo.march(m, [[32, 32, 32]], order=2); out = [f.distance, f.state]",
    ),
    (
        "march iterative 2D 301^2",
        "rng = np.random.default_rng(3); cost = 1 + ndi.gaussian_filter(rng.random((301, 301)), 6) * 4",
        "f = geo.march(cost, [[150, 150]], order=2, method='iterative'); out = [f.distance]",
    ),
    (
        "march mesh icosphere(6), 41k vertices",
        "mesh = geo.TriMesh.icosphere(6)",
        "f = geo.march(mesh, [0]); out = [f.distance, f.state]",
    ),
    (
        "minimal_path 2D 1001^2",
        "rng = np.random.default_rng(4); cost = 1 + ndi.gaussian_filter(rng.random((1001, 1001)), 8) * 4",
        "p = geo.minimal_path(cost, [[20, 30], [980, 960]]); out = [p.points]",
    ),
]

CHILD = """
import hashlib, json, statistics, sys, time
import numpy as np, scipy.ndimage as ndi
import geodesia as geo
setup, call, repeat, src = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
if not geo.__file__.startswith(src):  # e.g. an editable install's import hook wins over PYTHONPATH
    sys.exit(f"geodesia came from {geo.__file__}, not from {src}: uninstall the installed geodesia first")
ns = {"np": np, "ndi": ndi, "geo": geo}
exec(setup, ns)
times = []
for _ in range(repeat + 1):
    t0 = time.perf_counter(); exec(call, ns); times.append(time.perf_counter() - t0)
h = hashlib.sha256()
for a in ns["out"]:
    h.update(np.ascontiguousarray(a).tobytes())
print(json.dumps({"s": statistics.median(times[1:]), "sha": h.hexdigest()}))
"""


def _run(src: Path, setup: str, call: str, repeat: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(src), "PYTHONHASHSEED": "0"}
    out = subprocess.run(
        [sys.executable, "-c", CHILD, setup, call, str(repeat), str(src.resolve())], env=env, capture_output=True, text=True, timeout=900, check=False
    )
    if out.returncode != 0:
        raise RuntimeError(f"{src}: {out.stderr.strip().splitlines()[-1] if out.stderr.strip() else out.returncode}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline-src", type=Path, required=True, help="src/ folder of the other geodesia tree")
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    if not (args.baseline_src / "geodesia" / "__init__.py").is_file():
        ap.error(f"--baseline-src: no geodesia package in {args.baseline_src}")
    rows = []
    for name, setup, call in CASES:
        mine, base = [], []
        for _ in range(args.runs):
            mine.append(_run(SRC, setup, call, args.repeat))
            base.append(_run(args.baseline_src, setup, call, args.repeat))
        same = len({r["sha"] for r in mine + base}) == 1
        a, b = statistics.median(r["s"] for r in mine), statistics.median(r["s"] for r in base)
        rows.append((name, a, b, same))
        print(f"{name}: this {a * 1e3:.1f} ms, baseline {b * 1e3:.1f} ms, ratio {b / a:.3f}, identical {same}", flush=True)
    lines = [
        "# This tree against a baseline tree",
        "",
        f"`python benchmarks/bench_baseline.py --baseline-src {args.baseline_src} --runs {args.runs} --repeat {args.repeat}`, "
        f"{date.today()}, Python {platform.python_version()}, {platform.machine()}, {os.cpu_count()} cores.",
        f"Per case: {args.runs} fresh interpreters per tree, taking turns; each the median of {args.repeat} calls after a "
        "warm-up; the table: the median over the runs. ratio = baseline / this tree (> 1: this tree faster). identical: "
        "the SHA-256 of every output array agrees across all runs of both trees.",
        "",
        "| case | this tree (ms) | baseline (ms) | ratio | identical |",
        "|---|---|---|---|---|",
        *[f"| {n} | {a * 1e3:.1f} | {b * 1e3:.1f} | {b / a:.3f} | {'yes' if s else 'NO'} |" for n, a, b, s in rows],
        "",
    ]
    (HERE / "RESULTS_baseline.md").write_text("\n".join(lines), encoding="utf-8")
    print(f"wrote {HERE / 'RESULTS_baseline.md'}")


if __name__ == "__main__":
    main()
