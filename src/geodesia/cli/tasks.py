"""The work behind each command, as plain functions of files and options (the batch
runner calls the same ones on dask workers). Each returns a small dict for the manifest."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..eikonal import march
from ..grid.riemannian import RiemannianMetric
from ..grid.trace import minimal_path
from ..io.images import Image, write_image
from ..io.polyline import write_csv, write_vtp
from ..io.swc import write_swc
from ._errors import UsageError
from .inputs import build_metric, load_image, parse_points, read_points_file, to_index

__all__ = ["TRACE_SUFFIXES", "distance_task", "metric_task", "segment_task", "trace_task"]

Progress = Callable[[str, float], None] | None
TRACE_SUFFIXES = (".swc", ".csv", ".vtp")


def _stage(progress: Progress, name: str) -> Callable[[float], None] | None:
    return None if progress is None else (lambda f: progress(name, f))


def _check_output(out: Path) -> None:
    if not out.parent.is_dir():
        raise FileNotFoundError(f"{out}: the output folder {out.parent} does not exist")


def _points(image: Image, spec: dict, what: str) -> tuple[np.ndarray, np.ndarray | None]:
    """Points (index coordinates) and labels from a spec {"points", "file", "physical", "xyz"}."""
    if spec.get("points") and spec.get("file"):
        raise UsageError(f"--{what} and --{what}-file: give one or the other")
    if spec.get("points"):
        pts, labels, meta, source = parse_points(spec["points"], image.ndim, spec.get("xyz", False)), None, {}, f"--{what}"
    elif spec.get("file"):
        pts, labels, meta = read_points_file(spec["file"], image.ndim)
        source = str(spec["file"])
    else:
        raise UsageError(f"--{what} or --{what}-file is required")
    return to_index(pts, image, spec.get("physical", False), source, meta), labels


def metric_task(inp: Path, out: Path, opts: dict, progress: Progress = None) -> dict:
    """Write the metric of ``inp`` to ``out`` (cost image, or tensor components)."""
    _check_output(out)
    image = load_image(inp)
    m = build_metric(image, opts, _stage(progress, "metric"))
    if isinstance(m, RiemannianMetric):
        d = m.ndim
        iu = np.triu_indices(d)
        data = np.ascontiguousarray(m.tensors[(..., *iu)], dtype=np.float32)  # (*shape, d(d+1)/2)
    else:
        data = m.cost.astype(np.float32)
    write_image(out, Image(data, image.spacing, image.origin, image.direction))
    return {"outputs": [str(out)]}


def _seeded_front(inp: Path, outs: list[Path | None], opts: dict, seeds: dict, progress: Progress, labels: bool):
    """Check the outputs, load the image, read the seeds and march: (image, seed labels
    from the seeds file or None, front)."""
    for out in outs:
        if out is not None:
            _check_output(out)
    image = load_image(inp)
    pts, seed_labels = _points(image, seeds, "seeds")
    m = build_metric(image, opts, _stage(progress, "metric"))
    md = opts.get("max_distance")
    front = march(m, pts, labels=labels, max_distance=np.inf if md is None else float(md), progress=_stage(progress, "march"))
    return image, seed_labels, front


def _write_all(image: Image, arrays: list[tuple[Path | None, np.ndarray]]) -> list[str]:
    """Write every computed array with the image's geometry (after all are computed)."""
    done = []
    for out, data in arrays:
        if out is not None:
            write_image(out, Image(data, image.spacing, image.origin, image.direction))
            done.append(str(out))
    return done


def _label_dtype(top: int) -> type:
    return np.uint8 if top < 256 else np.uint16 if top < 65536 else np.int32


def _distance_image(front, unreached: float) -> np.ndarray:
    return np.where(np.isfinite(front.distance), front.distance, unreached).astype(np.float32)


def distance_task(inp: Path, out: Path, opts: dict, seeds: dict, labels_out: Path | None = None, progress: Progress = None) -> dict:
    """Distance map (and Voronoi labels, 1-based, 0 unreached) from seed points."""
    image, _, front = _seeded_front(inp, [out, labels_out], opts, seeds, progress, labels_out is not None)
    arrays = [(out, _distance_image(front, opts.get("unreached", -1.0)))]
    if labels_out is not None:
        arrays.append((labels_out, (front.labels + 1).astype(_label_dtype(len(front.seeds) + 1))))
    return {"outputs": _write_all(image, arrays), "reached": int(np.isfinite(front.distance).sum())}


def segment_task(inp: Path, out: Path, opts: dict, seeds: dict, distance_out: Path | None = None, progress: Progress = None) -> dict:
    """Geodesic Voronoi segmentation: each voxel takes the label of its nearest seed."""
    image, labels, front = _seeded_front(inp, [out, distance_out], opts, seeds, progress, True)
    if labels is None:
        labels = np.arange(1, len(front.seeds) + 1)
    if np.any(labels <= 0):
        raise ValueError(f"{seeds.get('file') or '--seeds'}: seed labels must be >= 1 (0 is the background)")
    seg = np.where(front.labels >= 0, labels[np.maximum(front.labels, 0)], 0).astype(_label_dtype(int(labels.max())))
    arrays = [(out, seg), (distance_out, _distance_image(front, -1.0))]
    return {"outputs": _write_all(image, arrays), "labels": len(np.unique(labels))}


def trace_task(inp: Path, out: Path, opts: dict, points: dict, progress: Progress = None) -> dict:
    """Minimal path through the points; SWC/CSV/VTP in the image's physical space."""
    _check_output(out)
    suffix = out.suffix.lower()
    if suffix not in TRACE_SUFFIXES:
        raise UsageError(f"-o: a trace is written as {', '.join(TRACE_SUFFIXES)}, got {out.name!r}")
    image = load_image(inp)
    pts, _ = _points(image, points, "points")
    if len(pts) < 2:
        raise UsageError("--points: a trace needs at least 2 points")
    m = build_metric(image, opts, _stage(progress, "metric"))
    roi = opts.get("roi", "auto")
    roi = None if roi in (None, "none") else roi if roi == "auto" else float(roi)
    path = minimal_path(m, pts, roi=roi, snap=opts.get("snap", 0.0), progress=_stage(progress, "trace"))
    path = dataclasses.replace(path, grid=image.grid)  # physical space with the direction cosines
    {".swc": write_swc, ".csv": write_csv, ".vtp": write_vtp}[suffix](out, [path])
    return {"outputs": [str(out)], "length": path.length, "geodesic_length": path.geodesic_length, "vertices": len(path)}
