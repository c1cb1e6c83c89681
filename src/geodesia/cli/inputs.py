"""Inputs of the commands: images, metrics built from them, and point lists."""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .. import metrics
from ..grid.metric import IsotropicMetric
from ..grid.riemannian import RiemannianMetric
from ..io.images import Image, image_suffix, read_image
from ._errors import UsageError
from .values import option_errors

__all__ = ["METRIC_FLAGS", "build_metric", "integral_labels", "kind_options", "load_image", "option_flags", "parse_points", "read_points_file", "to_index"]


def _memory_bytes() -> float:
    """The machine's physical memory (inf where the platform does not say)."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return float("inf")


def load_image(path: str | Path, lazy: bool = False, lazy_tiff: bool = False, big_only: bool = False) -> Image:
    """A 2D image or 3D volume as float64 (colour pictures averaged to grey); with ``lazy``,
    a chunked store (zarr) as it is, unread (with ``big_only``, only one that would not fit
    in memory), and a TIFF too when ``lazy_tiff`` is set or its float64 copy would not fit in
    half the memory."""
    if lazy and image_suffix(Path(path)) in (".tif", ".tiff"):
        im = read_image(path, lazy=True)  # the tags only, and a view of the pages
        if lazy_tiff or 8 * int(np.prod(im.shape)) > 0.5 * _memory_bytes():
            return im
    im = read_image(path)
    need = 8 * int(np.prod(im.shape))
    fits = need <= 0.8 * _memory_bytes()
    if lazy and im.chunked and not (big_only and fits):
        return im
    if im.chunked and not fits:  # a zarr store read whole: refuse one that cannot fit before trying
        raise ValueError(
            f"{path}: {np.prod(im.shape):,.0f} voxels ({need / 2**30:.1f} GiB as float64) do not fit in memory "
            f"({_memory_bytes() / 2**30:.1f} GiB); `geodesia trace`, and `distance` and `segment` with --max-distance, "
            "read a zarr store lazily"
        )
    arr = np.asarray(im.array)
    if arr.ndim == im.ndim + 1:
        if arr.shape[-1] in (3, 4) and im.ndim == 2:
            arr = arr[..., :3].mean(axis=-1)
        else:
            raise ValueError(f"{path}: {arr.shape[-1]}-component image; geodesia needs one value per voxel")
    arr = arr.astype(np.float64)
    bad = ~np.isfinite(arr)
    if bad.any():
        first = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(f"{path}: {int(bad.sum())} non-finite voxel value(s), the first at {first}")
    return Image(arr, im.spacing, im.origin, im.direction)


#: The command line's metric flags (argparse dest names) and the option of
#: :func:`geodesia.metrics.from_name` each one sets (``--dark`` sets ``bright=False``).
METRIC_FLAGS: dict[str, str] = {
    "sigmas": "sigmas", "sigma": "sigma", "rho": "rho", "alpha": "alpha",
    "dark": "bright", "target": "target", "power": "p", "eps": "eps",
}  # fmt: skip


def build_metric(
    image: Image, opts: dict, progress: Callable[[float], None] | None = None
) -> IsotropicMetric | RiemannianMetric | metrics.LazyVesselness:
    """The metric of ``opts["kind"]`` on ``image`` (its spacing and origin kept), built by
    :func:`geodesia.metrics.from_name` from the flags of :data:`METRIC_FLAGS` that the kind
    takes (the others are the other kinds' and are left out)."""
    kind = opts.get("kind", "vesselness")
    options = kind_options(kind, opts)
    if image.chunked:  # a zarr store: the vesselness of the boxes the trace goes through
        if kind != "vesselness":
            raise UsageError(f"--kind: a chunked input (zarr, lazy TIFF) is marched with the lazy vesselness only, not {kind!r}")
        with option_errors(option_flags(kind)):
            m = metrics.vesselness(image.array, spacing=image.spacing, origin=image.origin, lazy=True,
                                   gamma=opts.get("gamma"), vmax=opts.get("vmax"), **options)  # fmt: skip
            if opts.get("calibrate"):
                m.calibrate(samples=opts["calibrate"])
            return m
    with option_errors(option_flags(kind)):  # a scale wider than the image: a usage error naming --sigmas
        return metrics.from_name(kind, image.array, spacing=image.spacing, origin=image.origin, progress=progress, **options)


def option_flags(kind: str) -> dict[str, str]:
    """The options of :func:`geodesia.metrics.from_name` for ``kind``, each with the flag
    that sets it (a kind with ``sigmas`` reports its scales' errors as ``sigma``).

    Examples
    --------
    >>> option_flags("vesselness")
    {'sigmas': '--sigmas', 'bright': '--dark', 'p': '--power', 'eps': '--eps', 'sigma': '--sigmas'}
    """
    entry = metrics.METRIC_KINDS[kind]
    flags = {name: f"--{flag}" for flag, name in METRIC_FLAGS.items() if name in entry.options}
    if "sigmas" in flags and "sigma" not in flags:
        flags["sigma"] = flags["sigmas"]
    return flags


def kind_options(kind: str, opts: dict) -> dict:
    """The options of :func:`geodesia.metrics.from_name` for ``kind``: those the flags in
    ``opts`` set (:data:`METRIC_FLAGS`), the others at the kind's defaults.

    Examples
    --------
    >>> kind_options("vesselness", {"sigmas": "1,3", "dark": True})
    {'sigmas': [1.0, 3.0], 'bright': False, 'p': 1.0, 'eps': 0.01}
    """
    entry = metrics.METRIC_KINDS.get(kind)
    if entry is None:
        raise UsageError(f"--metric: unknown kind {kind!r}; known kinds: {', '.join(metrics.METRIC_KINDS)}")
    options = dict(entry.options)
    for flag, name in METRIC_FLAGS.items():
        if name in entry.options and opts.get(flag) is not None:
            options[name] = _flag_value(flag, opts[flag])
    return options


def _flag_value(flag: str, value: object) -> object:
    """A flag's value as the option of from_name it sets."""
    if flag == "sigmas":
        return _floats(value, "--sigmas") if isinstance(value, str) else value
    if flag == "dark":
        return not value
    if flag == "target" and value not in ("max", "min") and isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            raise UsageError(f"--target: expected a number, 'max' or 'min', got {value!r}") from None
    return value


def _floats(text: str, name: str) -> list[float]:
    try:
        vals = [float(x) for x in str(text).replace(" ", "").split(",") if x]
    except ValueError:
        raise UsageError(f"{name}: expected comma-separated numbers, got {text!r}") from None
    if not vals:
        raise UsageError(f"{name}: expected at least one number")
    return vals


def parse_points(items: list[str], ndim: int, xyz: bool = False) -> np.ndarray:
    """``["12,40,33", ...]`` -> (n, ndim) array in numpy order."""
    rows = []
    for s in items:
        vals = _floats(s, "points")
        if len(vals) != ndim:
            raise UsageError(f"points: {s!r} has {len(vals)} coordinate(s); this image needs {ndim}")
        rows.append(vals[::-1] if xyz else vals)
    return np.asarray(rows, dtype=np.float64)


def read_points_file(path: str | Path, ndim: int) -> tuple[np.ndarray, np.ndarray | None, dict]:
    """Points (numpy order), optional labels and metadata ({"space", "spacing"}) of a CSV
    or JSON points file."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such points file")
    if p.suffix.lower() == ".json":
        return _read_points_json(p, ndim)
    return _read_points_csv(p, ndim)


def _read_points_json(p: Path, ndim: int) -> tuple[np.ndarray, np.ndarray | None, dict]:
    """``{"points": [...], "labels", "order", "space", "spacing"}`` or a bare list of points."""
    try:
        doc = json.loads(p.read_text(encoding="utf-8-sig"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{p}: not valid JSON ({exc.msg}, line {exc.lineno})") from None
    if isinstance(doc, list):
        doc = {"points": doc}
    if not isinstance(doc, dict) or "points" not in doc:
        raise ValueError(f'{p}: expected {{"points": [[...], ...]}} or a list of points')
    pts = np.asarray(doc["points"], dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != ndim:
        raise ValueError(f"{p}: points must be a list of {ndim}-coordinate points, got shape {pts.shape}")
    if doc.get("order") == "xyz":
        pts = pts[:, ::-1]
    labels = integral_labels(doc["labels"], f"{p}: labels") if "labels" in doc else None
    meta = {k: doc[k] for k in ("space", "spacing") if k in doc}
    return pts, labels, meta


def _read_points_csv(p: Path, ndim: int) -> tuple[np.ndarray, np.ndarray | None, dict]:
    """A header naming the axes (x, y[, z], optional label) or bare rows (coordinates in
    numpy order, then an optional label); ``#`` lines are comments."""
    with open(p, newline="", encoding="utf-8-sig") as fh:  # a spreadsheet's byte-order mark is not a column name
        rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    if not rows:
        raise ValueError(f"{p}: no points")
    header = [h.strip().lower() for h in rows[0]]
    axes = ["z", "y", "x"][-ndim:]
    if set(axes) <= set(header):
        cols = [header.index(a) for a in axes]
        lab = header.index("label") if "label" in header else None
        body = rows[1:]
    else:
        try:
            [float(x) for x in rows[0]]
        except ValueError:
            raise ValueError(f"{p}: the header {rows[0]} names no {','.join(axes)} columns") from None
        cols, lab, body = list(range(ndim)), (ndim if len(rows[0]) > ndim else None), rows
    try:
        pts = np.array([[float(r[c]) for c in cols] for r in body], dtype=np.float64)
        labels = None if lab is None else integral_labels([float(r[lab]) for r in body], f"{p}: label")
    except (ValueError, IndexError) as exc:
        if str(exc).startswith(f"{p}: "):
            raise
        raise ValueError(f"{p}: malformed row ({exc})") from None
    if len(pts) == 0:
        raise ValueError(f"{p}: no points")
    return pts, labels, {}


def integral_labels(values: object, name: str) -> np.ndarray:
    """Labels as int64, each a whole number (1.7 is an error naming ``name``, not label 1).

    Examples
    --------
    >>> integral_labels([1, 2.0, 3], "labels").tolist()
    [1, 2, 3]
    >>> integral_labels([1, 1.7], "seeds.csv: label")
    Traceback (most recent call last):
    ...
    ValueError: seeds.csv: label: 1.7 (point 2) is not a whole number; labels are integers
    """
    try:
        arr = np.asarray(values, dtype=np.float64).ravel()
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected whole numbers, got {values!r}") from None
    bad = ~np.isfinite(arr) | (arr != np.round(arr)) | (np.abs(arr) > 2**53)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name}: {arr[k]:g} (point {k + 1}) is not a whole number; labels are integers")
    return arr.astype(np.int64)


def to_index(points: np.ndarray, image: Image, physical: bool, source: str, meta: dict | None = None) -> np.ndarray:
    """Points in index coordinates of ``image``, checked to lie inside it (a point outside is
    a usage error, exit code 2)."""
    meta = meta or {}
    if "spacing" in meta:
        sp = np.asarray(meta["spacing"], dtype=float)
        if sp.shape != (image.ndim,) or not np.allclose(sp, image.spacing, rtol=1e-4):
            raise ValueError(f"{source}: made for spacing {sp.tolist()}, but the image has spacing {list(image.spacing)}")
    if meta.get("space") == "physical":
        physical = True
    idx = image.to_index(points) if physical else np.asarray(points, dtype=np.float64)
    hi = np.asarray(image.shape) - 1
    out = ~np.all((idx >= -1e-9) & (idx <= hi + 1e-9), axis=1)
    if out.any():
        k = int(np.flatnonzero(out)[0])
        raise UsageError(
            f"{source}: {int(out.sum())} point(s) outside the image of shape {image.shape}, the first "
            f"{points[k].tolist()} ({'physical' if physical else 'index'} coordinates)"
        )
    return np.clip(idx, 0, hi)
