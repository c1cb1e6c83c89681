"""The work behind each command, as plain functions of files and options (the batch
runner calls the same ones on dask workers). Each returns a small dict for the manifest."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .. import metrics, surface
from ..eikonal import march
from ..grid.riemannian import RiemannianMetric
from ..grid.trace import minimal_path
from ..io._atomic import atomic_paths
from ..io.images import Image, image_suffix, write_image
from ..io.meshes import read_mesh, write_mesh
from ..io.polyline import write_csv, write_vtp
from ..io.swc import write_swc
from ..mesh.trimesh import TriMesh
from ._errors import UsageError
from .defaults import DEFAULT_METRIC, check_output, check_outputs, output_kind
from .inputs import build_metric, kind_options, load_image, option_flags, parse_points, read_points_file, to_index
from .values import option_errors

__all__ = ["RESPONSES", "canonical_task", "distance_task", "flatten_task", "metric_output", "metric_task", "segment_task", "trace_task"]

Progress = Callable[[str, float], None] | None


def _stage(progress: Progress, name: str) -> Callable[[float], None] | None:
    return None if progress is None else (lambda f: progress(name, f))


def _vesselness_response(image: Image, opts: dict, progress: Callable[[float], None] | None) -> np.ndarray:
    """The filter's response (vessels bright), with the options the cost would take."""
    m = kind_options("vesselness", opts)
    with option_errors(option_flags("vesselness")):  # a scale wider than the image names --sigmas
        return metrics.vesselness_filter(image.array, m["sigmas"], bright=m["bright"], spacing=image.spacing, progress=progress).response


#: The kinds whose filter has a response of its own (``geodesia metric --write response``).
RESPONSES: dict[str, Callable[[Image, dict, Callable[[float], None] | None], np.ndarray]] = {"vesselness": _vesselness_response}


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


def metric_output(kind: str, write: str | None = None) -> str:
    """What ``geodesia metric --kind KIND`` writes, ``"response"`` or ``"cost"``: ``write``,
    checked, else what the kind's name says (the response of the kinds in :data:`RESPONSES`).

    Examples
    --------
    >>> metric_output("vesselness"), metric_output("vesselness", "cost"), metric_output("gradient")
    ('response', 'cost', 'cost')
    """
    write = write or ("response" if kind in RESPONSES else "cost")
    if write not in ("response", "cost"):
        raise UsageError(f"--write: expected response or cost, got {write!r}")
    if write == "response" and kind not in RESPONSES:
        raise UsageError(f"--write response: only --kind {', '.join(RESPONSES)} has a response; {kind!r} writes its cost")
    return write


def metric_task(inp: Path, out: Path, opts: dict, progress: Progress = None) -> dict:
    """Write the metric of ``inp`` to ``out``: the filter's response (``opts["write"]``
    ``"response"``, the default of the kinds in :data:`RESPONSES`), else the cost image
    (tensor components for Riemannian kinds)."""
    kind = opts.get("kind", DEFAULT_METRIC["metric"])
    write = metric_output(kind, opts.get("write"))
    check_output(out, output_kind("metric", kind))
    image = load_image(inp)
    if write == "response":
        data = RESPONSES[kind](image, opts, _stage(progress, "metric")).astype(np.float32)
        write_image(out, Image(data, image.spacing, image.origin, image.direction))
        return {"outputs": [str(out)]}
    m = build_metric(image, opts, _stage(progress, "metric"))
    if isinstance(m, RiemannianMetric):
        d = m.ndim
        iu = np.triu_indices(d)
        data = np.ascontiguousarray(m.tensors[(..., *iu)], dtype=np.float32)  # (*shape, d(d+1)/2)
    else:
        data = m.cost.astype(np.float32)
    write_image(out, Image(data, image.spacing, image.origin, image.direction))
    return {"outputs": [str(out)]}


def _seeded_front(inp: Path, outs: list[tuple[Path | None, str, str]], opts: dict, seeds: dict, progress: Progress, labels: bool,
                  check: Callable[[np.ndarray | None, int], None] | None = None):  # fmt: skip
    """Check the outputs ((path, what it holds, its option)), load the image, read the seeds,
    ``check(seed labels, seed count)`` (before any work) and march: (image, seed labels
    from the seeds file or None, front)."""
    check_outputs(outs)
    md = opts.get("max_distance")
    image = load_image(inp, lazy=md is not None, big_only=True)  # a store too big to read: marched box by box
    pts, seed_labels = _points(image, seeds, "seeds")
    if check is not None:
        check(seed_labels, len(pts))
    m = build_metric(image, opts, _stage(progress, "metric"))
    front = march(m, pts, labels=labels, max_distance=np.inf if md is None else float(md), progress=_stage(progress, "march"))
    if front.box is not None:  # a windowed march: the outputs cover its box, placed by their origin
        lo = np.asarray(front.box[0], dtype=np.float64)
        image = Image(front.distance, image.spacing, tuple(image.grid.to_physical(lo[None])[0]), image.direction)
    return image, seed_labels, front


def _write_all(image: Image, arrays: list[tuple[Path | None, np.ndarray]]) -> list[str]:
    """Write every computed array with the image's geometry, all outputs or none: each goes
    to a temporary file next to its destination, renamed only once all are written."""
    todo = [(out, data) for out, data in arrays if out is not None]
    with atomic_paths([out for out, _ in todo], [image_suffix(out) for out, _ in todo]) as tmps:
        for tmp, (_, data) in zip(tmps, todo, strict=True):
            write_image(tmp, Image(data, image.spacing, image.origin, image.direction))
    return [str(out) for out, _ in todo]


def _label_dtype(top: int) -> type:
    return np.uint8 if top < 256 else np.uint16 if top < 65536 else np.int32


def _labels_fit(out: Path | None, option: str, top: int) -> None:
    """A PNG holds 16-bit labels at most: refused before the work, not after the first write."""
    if out is not None and image_suffix(out) == ".png" and top >= 65536:
        raise UsageError(f"{option}: {out.name} is a PNG, which holds labels up to 65535; the largest label is {top} "
                         "(use .tif or .nii.gz)")  # fmt: skip


def _distance_image(front, unreached: float) -> np.ndarray:
    return np.where(np.isfinite(front.distance), front.distance, unreached).astype(np.float32)


def distance_task(inp: Path, out: Path, opts: dict, seeds: dict, labels_out: Path | None = None, progress: Progress = None) -> dict:
    """Distance map (and Voronoi labels, 1-based, 0 unreached) from seed points."""
    outs = [(out, "float", "-o"), (labels_out, "labels", "--labels")]
    image, _, front = _seeded_front(inp, outs, opts, seeds, progress, labels_out is not None,
                                    lambda _labels, n: _labels_fit(labels_out, "--labels", n))  # fmt: skip
    arrays = [(out, _distance_image(front, opts.get("unreached", -1.0)))]
    if labels_out is not None:
        arrays.append((labels_out, (front.labels + 1).astype(_label_dtype(len(front.seeds) + 1))))
    return {"outputs": _write_all(image, arrays), "reached": int(np.isfinite(front.distance).sum())}


def _segment_labels(out: Path, source: str) -> Callable[[np.ndarray | None, int], None]:
    """The check of a segmentation's seed labels: >= 1, and held by the output's format."""

    def check(labels: np.ndarray | None, n: int) -> None:
        if labels is not None and np.any(labels <= 0):
            raise ValueError(f"{source}: seed labels must be >= 1 (0 is the background)")
        _labels_fit(out, "-o", n if labels is None else int(labels.max()))

    return check


def segment_task(inp: Path, out: Path, opts: dict, seeds: dict, distance_out: Path | None = None, progress: Progress = None) -> dict:
    """Geodesic Voronoi segmentation: each voxel takes the label of its nearest seed."""
    outs = [(out, "labels", "-o"), (distance_out, "float", "--distance")]
    check = _segment_labels(out, str(seeds.get("file") or "--seeds"))
    image, labels, front = _seeded_front(inp, outs, opts, seeds, progress, True, check)
    if labels is None:
        labels = np.arange(1, len(front.seeds) + 1)
    seg = np.where(front.labels >= 0, labels[np.maximum(front.labels, 0)], 0).astype(_label_dtype(int(labels.max())))
    arrays = [(out, seg), (distance_out, _distance_image(front, -1.0))]
    return {"outputs": _write_all(image, arrays), "labels": len(np.unique(labels))}


def trace_task(inp: Path, out: Path, opts: dict, points: dict, progress: Progress = None) -> dict:
    """Minimal path through the points; SWC/CSV/VTP in the image's physical space."""
    check_output(out, "trace")  # before any work: VTP needs pyvista
    suffix = out.suffix.lower()
    lazy = opts.get("lazy", {})
    # a zarr store (or a big or --lazy TIFF) stays on disk: the metric is computed where the trace goes
    image = load_image(inp, lazy=True, lazy_tiff=bool(lazy.get("read")))
    pts, _ = _points(image, points, "points")
    if len(pts) < 2:
        raise UsageError("--points: a trace needs at least 2 points")
    if not image.chunked and any(lazy.values()):  # --lazy, --calibrate N > 0, --gamma, --vmax
        raise UsageError("--lazy, --calibrate, --gamma, --vmax: for a zarr store or a TIFF only (an image in memory is "
                         "normalised whole)")  # fmt: skip
    m = build_metric(image, opts | lazy, _stage(progress, "metric"))
    roi = opts.get("roi")
    if image.chunked and roi == "none":
        raise UsageError("--roi none: a zarr store is traced box by box; give a margin or 'auto'")
    if roi is None:  # a zarr store: minimal_path's margin for windowed metrics (16 voxels, grown as needed)
        roi = None if image.chunked else "auto"
    else:
        roi = None if roi == "none" else roi if roi == "auto" else float(roi)
    path = minimal_path(m, pts, roi=roi, snap=opts.get("snap", 0.0), progress=_stage(progress, "trace"))
    path = dataclasses.replace(path, grid=image.grid)  # physical space with the direction cosines
    {".swc": write_swc, ".csv": write_csv, ".vtp": write_vtp}[suffix](out, [path])
    result = {"outputs": [str(out)], "length": path.length, "geodesic_length": path.geodesic_length, "vertices": len(path)}
    if image.chunked:
        result["normalisation"] = f"--gamma {m.gamma!r} --vmax {m.vmax!r}" if m.gamma else f"--vmax {m.vmax!r}"
    return result


def _embedding_options(opts: dict) -> dict:
    """The options of surface.flatten and surface.canonical_form, checked before any work."""
    method, landmarks, iterations = opts.get("method", "smacof"), opts.get("landmarks"), opts.get("max_iterations", 300)
    if method not in ("smacof", "mds"):
        raise UsageError(f"--method: expected smacof or mds, got {method!r}")
    if landmarks is not None and landmarks < 4:
        raise UsageError(f"--landmarks: expected at least 4 landmarks, got {landmarks}")
    if iterations < 1:
        raise UsageError(f"--max-iterations: expected at least 1, got {iterations}")
    return {"method": method, "n_landmarks": landmarks, "max_iterations": iterations}


def _connected_mesh(inp: Path, options: dict) -> TriMesh:
    """The mesh of ``inp`` (degenerate and duplicate faces dropped), checked to be one piece
    with at least as many vertices as landmarks."""
    mesh = read_mesh(inp, repair=True)
    landmarks = options["n_landmarks"]
    if landmarks is not None and landmarks > mesh.n_vertices:
        raise UsageError(f"--landmarks: {landmarks} landmarks, but {inp.name} has only {mesh.n_vertices} vertices")
    pieces = int(mesh.components.max()) + 1
    if pieces > 1:
        raise ValueError(f"{inp}: mesh not connected ({pieces} separate pieces); it needs to be one connected surface")
    return mesh


def _mesh_stages(progress: Progress) -> Callable[[str, int, int], None] | None:
    """``progress(stage, fraction)`` as the ``progress(stage, done, total)`` of the embeddings."""
    return None if progress is None else (lambda stage, done, total: progress(stage, done / total if total else 1.0))


def _write_form(out: Path, make: Callable[[], TriMesh], what: str) -> None:
    """Write the mesh ``make()`` builds from an embedding (a clear error if a face collapsed)."""
    try:
        form = make()
    except ValueError as exc:  # a face collapsed to zero area in the embedding
        raise ValueError(f"{out}: not written, the {what} has {str(exc).split(';')[0].removeprefix('faces: ')}") from None
    write_mesh(out, form)


def _summary(out: Path, mesh: TriMesh, fit: object, t0: float) -> dict:
    return {"outputs": [str(out)], "vertices": mesh.n_vertices, "dropped_faces": len(mesh.dropped_faces),
            "landmarks": None if fit.landmarks is None else len(fit.landmarks), "stress": float(fit.stress),
            "seconds": time.perf_counter() - t0}  # fmt: skip


def flatten_task(inp: Path, out: Path, opts: dict, progress: Progress = None) -> dict:
    """Geodesic flattening of a triangle mesh, written as the vertices at (u, v, 0) on its faces."""
    t0 = time.perf_counter()
    check_output(out, "mesh")
    options = _embedding_options(opts)
    mesh = _connected_mesh(inp, options)
    f = surface.flatten(mesh, progress=_mesh_stages(progress), **options)
    _write_form(out, lambda: TriMesh(np.column_stack([f.uv, np.zeros(len(f.uv))]), mesh.faces), "flattening")
    return _summary(out, mesh, f, t0) | {"flipped": int(f.distortion.n_flipped)}


def canonical_task(inp: Path, out: Path, opts: dict, progress: Progress = None) -> dict:
    """The bending-invariant canonical form of a triangle mesh, written on its faces."""
    t0 = time.perf_counter()
    check_output(out, "mesh")
    options = _embedding_options(opts)
    mesh = _connected_mesh(inp, options)
    form = surface.canonical_form(mesh, progress=_mesh_stages(progress), **options)
    _write_form(out, form.as_mesh, "canonical form")
    return _summary(out, mesh, form, t0)
