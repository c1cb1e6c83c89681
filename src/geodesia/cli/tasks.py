"""The work behind each command, as plain functions of files and options (the batch
runner calls the same ones on dask workers). Each returns a small dict for the manifest."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..io import Image, write_image
from ._parser import UsageError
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
    from ..metrics import RiemannianMetric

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


def _march(image: Image, opts: dict, seeds: np.ndarray, progress: Progress, labels: bool):
    from .. import march

    m = build_metric(image, opts, _stage(progress, "metric"))
    md = opts.get("max_distance")
    front = march(m, seeds, labels=labels, max_distance=np.inf if md is None else float(md), progress=_stage(progress, "march"))
    return m, front


def distance_task(inp: Path, out: Path, opts: dict, seeds: dict, labels_out: Path | None = None, progress: Progress = None) -> dict:
    """Distance map (and Voronoi labels, 1-based, 0 unreached) from seed points."""
    _check_output(out)
    if labels_out is not None:
        _check_output(labels_out)
    image = load_image(inp)
    pts, _ = _points(image, seeds, "seeds")
    _, front = _march(image, opts, pts, progress, labels_out is not None)
    dist = np.where(np.isfinite(front.distance), front.distance, opts.get("unreached", -1.0)).astype(np.float32)
    write_image(out, Image(dist, image.spacing, image.origin, image.direction))
    outputs = [str(out)]
    if labels_out is not None:
        write_image(labels_out, Image((front.labels + 1).astype(np.uint16 if len(pts) < 65535 else np.int32), image.spacing, image.origin, image.direction))
        outputs.append(str(labels_out))
    return {"outputs": outputs, "reached": int(np.isfinite(front.distance).sum())}


def segment_task(inp: Path, out: Path, opts: dict, seeds: dict, distance_out: Path | None = None, progress: Progress = None) -> dict:
    """Geodesic Voronoi segmentation: each voxel takes the label of its nearest seed."""
    _check_output(out)
    if distance_out is not None:
        _check_output(distance_out)
    image = load_image(inp)
    pts, labels = _points(image, seeds, "seeds")
    if labels is None:
        labels = np.arange(1, len(pts) + 1)
    if np.any(labels <= 0):
        raise ValueError(f"{seeds.get('file') or '--seeds'}: seed labels must be >= 1 (0 is the background)")
    _, front = _march(image, opts, pts, progress, True)
    seg = np.where(front.labels >= 0, labels[np.maximum(front.labels, 0)], 0)
    dtype = np.uint8 if labels.max() < 256 else np.uint16 if labels.max() < 65536 else np.int32
    write_image(out, Image(seg.astype(dtype), image.spacing, image.origin, image.direction))
    outputs = [str(out)]
    if distance_out is not None:
        dist = np.where(np.isfinite(front.distance), front.distance, -1.0).astype(np.float32)
        write_image(distance_out, Image(dist, image.spacing, image.origin, image.direction))
        outputs.append(str(distance_out))
    return {"outputs": outputs, "labels": len(np.unique(labels))}


def trace_task(inp: Path, out: Path, opts: dict, points: dict, progress: Progress = None) -> dict:
    """Minimal path through the points; SWC/CSV/VTP in the image's physical space."""
    from .. import minimal_path
    from ..io import write_csv, write_swc, write_vtp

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
    path = minimal_path(m, pts, roi=roi, snap=opts.get("snap", 0.0))
    path = dataclasses.replace(path, grid=image.grid)  # physical space with the direction cosines
    {".swc": write_swc, ".csv": write_csv, ".vtp": write_vtp}[suffix](out, [path])
    return {"outputs": [str(out)], "length": path.length, "geodesic_length": path.geodesic_length, "vertices": len(path)}
