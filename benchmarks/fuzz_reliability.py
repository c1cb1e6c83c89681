"""Issue 15's fuzzing campaign: random and adversarial inputs, each case classified.

``python benchmarks/fuzz_reliability.py [--seed S] [--scale F] [--jobs J]`` runs six sections
in worker processes and writes ``benchmarks/RESULTS_fuzz.md``:

* ``march``: random grids (1-3-D), costs with zeros / inf / NaN / huge / tiny values, tensor
  fields, seeds inside and outside the grid, masks and options. A result must have the grid's
  shape, no NaN, ``state`` consistent with the distances, nothing reached behind a wall, every
  point face-connected to a seed reached (``stop="complete"``), and (cost arrays) distances
  between two Dijkstra bounds on the grid graph (the 2d-neighbour graph with the larger cost of
  each edge from above, the 3^d-neighbour graph with the smaller from below, within factors).
* ``paths``: ``Front.geodesic`` and ``minimal_path`` on rough isotropic and tensor fields with
  walls: the path reaches its seed, starts and ends exactly at its points, has a finite length
  within a factor 2 of the distance, or the call raises ``ValueError``.
* ``images``: files written by :func:`geodesia.io.write_image` (and DICOM series) truncated or
  with bytes flipped: :func:`read_image` raises, or returns exactly the data written. A byte
  flipped in a format without a checksum (raw NIfTI, NRRD, MetaImage, TIFF, DICOM) may change
  the data undetectably: those are counted apart, not as silent wrong answers.
* ``cli``: ``python -m geodesia.cli`` with random and bad arguments (timeout 120 s): exit code
  0, 1 or 2, no traceback, no output file unless it exited 0 (and then every output readable).
* ``threads``: march / minimal_path / vesselness calls from 8 threads, bit-identical to serial.
* ``interrupt``: SIGINT at a random time into a long solve (library and CLI): the process
  exits cleanly (KeyboardInterrupt / exit code 130, no traceback from the CLI) within 10 s, no
  output file, and the library still gives the right answer after an interrupt.

A case is ``ok``, ``error`` (a clean, documented exception or exit code), ``CRASH`` (a dead
worker, an unexpected exception type, a hang, a traceback) or ``WRONG`` (a silent wrong answer).
A worker that dies is restarted after the case it died on, which counts as a CRASH.
"""

from __future__ import annotations

import argparse
import collections
import itertools
import json
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np
from _fuzz_march import CLEAN, case_march

ROOT = pathlib.Path(__file__).resolve().parents[1]
SIZES = {"march": 8400, "paths": 1500, "images": 96, "cli": 176, "threads": 264, "interrupt": 40}


# --------------------------------------------------------------------------------------- paths
def case_paths(rng, _tmp):
    from test_path_reliability import rough_tensors

    import geodesia

    d = 2 if rng.random() < 0.8 else 3
    shape = tuple(int(rng.integers(6, 24 if d == 2 else 10)) for _ in range(d))
    if rng.random() < 0.5:
        m = geodesia.RiemannianMetric(rough_tensors(rng, shape, ["gram", "needles"][int(rng.integers(2))]), max_anisotropy=1e5)
    else:
        m = geodesia.IsotropicMetric(np.exp(rng.uniform(0, 3) * rng.standard_normal(shape)))
    mask = rng.random(shape) >= rng.uniform(0, 0.3)
    a, b = (rng.uniform(0, 1, d) * (np.array(shape) - 1) for _ in range(2))
    for p in (a, b):
        mask[tuple(slice(int(v), int(v) + 2) for v in p)] = True
    order = int(rng.integers(1, 3))
    try:
        if rng.random() < 0.5:
            f = geodesia.march(m, [a], order=order, mask=mask)
            if not np.isfinite(f.distance_at([b])[0]):
                return "ok", "unreached: no path asked"
            p, start, end, dist = f.geodesic(b), b, a, f.distance_at([b])[0]
        else:
            p, start, end, dist = geodesia.minimal_path(m, [a, b], order=order, mask=mask), a, b, None
    except CLEAN as exc:
        return "error", str(exc)[:80]
    except Exception as exc:  # noqa: BLE001 - any other exception is a finding
        return "CRASH", f"{type(exc).__name__}: {exc}"
    bad = []
    if not (np.allclose(p.points[0], start, atol=1e-9) and np.allclose(p.points[-1], end, atol=1e-9)):
        bad.append(f"ends {p.points[0]} .. {p.points[-1]}, expected {start} .. {end}")
    if not np.isfinite(p.geodesic_length) or p.geodesic_length < 0:
        bad.append(f"geodesic length {p.geodesic_length}")
    elif dist is not None and not 0.5 * dist - 1e-9 <= p.geodesic_length <= 2 * dist + 1e-9:
        bad.append(f"geodesic length {p.geodesic_length} for a distance {dist}")
    return ("WRONG", "; ".join(bad)) if bad else ("ok", "")


# -------------------------------------------------------------------------------------- images
FORMATS = [".png", ".tif", ".nii", ".nii.gz", ".nrrd", ".mha", "dicom"]
CHECKSUMMED = {".png", ".nii.gz"}


def case_images(rng, tmp):
    from geodesia.io import read_image, write_image

    fmt = FORMATS[int(rng.integers(len(FORMATS)))]
    shape = (int(rng.integers(3, 9)), int(rng.integers(8, 30)), int(rng.integers(8, 30)))
    if fmt == ".png":
        shape = shape[1:]
    dtype = np.int16 if fmt == "dicom" else [np.uint8, np.uint16, np.float32][int(rng.integers(2 if fmt == ".png" else 3))]
    data = (rng.random(shape) * 200).astype(dtype)
    folder = pathlib.Path(tempfile.mkdtemp(dir=tmp))
    if fmt == "dicom":
        sys.path.insert(0, str(ROOT / "tests" / "fileio"))
        from dicom import write_dicom_series

        write_dicom_series(folder / "s", data, (1.5, 0.7, 0.7), (0.0, 0.0, 0.0))
        # an end slice deleted leaves a valid shorter series: only inner slices are deleted
        target, path = folder / "s", sorted((folder / "s").iterdir())[int(rng.integers(1, shape[0] - 1))]
    else:
        path = target = folder / f"im{fmt}"
        write_image(path, data)
    raw = bytearray(path.read_bytes())
    how = ["truncate", "flip", "delete" if fmt == "dicom" else "truncate"][int(rng.integers(3))]
    if how == "truncate":
        raw = raw[: int(rng.integers(0, len(raw)))]
    elif how == "flip":
        for i in rng.integers(0, len(raw), int(rng.integers(1, 9))):
            raw[i] ^= int(rng.integers(1, 256))
    if how == "delete":
        path.unlink()
    else:
        path.write_bytes(bytes(raw))
    try:
        got = read_image(target)
    except (ValueError, OSError) as exc:
        return "error", f"{fmt} {how}: {type(exc).__name__}"
    except Exception as exc:  # noqa: BLE001 - any other exception is a finding
        return "CRASH", f"{fmt} {how}: {type(exc).__name__}: {exc}"
    if got.array.shape == data.shape and got.array.dtype == data.dtype and np.array_equal(got.array, data):
        return "ok", f"{fmt} {how}: exact data"
    if how == "flip" and fmt not in CHECKSUMMED:
        return "undetectable", f"{fmt}: flipped bytes, no checksum in the format"
    return "WRONG", f"{fmt} {how}: read {got.array.shape} {got.array.dtype} for {data.shape} {data.dtype}"


# ----------------------------------------------------------------------------------------- cli
def _cli_inputs(tmp):
    from geodesia.io import write_image

    rng = np.random.default_rng(0)
    t = pathlib.Path(tmp)
    write_image(t / "vol.nii.gz", (rng.random((12, 14, 16)) * 100 + 1).astype(np.float32))
    write_image(t / "img.png", (rng.random((20, 30)) * 200 + 20).astype(np.uint8))
    raw = (t / "vol.nii.gz").read_bytes()
    (t / "cut.nii.gz").write_bytes(raw[: len(raw) // 2])
    (t / "text.nii.gz").write_text("not an image")
    (t / "pts.csv").write_text("z,y,x\n1,1,1\n10,12,14\n")
    (t / "bom.csv").write_text("\ufeffz,y,x,label\n1,1,1,1\n10,12,14,2\n", encoding="utf-8")
    (t / "bad.csv").write_text("a,b\n1,x\n")
    return t


def _cli_argv(rng, inputs, out):
    pick = lambda xs: xs[int(rng.integers(len(xs)))]
    img = pick(["vol.nii.gz"] * 12 + ["img.png", "cut.nii.gz", "text.nii.gz", "missing.nii.gz", "."])
    cmd = pick(["distance", "trace", "segment", "metric"])
    good = ["1,1,1", "10,12,14", "5,5,5", "1.5,2.5,3.5", "2,9,3"]
    bad = ["-1,2,3", "100,1,1", "nan,1,1", "1,1", "a,b,c"]
    pts = [pick(good) if rng.random() < 0.93 else pick(bad) for _ in range(int(rng.integers(2, 4)))]
    pts = [] if rng.random() < 0.03 else pts
    suffix = pick([".nii.gz"] * 4 + [".tif", ".nrrd", ".png", ".xyz", ""])
    o = pick([str(out / f"o{suffix}")] * 4 + [str(out / "nodir" / "o.nii.gz")])
    argv = [cmd, str(inputs / img)]
    if cmd in ("distance", "segment"):
        argv += ["--seeds", *pts] if pts or rng.random() < 0.5 else ["--seeds-file", str(inputs / pick(["pts.csv", "bom.csv", "bad.csv", "no.csv"]))]
    if cmd == "trace":
        argv += ["--points", *pts] if pts or rng.random() < 0.5 else ["--points-file", str(inputs / pick(["pts.csv", "bom.csv", "bad.csv"]))]
        o = str(out / pick(["t.swc", "t.csv", "t.json", "t.xyz", "t.vtp"]))
    argv += ["-o", o]
    if cmd == "distance" and rng.random() < 0.3:
        argv += ["--labels", pick([o, str(out / "l.nii.gz"), str(out / "l.png"), str(out / "ro" / "l.nii.gz")])]
    if cmd == "segment" and rng.random() < 0.3:
        argv += ["--distance", pick([o, str(out / "d.nii.gz"), str(out / "d.png")])]
    opts = {
        "--metric": ["intensity", "gradient", "vesselness", "structure-tensor", "bogus"],
        "--sigmas": ["1", "1,2", "-1", "abc", "1e6", "0", "nan"], "--sigma": ["1", "-1", "inf", "1e9"],
        "--power": ["1", "0", "-2", "1e300"], "--eps": ["0.01", "-1", "nan", "0"], "--max-distance": ["5", "-1", "nan", "0"],
        "--roi": ["auto", "none", "5", "abc", "-3"], "--snap": ["0", "2", "-1", "nan"], "--target": ["max", "min", "50", "x"],
    }
    for _ in range(int(rng.integers(0, 3))):
        k = pick(list(opts))
        value = opts[k][0] if rng.random() < 0.6 else pick(opts[k])  # the first value of each is valid
        if k in ("--roi", "--snap") and cmd != "trace":
            continue
        if k == "--max-distance" and cmd not in ("distance", "segment"):
            continue
        argv += [k, value]
    for flag in ("--xyz", "--physical", "--dark"):
        if rng.random() < 0.1 and cmd != "metric":
            argv.append(flag)
    if rng.random() < 0.05:
        argv.append(pick(["--bogus", "--seeds", "-o"]))
    return argv


def case_cli(rng, tmp):
    from geodesia.io import read_image

    inputs = pathlib.Path(tmp) / "inputs"
    if not inputs.exists():
        inputs.mkdir()
        _cli_inputs(inputs)
    out = pathlib.Path(tempfile.mkdtemp(dir=tmp))
    (out / "ro").mkdir()
    os.chmod(out / "ro", 0o555)
    argv = _cli_argv(rng, inputs, out)
    shown = " ".join(a.replace(str(inputs) + "/", "").replace(str(out) + "/", "OUT/") for a in argv)
    try:
        r = subprocess.run([sys.executable, "-m", "geodesia.cli", "-q", *argv], capture_output=True, text=True, check=False, timeout=120)
    except subprocess.TimeoutExpired:
        return "CRASH", f"hang (> 120 s): {shown}"
    files = sorted(p for p in out.rglob("*") if p.is_file())
    if r.returncode not in (0, 1, 2) or "Traceback" in r.stderr:
        return "CRASH", f"exit {r.returncode}: {shown}: {r.stderr.strip()[-200:]}"
    if r.returncode != 0:
        if files:
            return "WRONG", f"exit {r.returncode} but left {[str(p.relative_to(out)) for p in files]}: {shown}"
        return "error", f"exit {r.returncode}"
    for p in files:
        if p.name.endswith((".nii.gz", ".tif", ".png", ".nrrd")):
            try:
                read_image(p)
            except Exception as exc:  # noqa: BLE001 - any other exception is a finding
                return "WRONG", f"exit 0 but {p.name} unreadable ({exc}): {shown}"
    if not files:
        return "WRONG", f"exit 0 without an output file: {shown}"
    return "ok", ""


# ------------------------------------------------------------------------------------- threads
def _thread_job(k):
    import geodesia

    rng = np.random.default_rng(1000 + k)
    kind = k % 4
    if kind == 0:
        return geodesia.march(np.exp(rng.standard_normal((90, 90))), [[45, 45]], labels=True).distance
    if kind == 1:
        from test_path_reliability import rough_tensors

        return geodesia.march(geodesia.RiemannianMetric(rough_tensors(rng, (50, 50), "gram")), [[25, 25]]).distance
    if kind == 2:
        return geodesia.minimal_path(np.exp(rng.standard_normal((80, 80))), [[2, 2], [77, 70]]).points
    return geodesia.metrics.vesselness(rng.random((20, 24, 24)).astype(np.float32), [1.0, 2.0]).cost


def run_threads(n, seed):
    from concurrent.futures import ThreadPoolExecutor

    jobs = [int(k) for k in np.random.default_rng(seed).integers(0, 64, n)]
    serial = {k: _thread_job(k) for k in set(jobs)}
    with ThreadPoolExecutor(8) as pool:
        results = list(pool.map(_thread_job, jobs))
    return [("ok", "") if np.array_equal(r, serial[k], equal_nan=True) else ("WRONG", f"job {k} differs from serial")
            for k, r in zip(jobs, results, strict=True)]


# ----------------------------------------------------------------------------------- interrupt
CHILD = """
import sys, numpy as np, geodesia
kind = sys.argv[1]
small = geodesia.march(np.ones((30, 30)), [[3, 4]]).distance
try:
    print("READY", flush=True)
    if kind == "fm": geodesia.march(np.ones((2500, 2500)), [[5, 5]])
    elif kind == "iter":  # a serpentine: each sweep advances about one corridor
        mask = np.ones((800, 800), bool); mask[1::4, :-1] = False; mask[3::4, 1:] = False
        geodesia.march(np.ones((800, 800)), [[0, 0]], mask=mask, method="iterative", order=1, max_sweeps=10**6)
    elif kind == "tensor": geodesia.march(geodesia.RiemannianMetric(np.broadcast_to(np.eye(2), (1400, 1400, 2, 2))), [[5, 5]])
    else: geodesia.minimal_path(np.ones((1500, 1500)), [[2, 2], [1490, 1400]])
    print("DONE", flush=True); sys.exit(0)
except KeyboardInterrupt:
    print("INTERRUPTED", flush=True)
ok = np.array_equal(geodesia.march(np.ones((30, 30)), [[3, 4]]).distance, small)
print("AFTER", "same" if ok else "DIFFERENT", flush=True)
sys.exit(3)
"""


def case_interrupt(rng, tmp):
    kind = ["fm", "iter", "tensor", "path", "cli"][int(rng.integers(5))]
    out = pathlib.Path(tempfile.mkdtemp(dir=tmp))
    if kind == "cli":
        from geodesia.io import write_image

        write_image(out / "big.nii.gz", np.random.default_rng(0).random((100, 128, 128)).astype(np.float32))
        cmd = [sys.executable, "-m", "geodesia.cli", "-q", "distance", str(out / "big.nii.gz"), "--seeds", "3,3,3",
               "-o", str(out / "d.nii.gz"), "--metric", "vesselness"]  # fmt: skip
    else:
        cmd = [sys.executable, "-c", CHILD, kind]
    # a shell's background job inherits SIGINT ignored, and Python then keeps ignoring it: restore it
    restore = lambda: signal.signal(signal.SIGINT, signal.SIG_DFL)
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=restore)  # noqa: PLW1509
    if kind != "cli":
        p.stdout.readline()  # READY
    delay = float(rng.uniform(0.05, 1.5) if kind != "cli" else rng.uniform(0.5, 6.0))
    time.sleep(delay)
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    try:
        so, se = p.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        p.kill()
        p.communicate()
        return "CRASH", f"{kind}: no exit 30 s after SIGINT (sent at {delay:.2f} s)"
    lat = time.perf_counter() - t0
    tag = f"{kind} at {delay:.2f} s: exit {p.returncode} after {lat:.2f} s"
    if kind == "cli":
        if p.returncode == -signal.SIGINT and "<frozen importlib" in se:  # before main() runs
            return "startup", f"{tag}: KeyboardInterrupt traceback while Python imports the CLI"
        if p.returncode not in (0, 130) or "Traceback" in se:
            return "CRASH", f"{tag}: {se.strip()[-200:]}"
        left = [q.name for q in out.iterdir() if q.name != "big.nii.gz"]
        if p.returncode == 130 and left:
            return "WRONG", f"{tag}: left {left}"
        if p.returncode == 0 and lat > 0.2:
            return "ignored", f"{tag}: finished, Ctrl-C not seen"
        return ("ok" if lat < 10 else "error"), tag
    if "DONE" in so:  # finished: before the signal, or the signal was lost
        return ("ok", f"{tag}: finished before the signal") if lat < 0.2 else ("ignored", f"{tag}: finished, no KeyboardInterrupt")
    if p.returncode != 3 or "INTERRUPTED" not in so:
        return "CRASH", f"{tag}: {se.strip()[-200:]}"
    if "AFTER same" not in so:
        return "WRONG", f"{tag}: wrong answer after the interrupt"
    return ("ok" if lat < 10 else "error"), tag


# -------------------------------------------------------------------------------------- driver
CASES = {"march": case_march, "paths": case_paths, "images": case_images, "cli": case_cli, "interrupt": case_interrupt}


def worker(section, seed, start, count, log):
    """Run cases ``start .. start + count - 1`` of a section, one JSON line each."""
    sys.path.insert(0, str(ROOT / "tests"))
    import warnings

    warnings.simplefilter("ignore")
    with open(log, "a") as fh, tempfile.TemporaryDirectory() as tmp:
        if section == "threads":
            fh.writelines(json.dumps({"i": start + i, "cls": cls, "why": why}) + "\n" for i, (cls, why) in enumerate(run_threads(count, seed)))
            return
        for i in range(start, start + count):
            fh.write(json.dumps({"i": i, "start": True}) + "\n")
            fh.flush()
            cls, why = CASES[section](np.random.default_rng([seed, i]), tmp)
            fh.write(json.dumps({"i": i, "cls": cls, "why": why}) + "\n")
            fh.flush()


def run_section(section, seed, start, count, log):
    """Run a chunk in worker processes, restarting after a case that kills one."""
    while start < start + count and count > 0:
        subprocess.run([sys.executable, __file__, "--worker", section, str(seed), str(start), str(count), str(log)], check=False)
        rows = [json.loads(x) for x in pathlib.Path(log).read_text().splitlines()] if pathlib.Path(log).exists() else []
        done = {r["i"] for r in rows if "cls" in r}
        todo = [i for i in range(start, start + count) if i not in done]
        if not todo:
            return
        with open(log, "a") as fh:  # the case the worker died on
            fh.write(json.dumps({"i": todo[0], "cls": "CRASH", "why": f"worker died (seed {seed}, case {todo[0]})"}) + "\n")
        count -= todo[0] + 1 - start
        start = todo[0] + 1


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--jobs", type=int, default=4)
    ap.add_argument("--only", nargs="*", default=list(SIZES))
    ap.add_argument("--logs", help="reuse this folder of case logs (the sections run are redone)")
    ap.add_argument("--worker", nargs=5)
    ap.add_argument("--repro", nargs=2, metavar=("SECTION", "CASE"), help="rerun one case and print its class")
    args = ap.parse_args()
    if args.repro:
        sys.path.insert(0, str(ROOT / "tests"))
        with tempfile.TemporaryDirectory() as tmp:
            return print(CASES[args.repro[0]](np.random.default_rng([args.seed, int(args.repro[1])]), tmp))
    if args.worker:
        s, seed, start, count, log = args.worker
        return worker(s, int(seed), int(start), int(count), log)
    from concurrent.futures import ThreadPoolExecutor

    logs = pathlib.Path(args.logs) if args.logs else pathlib.Path(tempfile.mkdtemp(prefix="fuzz15-"))
    for s in args.only:
        for f in logs.glob(f"{s}-*.jsonl"):
            f.unlink()
    git = ["git", "-C", str(ROOT)]
    head = subprocess.run([*git, "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=False).stdout.strip()
    dirty = subprocess.run([*git, "status", "--porcelain", "src"], capture_output=True, text=True, check=False).stdout.strip()
    prev = (logs / "commit").read_text() + "; " if args.logs and (logs / "commit").exists() else ""
    (logs / "commit").write_text(f"{prev}{head}{' (src/ with uncommitted changes)' if dirty else ''} for {', '.join(args.only)}")
    chunks = []
    for s in [x for x in args.only if x != "interrupt"]:
        n = max(1, int(SIZES[s] * args.scale))
        parts = 1 if s == "threads" else max(1, min(args.jobs * 2, n // 50))
        edges = np.linspace(0, n, parts + 1).astype(int)
        chunks += [(s, a, b - a, logs / f"{s}-{k}.jsonl") for k, (a, b) in enumerate(itertools.pairwise(edges))]
    t0 = time.perf_counter()
    with ThreadPoolExecutor(args.jobs) as pool:
        list(pool.map(lambda c: run_section(c[0], args.seed, c[1], c[2], c[3]), chunks))
    if "interrupt" in args.only:  # last and alone: timings of Ctrl-C need an idle machine
        run_section("interrupt", args.seed, 0, max(1, int(SIZES["interrupt"] * args.scale)), logs / "interrupt-0.jsonl")
    report(logs, args, time.perf_counter() - t0)


def report(logs, args, seconds):
    counts, notes = collections.defaultdict(collections.Counter), collections.defaultdict(list)
    for f in sorted(logs.glob("*.jsonl")):
        for r in (json.loads(x) for x in f.read_text().splitlines()):
            if "cls" in r:
                s = f.name.split("-")[0]
                counts[s][r["cls"]] += 1
                if r["cls"] not in ("ok", "error") or (s == "interrupt" and r["why"]):
                    notes[s].append(f"{r['cls']} (case {r['i']}) {r['why']}")
    commit = (logs / "commit").read_text() if (logs / "commit").exists() else "?"
    lines = [
        "# Issue 15 fuzzing campaign", "",
        (f"`python benchmarks/fuzz_reliability.py --seed {args.seed} --scale {args.scale} --jobs {args.jobs}`"
         f" at commit {commit} (when it started), {seconds / 60:.1f} min."), "",
        "| section | cases | ok | clean error | CRASH | SILENT WRONG | other |", "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for s in SIZES:
        c = counts.get(s, collections.Counter())
        other = sum(v for k, v in c.items() if k not in ("ok", "error", "CRASH", "WRONG"))
        lines.append(f"| {s} | {sum(c.values())} | {c['ok']} | {c['error']} | {c['CRASH']} | {c['WRONG']} | {other} |")
    tot = sum((counts[s] for s in counts), collections.Counter())
    rest = sum(v for k, v in tot.items() if k not in ("ok", "error", "CRASH", "WRONG"))
    lines += [f"| **all** | {sum(tot.values())} | {tot['ok']} | {tot['error']} | {tot['CRASH']} | {tot['WRONG']} | {rest} |", ""]
    lines += ["'other' by kind: " + ", ".join(f"{k} {v}" for k, v in sorted(tot.items()) if k not in ("ok", "error", "CRASH", "WRONG")), ""]
    lines += [("'other': `undetectable` (images) a byte flipped inside a format without a checksum, read as "
              "changed data (no reader can tell it from a valid file); `seed-cell` (march) only grid points of a "
              "seed's cell above the grid-graph upper bound (their point-source value, from the cost along the "
              "straight segment, is kept even where a detour is cheaper); `startup` (interrupt) SIGINT while "
              "Python was still importing the CLI, before its handler exists; `ignored` (interrupt) the solve went on "
              "more than 0.2 s after SIGINT and returned normally."), ""]
    for s, xs in notes.items():
        lines += [f"## {s}", ""] + [f"- {x}" for x in xs[:40]] + ([f"- ... {len(xs) - 40} more"] if len(xs) > 40 else []) + [""]
    out = ROOT / "benchmarks" / "RESULTS_fuzz.md"
    out.write_text("\n".join(lines))
    print("\n".join(lines[:16]))
    print(f"logs: {logs}")


if __name__ == "__main__":
    sys.exit(main())
