"""``geodesia batch``: one task over many files on dask.distributed.

Each file is one dask task running the same function as the single-file command. A failure
is recorded in the manifest without stopping the others; outputs are written atomically,
so an output that exists is complete and a rerun skips it (resumable).
"""

from __future__ import annotations

import argparse
import csv
import glob
import io
import json
import os
import time
import traceback
from pathlib import Path

from ..io._atomic import write_text
from ._errors import UsageError
from .commands import metric_options
from .defaults import DEFAULT_METRIC, batch_suffix, check_output, output_kind
from .tasks import distance_task, metric_output, metric_task, segment_task, trace_task

FIELDS = ("input", "output", "status", "seconds", "error")


def stem(path: Path) -> str:
    name = path.name
    for ext in (".nii.gz", ".ome.tif", ".ome.tiff"):
        if name.lower().endswith(ext):
            return name[: -len(ext)]
    return path.stem


def _points_file(points_from: str | None, inp: Path, folder: Path = Path()) -> str | None:
    """The points file of ``inp``: ``points_from`` itself, or in that folder
    ``FOLDER/<stem>.csv|.json`` (``folder``: the input's folder relative to the inputs'
    common folder), else ``<stem>.csv|.json``."""
    if points_from is None:
        return None
    src = Path(points_from)
    if src.is_dir():
        for where in dict.fromkeys((src / folder, src)):
            for ext in (".csv", ".json"):
                f = where / f"{stem(inp)}{ext}"
                if f.is_file():
                    return str(f)
        return str(src / folder / f"{stem(inp)}.csv")  # reported as missing by the task
    return str(src)


def relative_folders(inputs: list[Path]) -> list[Path]:
    """Each input's folder relative to the folder all inputs share: the outputs mirror it,
    so ``p1/scan.nii.gz`` and ``p2/scan.nii.gz`` write ``OUT/p1/...`` and ``OUT/p2/...``.

    Examples
    --------
    >>> [str(f) for f in relative_folders([Path("a/p1/s.nii"), Path("a/p2/s.nii"), Path("a/t.nii")])]
    ['p1', 'p2', '.']
    """
    parents = [os.path.abspath(p.parent) for p in inputs]
    common = os.path.commonpath(parents)
    return [Path(os.path.relpath(q, common)) for q in parents]


def run_one(job: dict) -> dict:
    """Run one file's task (on a worker); never raises: errors go to the manifest row."""
    t0 = time.perf_counter()
    row = {"input": job["input"], "output": job["output"], "status": "ok", "seconds": 0.0, "error": ""}
    try:
        inp, out, opts = Path(job["input"]), Path(job["output"]), job["options"]
        spec = {"file": job.get("points"), "physical": job.get("physical", False)}
        if job["task"] == "metric":
            metric_task(inp, out, opts)
        elif job["task"] == "distance":
            distance_task(inp, out, opts, spec)
        elif job["task"] == "segment":
            segment_task(inp, out, opts, spec)
        else:
            trace_task(inp, out, opts, spec)
    except Exception as exc:  # noqa: BLE001 - reported per file
        row["status"] = "error"
        msg = str(exc).strip().splitlines()
        row["error"] = f"{type(exc).__name__}: {msg[0] if msg else ''}"
        row["traceback"] = traceback.format_exc(limit=4)
    row["seconds"] = round(time.perf_counter() - t0, 3)
    return row


def _client(args: argparse.Namespace):
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise RuntimeError("batch needs dask.distributed: pip install 'dask[distributed]'") from None
    if args.scheduler:
        return Client(args.scheduler, timeout="10s"), None
    if args.workers < 1:
        raise ValueError(f"--workers: expected >= 1, got {args.workers}")
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None)
    return Client(cluster), cluster


def _previous_seconds(outdir: Path) -> dict[str, object]:
    """The seconds each output took when it was made (an earlier run's manifest.json), by
    output path; a run that skips an output keeps them."""
    try:
        files = json.loads((outdir / "manifest.json").read_text(encoding="utf-8"))["files"]
        return {str(r["output"]): r["seconds"] for r in files if r.get("status") in ("ok", "skipped")}
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def _plan(args: argparse.Namespace, inputs: list[Path], outdir: Path) -> tuple[list[dict], list[dict]]:
    """The manifest rows of the outputs that exist (kept, with the seconds they took) and
    the jobs of the others; the task's defaults and every output format settled first."""
    opts = metric_options(args) | {"max_distance": args.max_distance, "write": args.write}
    opts["kind"] = opts.get("kind") or DEFAULT_METRIC[args.task]  # the same default as the task's own command
    if args.task in ("distance", "segment", "trace") and args.points_from is None:
        raise UsageError(f"--points-from is required for --task {args.task}")
    if args.task == "metric":
        opts["write"] = metric_output(opts["kind"], args.write)
    holds = output_kind(args.task, opts["kind"])
    before = _previous_seconds(outdir)
    rows, jobs = [], []
    folders = relative_folders(inputs)
    outs = [outdir / f / f"{stem(inp)}{batch_suffix(holds, inp, args.suffix)}" for inp, f in zip(inputs, folders, strict=True)]
    owner: dict[str, Path] = {}
    for inp, out in zip(inputs, outs, strict=True):
        key = os.path.normcase(os.path.abspath(out))
        if key in owner:
            raise UsageError(f"{owner[key]} and {inp} would both write {out} (the same name before the suffix); "
                             "rename one or narrow the pattern")  # fmt: skip
        owner[key] = inp
    for inp, folder, out in zip(inputs, folders, outs, strict=True):
        out.parent.mkdir(parents=True, exist_ok=True)
        check_output(out, holds, "--suffix")
        if out.exists():
            rows.append({"input": str(inp), "output": str(out), "status": "skipped", "seconds": before.get(str(out)), "error": ""})
            continue
        jobs.append({"task": args.task, "input": str(inp), "output": str(out), "options": opts,
                     "points": _points_file(args.points_from, inp, folder), "physical": args.physical})
    return rows, jobs


def run(args: argparse.Namespace) -> int:
    inputs = sorted(Path(p) for p in glob.glob(args.pattern))
    if not inputs:
        raise FileNotFoundError(f"{args.pattern}: no file matches")
    outdir = Path(args.output)
    outdir.mkdir(parents=True, exist_ok=True)
    rows, jobs = _plan(args, inputs, outdir)
    t0 = time.perf_counter()
    if jobs:
        client, cluster = _client(args)
        try:
            from dask.distributed import as_completed

            futures = client.map(run_one, jobs, pure=False)
            for k, fut in enumerate(as_completed(futures), 1):
                row = fut.result()
                rows.append(row)
                if not args.quiet:
                    note = row["error"] if row["status"] == "error" else f"{row['seconds']:.1f} s"
                    print(f"[{k}/{len(jobs)}] {Path(row['input']).name}: {row['status']} ({note})", flush=True)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    wall = time.perf_counter() - t0
    rows.sort(key=lambda r: r["input"])
    _write_manifest(outdir, rows, {"task": args.task, "pattern": args.pattern, "wall_seconds": round(wall, 3),
                                   "workers": args.workers if not args.scheduler else args.scheduler})
    errors = sum(r["status"] == "error" for r in rows)
    done = sum(r["status"] == "ok" for r in rows)
    skipped = sum(r["status"] == "skipped" for r in rows)
    print(f"geodesia batch: {done} done, {skipped} skipped (already complete), {errors} failed in {wall:.1f} s; "
          f"manifest in {outdir / 'manifest.csv'}")
    return 1 if errors else 0


def _write_manifest(outdir: Path, rows: list[dict], meta: dict) -> None:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=FIELDS, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    write_text(outdir / "manifest.csv", buf.getvalue())
    write_text(outdir / "manifest.json", json.dumps(meta | {"files": rows}, indent=1))
