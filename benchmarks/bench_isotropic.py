#!/usr/bin/env python
"""geodesia vs peers on isotropic fast marching: unit cost, one point source at the centre.

    python benchmarks/bench_isotropic.py --sizes small          # smoke run (256^2, 64^3)
    python benchmarks/bench_isotropic.py                         # full: 1024^2, 2048^2, 128^3, 256^3
    python benchmarks/bench_isotropic.py --only geodesia-o2,skfmm-o2 --repeat 5 --out /tmp/r.md

Every (solver, case) runs in a fresh subprocess, one at a time.  See benchmarks/README.md for
the protocol (what is timed, how memory is measured, peer quirks).
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
OTHERS = "<!-- other solvers: kept by this script -->"
sys.path.insert(0, str(HERE))
import _harness as H  # noqa: E402

REFERENCE = "geodesia-o2"  # ratios are peer / this solver (override with --reference)

# geodesia variants: add a line to benchmark a new option; "kwargs" go to geodesia.march().
GEODESIA_VARIANTS = [
    {"id": "geodesia-o2", "label": "geodesia order 2 (source factoring, default)", "kwargs": {"order": 2}},
    {"id": "geodesia-o2-plain", "label": "geodesia order 2, no factoring", "kwargs": {"order": 2, "factoring": False}},
    {"id": "geodesia-o1-plain", "label": "geodesia order 1, no factoring", "kwargs": {"order": 1, "factoring": False}},
    {"id": "geodesia-o2-untidy", "label": "geodesia order 2, untidy queue (bucket 0.02)", "kwargs": {"order": 2, "bucket_width": 0.02}},
]

# peers: (id, label, adapter kind, adapter params, run by default)
PEERS = [
    ("skfmm-o1", "scikit-fmm order 1", "skfmm", {"order": 1}, True),
    ("skfmm-o2", "scikit-fmm order 2", "skfmm", {"order": 2}, True),
    ("sitk", "SimpleITK FastMarching (order 1)", "sitk", {}, True),
    ("eikonalfm-o1", "eikonalfm order 1", "eikonalfm", {"order": 1}, False),
    ("eikonalfm-o2", "eikonalfm order 2", "eikonalfm", {"order": 2}, True),
    ("eikonalfm-factored-o2", "eikonalfm factored order 2", "eikonalfm",
     {"order": 2, "factored": True}, True),
    ("scipy-edt", "scipy distance_transform_edt (floor)", "edt", {}, True),
]

SIZES = {
    "small": [(2, 256), (3, 64)],
    "full": [(2, 1024), (2, 2048), (3, 128), (3, 256)],
}


def all_solvers(threads: int) -> list[dict]:
    out = [{"id": v["id"], "label": v["label"], "kind": "geodesia",
            "params": {"kwargs": v.get("kwargs", {})}, "default": v.get("default", True)}
           for v in GEODESIA_VARIANTS]
    for sid, label, kind, params, default in PEERS:
        params = dict(params)
        if kind == "sitk":
            params["threads"] = threads
        out.append({"id": sid, "label": label, "kind": kind, "params": params, "default": default})
    return out


def make_case(dim: int, n: int) -> dict:
    shape = [n] * dim
    return {"name": f"{dim}D {n}^{dim}", "shape": shape, "src": [n // 2] * dim,
            "points": n ** dim}


def run_one(spec: dict, case: dict, repeat: int, timeout: float, env: dict) -> dict:
    spec = {k: spec[k] for k in ("id", "label", "kind", "params")}
    cmd = [sys.executable, str(HERE / "_harness.py"), "--worker",
           json.dumps(spec), json.dumps(case), str(repeat)]
    base = {"id": spec["id"], "label": spec["label"], "case": case["name"]}
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return {**base, "status": "timeout", "notes": [f"> {timeout:.0f} s"]}
    for line in reversed(proc.stdout.splitlines()):
        if line.startswith(H.RESULT_TAG):
            return json.loads(line[len(H.RESULT_TAG):])
    tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or ["no output"]
    return {**base, "status": "error", "notes": [f"rc={proc.returncode}: {tail[0][:200]}"]}


def header(args, machine: dict, vers: dict) -> str:
    now = _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    v = ", ".join(f"{k} {val}" if val else f"{k} (not installed)" for k, val in vers.items())
    return "\n".join([
        "# Isotropic fast marching: geodesia vs peers",
        "",
        f"- Date: {now}",
        f"- Machine: {machine['nproc']} CPUs ({machine['cpu']}), {machine['mem']} RAM, "
        f"Linux {machine['kernel']}, Python {machine['python']}",
        f"- Versions: {v}",
        f"- Run: `python benchmarks/bench_isotropic.py {' '.join(args.argv)}`".rstrip() + " "
        f"(sizes={args.sizes}, repeat={args.repeat}, threads={args.threads})",
        "",
        "Case: unit speed, grid spacing 1, one point source at index (N//2, N//2[, N//2]); exact "
        "solution = Euclidean distance to the source, in grid units.",
        "",
        "- **time s**: median of the solve-only wall times (inputs built beforehand, untimed).",
        f"- **time ratio**: solver time / `{REFERENCE}` time (> 1: `{REFERENCE}` is faster).",
        "- **peak extra MB**: increase of peak RSS (`ru_maxrss`, peak reset before each solve via "
        "`/proc/self/clear_refs`) during the solve, minus the output array (**output MB**); max "
        "over the runs; each (solver, case) in a fresh process. **mem ratio** = solver / "
        f"`{REFERENCE}` peak extra MB (- when the reference is < 1 MB).",
        "- **max / mean error**: |d - exact| over reached points.",
        "- scikit-fmm has no point source: phi = 1, phi[source] = -1 (zero contour half a cell "
        "from the source), distance = travel_time + 0.5, source set to 0.",
        "- eikonalfm factored: time includes `factored_fast_marching` (tau1), "
        "`eikonalfm.distance` (tau0) and tau0 * tau1; the tau1 solve alone is in the notes.",
        "- Single-threaded (OMP_NUM_THREADS etc. = threads; SimpleITK global threads = threads). "
        "Shared, noisy machine: compare ratios within one run, not absolute times across runs.",
    ])


def main(argv=None) -> int:
    global REFERENCE
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", choices=sorted(SIZES), default="full")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs per (solver, case)")
    ap.add_argument("--only", default="", help="comma-separated solver ids (see --list)")
    ap.add_argument("--out", default=str(HERE / "RESULTS.md"), help="markdown output path")
    ap.add_argument("--json", default="", help="also write the raw results as JSON here")
    ap.add_argument("--threads", type=int, default=1, help="threads allowed to each solver")
    ap.add_argument("--timeout", type=float, default=1800.0, help="seconds per (solver, case)")
    ap.add_argument("--reference", default=REFERENCE,
                    help="solver id the ratio columns divide by (default %(default)s)")
    ap.add_argument("--list", action="store_true", help="list solver ids and exit")
    args = ap.parse_args(argv)
    args.argv = argv
    REFERENCE = args.reference

    solvers = all_solvers(args.threads)
    if args.list:
        for s in solvers:
            print(f"{s['id']:24s} {s['label']}{'' if s['default'] else '  (only with --only)'}")
        return 0
    if args.only:
        want = [w.strip() for w in args.only.split(",") if w.strip()]
        known = {s["id"]: s for s in solvers}
        bad = [w for w in want if w not in known]
        if bad:
            ap.error(f"unknown solver id(s) {bad}; known: {sorted(known)}")
        solvers = [known[w] for w in want]
    else:
        solvers = [s for s in solvers if s["default"]]

    env = dict(os.environ)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                "ITK_GLOBAL_DEFAULT_NUMBER_OF_THREADS"):
        env[var] = str(args.threads)

    machine, vers = H.machine_info(), H.versions()
    head = header(args, machine, vers)
    print(head, flush=True)

    cases = [make_case(d, n) for d, n in SIZES[args.sizes]]
    results, sections = [], []
    t_start = time.perf_counter()
    for case in cases:
        rows = []
        print(f"\n## {case['name']} ({case['points']:,} points)", flush=True)
        for spec in solvers:
            t0 = time.perf_counter()
            r = run_one(spec, case, args.repeat, args.timeout, env)
            rows.append(r)
            msg = (f"time {r['time']:.3f} s, extra {r['extra_mb']:.0f} MB, "
                   f"max err {r['max_err']:.3g}" if r["status"] == "ok"
                   else f"{r['status']}: {'; '.join(r.get('notes', []))}")
            print(f"  {spec['id']:24s} {msg}  [{time.perf_counter() - t0:.0f} s]", flush=True)
        results.extend(rows)
        table = H.case_table(case["name"], rows, REFERENCE)
        sections.append(f"## {case['name']} ({case['points']:,} points)\n\n{table}")
        print("\n" + table, flush=True)

    if not any(r["id"] == REFERENCE and r["status"] == "ok" for r in results):
        sections.append(f"Note: `{REFERENCE}` did not run (not importable or not selected), so "
                        "the ratio columns are empty.")
    total = time.perf_counter() - t_start
    text = head + "\n\n" + "\n\n".join(sections) + f"\n\nTotal benchmark wall time: {total:.0f} s.\n"
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    old = out.read_text() if out.exists() else ""
    if OTHERS in old:  # keep the other solvers' rows
        text += "\n" + OTHERS + old.split(OTHERS, 1)[1]
    out.write_text(text)
    print(f"\nwrote {out}")
    if args.json:
        Path(args.json).write_text(json.dumps({"machine": machine, "versions": vers,
                                               "results": results}, indent=1))
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
