"""Start-up cost: ``import geodesia`` against ``import numpy``, and what the first use of
each part loads, each in a fresh interpreter, interleaved, medians of the runs.

    python benchmarks/bench_import.py [--runs 21] [--baseline-src OLD/src]

``--baseline-src`` times another source tree of geodesia (e.g. a ``git worktree`` of an
older commit with its built ``_core`` copied in) in the same run. Writes
``RESULTS_import.md`` beside this script.
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
CASES = {
    "python -c pass": "pass",
    "import numpy": "import numpy",
    "import geodesia": "import geodesia",
    "geodesia.io.read_swc": "import geodesia.io; geodesia.io.read_swc",
    "geodesia.march": "import geodesia; geodesia.march",
    "geodesia.metrics.vesselness": "import geodesia; geodesia.metrics.vesselness",
}


def _time(code: str, pythonpath: str | None) -> float:
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True, env=env, timeout=120)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=21)
    ap.add_argument("--baseline-src", default=None, help="src/ folder of another geodesia tree, timed alongside")
    args = ap.parse_args()
    trees = {"this tree": None} | ({"baseline": args.baseline_src} if args.baseline_src else {})
    times: dict[tuple[str, str], list[float]] = {}
    for _ in range(args.runs):  # interleaved, so that machine noise hits every case alike
        for tree, path in trees.items():
            for name, code in CASES.items():
                times.setdefault((tree, name), []).append(_time(code, path))
    med = {k: statistics.median(v) for k, v in times.items()}
    lines = [
        "# Start-up cost",
        "",
        f"`python benchmarks/bench_import.py --runs {args.runs}"
        + (" --baseline-src BASELINE/src`" if args.baseline_src else "`")
        + f", {dt.date.today()}, {platform.python_version()}, {platform.machine()}, {os.cpu_count()} cores.",
        f"Medians of {args.runs} fresh interpreters per case, cases interleaved; the cost of a case is its time minus",
        "the time of `python -c pass`.",
        "",
        "| case | " + " | ".join(f"{t} (ms)" for t in trees) + " | " + " | ".join(f"{t}: / import numpy" for t in trees) + " |",
        "|---|" + "---|" * (2 * len(trees)),
    ]
    for name in CASES:
        if name == "python -c pass":
            continue
        cost = {t: med[(t, name)] - med[(t, "python -c pass")] for t in trees}
        ratio = {t: cost[t] / (med[(t, "import numpy")] - med[(t, "python -c pass")]) for t in trees}
        lines.append(f"| `{name}` | " + " | ".join(f"{1e3 * cost[t]:.0f}" for t in trees) + " | "
                     + " | ".join(f"{ratio[t]:.2f}" for t in trees) + " |")  # fmt: skip
    lines.append("")
    lines.append(f"`python -c pass` itself: {1e3 * med[('this tree', 'python -c pass')]:.0f} ms.")
    text = "\n".join(lines) + "\n"
    (HERE / "RESULTS_import.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
