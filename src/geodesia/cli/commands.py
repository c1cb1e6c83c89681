"""Single-file commands: argparse namespaces to :mod:`.tasks` calls, with progress bars."""

from __future__ import annotations

import argparse
from pathlib import Path

from ._progress import progress_bars
from .inputs import METRIC_FLAGS
from .tasks import canonical_task, distance_task, flatten_task, metric_task, segment_task, trace_task

#: The metric entries of a command's options: the kind and the flags that map onto its options.
METRIC_KEYS = ("kind", *METRIC_FLAGS)


def metric_options(args: argparse.Namespace) -> dict:
    """The metric entries of a command's parsed options (the kind and the metric flags it has).

    Examples
    --------
    >>> import argparse
    >>> metric_options(argparse.Namespace(kind="vesselness", sigmas="1,2", output="trace.swc"))
    {'kind': 'vesselness', 'sigmas': '1,2'}
    """
    return {k: getattr(args, k) for k in METRIC_KEYS if hasattr(args, k)}


def _spec(args: argparse.Namespace, name: str) -> dict:
    return {"points": getattr(args, name), "file": getattr(args, f"{name}_file"), "physical": args.physical, "xyz": args.xyz}


def _report(args: argparse.Namespace, result: dict) -> int:
    for f in result["outputs"]:
        print(f"geodesia {args.command}: wrote {f}")
    return 0


def metric(args: argparse.Namespace) -> int:
    with progress_bars(args.quiet) as bar:
        return _report(args, metric_task(Path(args.input), Path(args.output), metric_options(args) | {"write": args.write}, bar))


def distance(args: argparse.Namespace) -> int:
    opts = metric_options(args) | {"max_distance": args.max_distance, "unreached": args.unreached}
    labels = None if args.labels is None else Path(args.labels)
    with progress_bars(args.quiet) as bar:
        return _report(args, distance_task(Path(args.input), Path(args.output), opts, _spec(args, "seeds"), labels, bar))


def segment(args: argparse.Namespace) -> int:
    opts = metric_options(args) | {"max_distance": args.max_distance}
    dist = None if args.distance is None else Path(args.distance)
    with progress_bars(args.quiet) as bar:
        return _report(args, segment_task(Path(args.input), Path(args.output), opts, _spec(args, "seeds"), dist, bar))


def trace(args: argparse.Namespace) -> int:
    lazy = {"read": args.lazy, "calibrate": args.calibrate, "gamma": args.gamma, "vmax": args.vmax}  # a store's
    opts = metric_options(args) | {"roi": args.roi, "snap": args.snap, "lazy": lazy}
    with progress_bars(args.quiet) as bar:
        r = trace_task(Path(args.input), Path(args.output), opts, _spec(args, "points"), bar)
    print(f"geodesia trace: {r['vertices']} vertices, length {r['length']:.6g} (physical units)")
    if "normalisation" in r:  # a zarr store: what the next trace of it needs for the same costs
        print(f"geodesia trace: lazy vesselness {r['normalisation']}")
    return _report(args, r)


def _embedding_opts(args: argparse.Namespace) -> dict:
    return {"method": args.method, "landmarks": args.landmarks, "max_iterations": args.max_iterations}


def _fit_summary(r: dict) -> str:
    """``"180 vertices, landmarks all, stress 1.2e-09"`` (and the faces dropped on reading)."""
    dropped = f" ({r['dropped_faces']} degenerate or duplicate faces dropped)" if r["dropped_faces"] else ""
    return f"{r['vertices']} vertices{dropped}, landmarks {r['landmarks'] or 'all'}, stress {r['stress']:.3g}"


def flatten(args: argparse.Namespace) -> int:
    with progress_bars(args.quiet) as bar:
        r = flatten_task(Path(args.input), Path(args.output), _embedding_opts(args), bar)
    print(f"geodesia flatten: {_fit_summary(r)}, {r['flipped']} flipped faces, {r['seconds']:.2f} s")
    return _report(args, r)


def canonical(args: argparse.Namespace) -> int:
    with progress_bars(args.quiet) as bar:
        r = canonical_task(Path(args.input), Path(args.output), _embedding_opts(args), bar)
    print(f"geodesia canonical: {_fit_summary(r)}, {r['seconds']:.2f} s")
    return _report(args, r)
