"""The commands' defaults in one table: the metric each task builds, what it writes, and
the file formats that hold each output.

``geodesia batch --task T`` takes the defaults of ``geodesia T``, so one job gives the same
numbers either way, and every output's format (with the package it needs) is checked
before any work starts.
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path

from ..io.images import image_suffix
from ..metrics.names import METRIC_KINDS
from ._errors import UsageError

__all__ = ["DEFAULT_METRIC", "EXTRAS", "FORMATS", "TASK_OUTPUT", "batch_suffix", "check_output", "check_outputs", "output_kind"]

#: The metric kind each command builds when ``--metric`` is not given.
DEFAULT_METRIC: dict[str, str] = {"metric": "vesselness", "distance": "intensity", "trace": "vesselness", "segment": "gradient"}

_ITK = (".nii.gz", ".nii", ".nrrd", ".mha")
#: The kinds of output, each with the suffixes of the formats that hold it.
FORMATS: dict[str, tuple[str, ...]] = {
    "float": (*_ITK, ".tif", ".tiff"),  # costs, responses, distance maps (float32, geometry kept)
    "vector": _ITK,  # a Riemannian metric's tensor components per voxel
    "labels": (*_ITK, ".tif", ".tiff", ".png"),  # integer labels (PNG: 8 or 16 bits, no geometry)
    "trace": (".swc", ".csv", ".vtp"),
    "mesh": (".off", ".obj", ".ply", ".vtp", ".vtk", ".stl"),
}
_WHAT = {"float": "a float image", "vector": "a vector image", "labels": "a label image", "trace": "a trace", "mesh": "a mesh"}

#: The output kind of each task's main output (``-o``); a Riemannian metric is a vector image.
TASK_OUTPUT: dict[str, str] = {"metric": "float", "distance": "float", "segment": "labels", "trace": "trace"}

#: Output formats that need an optional package: suffix -> the package (import and pip name).
EXTRAS: dict[str, str] = {".vtp": "pyvista", ".ply": "pyvista", ".vtk": "pyvista", ".stl": "pyvista"}

_PICTURES = (".png", ".jpg", ".jpeg", ".bmp", ".gif", ".pgm", ".ppm")


def check_output(out: Path, holds: str, option: str = "-o") -> None:
    """Check, before any work, that ``out`` can be written: its folder exists, its format
    holds ``holds`` data (a key of :data:`FORMATS`) and the package it needs is installed.

    Raises
    ------
    FileNotFoundError
        The output folder does not exist.
    UsageError
        The suffix names no format that holds the data (exit code 2).
    ImportError
        The format needs a package that is not installed (the message says what to install).

    Examples
    --------
    >>> check_output(Path("distance.png"), "float")
    Traceback (most recent call last):
    ...
    geodesia.cli._errors.UsageError: -o: a float image is written as .nii.gz, .nii, .nrrd, .mha, .tif, .tiff, got 'distance.png'
    """
    if not out.parent.is_dir():
        raise FileNotFoundError(f"{out}: the output folder {out.parent} does not exist")
    if out.is_dir():
        raise UsageError(f"{option}: {out} is a folder; give a file name")
    if not os.access(out.parent, os.W_OK | os.X_OK):
        raise PermissionError(f"{out}: the output folder {out.parent} is not writable")
    suffix = image_suffix(out)
    if suffix not in FORMATS[holds]:
        raise UsageError(f"{option}: {_WHAT[holds]} is written as {', '.join(FORMATS[holds])}, got {out.name!r}")
    need = EXTRAS.get(suffix)
    if need is not None and importlib.util.find_spec(need) is None:
        plain = [s for s in FORMATS[holds] if s not in EXTRAS]
        raise ImportError(f"{out}: writing {suffix} needs {need} (pip install {need}); {', '.join(plain)} need nothing")


def check_outputs(outs: list[tuple[Path | None, str, str]]) -> None:
    """:func:`check_output` on each ``(path, what it holds, its option)`` given (None: not
    asked for), and no two the same file (one would be lost).

    Examples
    --------
    >>> check_outputs([(Path("d.tif"), "float", "-o"), (Path("./d.tif"), "labels", "--labels")])
    Traceback (most recent call last):
    ...
    geodesia.cli._errors.UsageError: --labels: the same file as -o (d.tif); each output needs its own
    """
    seen: dict[str, str] = {}
    for out, holds, option in outs:
        if out is None:
            continue
        check_output(out, holds, option)
        key = os.path.normcase(os.path.realpath(out))
        if key in seen:
            raise UsageError(f"{option}: the same file as {seen[key]} ({out}); each output needs its own")
        seen[key] = option


def output_kind(task: str, kind: str | None = None) -> str:
    """What the main output of ``task`` holds (a key of :data:`FORMATS`) with the metric
    ``kind``: the task's entry of :data:`TASK_OUTPUT`, ``"vector"`` for a Riemannian metric.

    Examples
    --------
    >>> output_kind("metric", "structure-tensor"), output_kind("distance", "structure-tensor")
    ('vector', 'float')
    """
    entry = METRIC_KINDS.get(kind or DEFAULT_METRIC.get(task, ""))
    return "vector" if task == "metric" and entry is not None and entry.riemannian else TASK_OUTPUT[task]


def batch_suffix(holds: str, inp: Path, suffix: str | None = None) -> str:
    """The suffix of a batch output that holds ``holds`` (see :func:`output_kind`):
    ``suffix`` when given (checked), else ``.swc`` for traces, the input's when its format
    holds the output, ``.tif`` for pictures (PNG, JPEG: a distance map is float) and
    ``.nii.gz`` otherwise (DICOM, vector images).

    Examples
    --------
    >>> batch_suffix("float", Path("fundus.png")), batch_suffix("labels", Path("ct.nii.gz"))
    ('.tif', '.nii.gz')
    """
    if suffix is not None:
        if not suffix.startswith("."):
            suffix = f".{suffix}"
        if suffix.lower() not in FORMATS[holds]:
            raise UsageError(f"--suffix: the outputs are {_WHAT[holds].removeprefix('a ')}s, written as {', '.join(FORMATS[holds])}; got {suffix!r}")
        return suffix.lower()
    if holds == "trace":
        return ".swc"
    own = image_suffix(inp)
    if own in FORMATS[holds]:
        return own
    return ".tif" if own in _PICTURES and ".tif" in FORMATS[holds] else ".nii.gz"
