"""Argument parsing of the ``geodesia`` command (one sub-parser per command)."""

from __future__ import annotations

import argparse
import re
from collections.abc import Sequence
from typing import Any

from .. import __version__
from ..metrics.names import METRIC_KINDS
from ..metrics.radii import DEFAULT_RADII, default_sigmas
from . import batch, commands, demo, shapes
from . import meshing as meshing_cli
from .defaults import DEFAULT_METRIC
from .inputs import METRIC_FLAGS
from .tasks import RESPONSES
from .values import at_least, nonnegative, positive, radius, roi_margin, scales

#: The --metric choices: the kinds of geodesia.metrics.from_name.
METRICS = tuple(METRIC_KINDS)


def _used_by(flag: str) -> str:
    """The kinds that take the option a flag sets, e.g. ``"gradient, edges, background"``."""
    return ", ".join(k for k, e in METRIC_KINDS.items() if METRIC_FLAGS[flag] in e.options)


def _joined(values: Sequence[float]) -> str:
    """``1,2,4`` (three significant digits)."""
    return ",".join(f"{v:.3g}" for v in values)


def _default(flag: str) -> object:
    """The table's default of the option a flag sets, when all its kinds agree (else None)."""
    values = [e.options[METRIC_FLAGS[flag]] for e in METRIC_KINDS.values() if METRIC_FLAGS[flag] in e.options]
    return values[0] if all(v == values[0] for v in values) else None


def _metric_options(p: argparse.ArgumentParser, command: str) -> None:
    """The metric flags; the default kind is the command's in DEFAULT_METRIC (batch: its task's)."""
    g = p.add_argument_group("metric")
    kinds = "; ".join(f"{k}: {e.summary}" for k, e in METRIC_KINDS.items())
    default = ", ".join(f"{k} for --task {t}" for t, k in DEFAULT_METRIC.items()) if command == "batch" else "%(default)s"
    g.add_argument("--metric", "--kind", dest="kind", choices=METRICS, default=DEFAULT_METRIC.get(command),
                   help=f"how the image becomes a metric (default: {default}); {kinds}")
    radii = ",".join(f"{r:g}" for r in DEFAULT_RADII)
    look = f"the scales of vessel radii {radii}: {_joined(default_sigmas(2))} in 2-D, {_joined(default_sigmas(3))} in 3-D"
    g.add_argument("--sigmas", type=scales, default=None, help=f"{_used_by('sigmas')} scales, physical units (default: {look})")
    g.add_argument("--sigma", type=positive, default=_default("sigma"),
                   help=f"{_used_by('sigma')} scale, physical units (default: %(default)s)")
    g.add_argument("--rho", type=positive, default=_default("rho"),
                   help=f"{_used_by('rho')} integration scale, physical units (default: %(default)s)")
    g.add_argument("--alpha", type=positive, default=_default("alpha"), help=f"{_used_by('alpha')} anisotropy (default: %(default)s)")
    g.add_argument("--dark", action="store_true",
                   help=f"{_used_by('dark')}: structures darker than the background (default: bright)")
    g.add_argument("--target", default=None, help=f"{_used_by('target')}: target intensity or 'max'/'min' (default: by --dark)")
    g.add_argument("-p", "--power", type=positive, default=_default("power"),
                   help=f"positive exponent p of the cost, {_used_by('power')} (default: %(default)s)")
    g.add_argument("--eps", type=positive, default=None, help=f"regularisation eps of the cost, {_used_by('eps')} (default: per kind)")


def _points_options(p: argparse.ArgumentParser, name: str, what: str) -> None:
    g = p.add_argument_group(name)
    g.add_argument(f"--{name}", nargs="+", action="extend", default=None, metavar="C0,C1[,C2]",
                   help=f"{what}, numpy axis order (z,y,x) unless --xyz; negative coordinates as they are (-5,64,115)")
    g.add_argument(f"--{name}-file", default=None, metavar="FILE",
                   help=f"{what} from a CSV (header x,y[,z] or z,y,x, optional label) or JSON file "
                        '({"points": [...], "space": "index"|"physical", "spacing": [...]})')
    g.add_argument("--physical", action="store_true", help="coordinates are physical (spacing, origin, direction)")
    g.add_argument("--xyz", action="store_true", help="command-line coordinates are in x,y,z order")


#: The options that take coordinate lists, and a coordinate list that starts with a minus
#: sign (argparse would read ``-5,64,115`` as an unknown option: no option looks like it).
POINT_OPTIONS = ("--points", "--seeds")
_NEGATIVE_LIST = re.compile(r"^-\.?\d")


def join_negative_points(argv: Sequence[str]) -> list[str]:
    """``argv`` with each coordinate list that starts with a minus sign and follows
    ``--points`` or ``--seeds`` written ``--points=-5,64,115`` (the options extend).

    Examples
    --------
    >>> join_negative_points(["trace", "in.nii", "--points", "1,2,3", "-5,6,7", "-o", "t.swc"])
    ['trace', 'in.nii', '--points', '1,2,3', '--points=-5,6,7', '-o', 't.swc']
    """
    out: list[str] = []
    option = None
    for k, arg in enumerate(argv):
        if arg == "--":
            return out + list(argv[k:])
        if option is not None and _NEGATIVE_LIST.match(arg):
            out.append(f"{option}={arg}")
            continue
        if arg.startswith("-"):
            option = next((o for o in POINT_OPTIONS if arg == o or arg.startswith(f"{o}=")), None)
        out.append(arg)
    return out


def _write_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--write", choices=("response", "cost"), default=None,
                   help=f"what a metric output holds: the filter's response (--kind {', '.join(RESPONSES)}: vessels bright) "
                        "or the cost the fronts travel through (low on vessels) (default: response for those kinds, else cost)")


def _mesh_commands(sub: Any, fmt: type) -> None:  # sub: what ArgumentParser.add_subparsers returns
    """``flatten`` and ``canonical``: a mesh's geodesic distances embedded in the plane or in 3-D."""
    read, write = ".off, .obj, .ply; .vtp, .vtk, .stl with pyvista", ".off, .obj; .ply, .vtp, .vtk, .stl with pyvista"
    for name, run, summary, written, example in (
        ("flatten", commands.flatten, "geodesic flattening of a triangle mesh", "the vertices at (u, v, 0) on the input's faces",
         "geodesia flatten roll.obj -o flat.obj"),
        ("canonical", commands.canonical, "bending-invariant canonical form of a triangle mesh",
         "the form's 3-D points on the input's faces", "geodesia canonical hand.off -o form.off --landmarks 600"),
    ):  # fmt: skip
        c = sub.add_parser(name, help=summary, formatter_class=fmt, epilog=f"example:\n  {example}",
                           description=f"The {summary}, by MDS of its geodesic distances.\nThe mesh must be one connected piece.")
        c.add_argument("input", help=f"triangle mesh ({read}); degenerate and duplicate faces are dropped")
        c.add_argument("-o", "--output", required=True, help=f"output mesh, {written} ({write})")
        c.add_argument("--method", choices=("smacof", "mds"), default="smacof",
                       help="SMACOF started from classical MDS (lower stress), or classical MDS alone (default: %(default)s)")
        c.add_argument("--landmarks", type=int, default=None, metavar="N",
                       help="geodesic distances from N >= 4 farthest-point landmarks (default: from every vertex on small "
                            "meshes, from landmarks on large ones)")
        c.add_argument("--max-iterations", type=int, default=300, metavar="N", help="SMACOF iterations at most (default: %(default)s)")
        c.set_defaults(run=run)


def _trace_command(sub: Any, fmt: type) -> None:  # sub: what ArgumentParser.add_subparsers returns
    t = sub.add_parser("trace", help="minimal path through points", formatter_class=fmt,
                       epilog="example:\n  geodesia trace cta.nii.gz --points 12,40,33 30,88,41 -o trace.swc")
    t.add_argument("input")
    t.add_argument("-o", "--output", required=True, help="trace file: .swc, .csv or .vtp")
    t.add_argument("--roi", type=roi_margin, default=None, help="crop margin in voxels, 'auto' or 'none' (default: auto; 16 for a zarr store)")
    t.add_argument("--snap", type=radius, default=0.0, help="snap points to the cheapest voxel within this radius (voxels)")
    _points_options(t, "points", "start, waypoints and end")
    _metric_options(t, "trace")
    z = t.add_argument_group("zarr store or big TIFF (the lazy vesselness: boxes filtered where the trace goes)")
    z.add_argument("--lazy", action="store_true",
                   help="read a TIFF lazily too (default: only one whose float64 copy would not fit in half the memory)")
    z.add_argument("--calibrate", type=at_least(0), default=0, metavar="N",
                   help="fix the normalisation from about N sample boxes spread over the store, the same for any points "
                        "(default: 0, from the first box read)")
    z.add_argument("--gamma", type=positive, default=None, help="Frangi's gamma (printed after a trace; default: as --calibrate)")
    z.add_argument("--vmax", type=positive, default=None, help="the response that maps to V = 1 (printed after a trace)")
    t.set_defaults(run=commands.trace)


def build_parser() -> argparse.ArgumentParser:
    fmt = argparse.RawDescriptionHelpFormatter
    p = argparse.ArgumentParser(
        prog="geodesia",
        formatter_class=fmt,
        description="Geodesic distances, paths and segmentations of images and volumes; flattening and canonical forms of meshes.",
        epilog="examples:\n"
        "  geodesia demo\n"
        "  geodesia trace cta.nii.gz --points 12,40,33 30,88,41 --metric vesselness --sigmas 1,2,3 -o trace.swc\n"
        "  geodesia segment mri.nii.gz --seeds-file seeds.csv -o labels.nii.gz --max-distance 40\n"
        "  geodesia batch 'scans/*.nii.gz' --task trace --points-from seeds/ -o out/ --workers 4\n"
        "  geodesia flatten roll.obj -o flat.obj",
    )
    p.add_argument("--version", action="version", version=f"geodesia {__version__}")
    p.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    d = sub.add_parser("demo", help="run the main job on the bundled sample data",
                       description="Trace vessels in the bundled 3D sample volume and segment the 2D sample image.")
    d.add_argument("-o", "--output", default="geodesia-demo", help="output folder (default: %(default)s)")
    d.set_defaults(run=demo.run)

    m = sub.add_parser("metric", help="compute a metric (cost image) or a vesselness response from an image", formatter_class=fmt,
                       epilog="examples:\n  geodesia metric cta.nii.gz -o vesselness.nii.gz --kind vesselness --sigmas 1,2,4\n"
                              "  geodesia metric cta.nii.gz -o cost.nii.gz --kind vesselness --write cost")
    m.add_argument("input", help="image file or DICOM folder")
    m.add_argument("-o", "--output", required=True,
                   help="output float image (.nii.gz, .nii, .nrrd, .mha, .tif; same geometry); structure-tensor's tensors as "
                        "a vector image (.nii.gz, .nii, .nrrd, .mha)")
    _write_option(m)
    _metric_options(m, "metric")
    m.set_defaults(run=commands.metric)

    dist = sub.add_parser("distance", help="geodesic distance map from seeds", formatter_class=fmt,
                          epilog="example:\n  geodesia distance img.tif --seeds 10,20 40,80 -o distance.tif --labels labels.tif")
    dist.add_argument("input")
    dist.add_argument("-o", "--output", required=True, help="distance image (unreached: --unreached)")
    dist.add_argument("--labels", default=None, help="also write geodesic Voronoi labels here")
    dist.add_argument("--max-distance", type=nonnegative, default=None, help="stop the front at this distance")
    dist.add_argument("--unreached", type=float, default=-1.0, help="value of unreached voxels (default: %(default)s)")
    _points_options(dist, "seeds", "seed points")
    _metric_options(dist, "distance")
    dist.set_defaults(run=commands.distance)

    _trace_command(sub, fmt)

    s = sub.add_parser("segment", help="geodesic Voronoi segmentation from labelled seeds", formatter_class=fmt,
                       epilog="example:\n  geodesia segment mri.nii.gz --seeds-file seeds.csv -o labels.nii.gz")
    s.add_argument("input")
    s.add_argument("-o", "--output", required=True, help="label image (0: background / unreached)")
    s.add_argument("--distance", default=None, help="also write the distance map here")
    s.add_argument("--max-distance", type=nonnegative, default=None, help="voxels farther from every seed stay 0")
    _points_options(s, "seeds", "seed points (a 'label' column sets their labels)")
    _metric_options(s, "segment")
    s.set_defaults(run=commands.segment)

    b = sub.add_parser("batch", help="run a task on many files in parallel (dask.distributed)", formatter_class=fmt,
                       epilog="example:\n  geodesia batch 'scans/*.nii.gz' --task trace --points-from seeds/ -o out/ --workers 2")
    b.add_argument("pattern", help="glob pattern of input files (quote it)")
    b.add_argument("--task", required=True, choices=("metric", "distance", "trace", "segment"))
    b.add_argument("-o", "--output", required=True, help="output folder (with manifest.csv and manifest.json)")
    b.add_argument("--points-from", default=None,
                   help="points/seeds: one file for all inputs, or a folder with <input stem>.csv/.json per input")
    b.add_argument("--suffix", default=None,
                   help="output suffix (default: .swc for trace; else the input's when it holds the output, .tif for "
                        "PNG/JPEG inputs, .nii.gz for DICOM)")
    b.add_argument("--workers", type=at_least(1), default=2, help="local workers (default: %(default)s)")
    b.add_argument("--scheduler", default=None, help="address of an existing dask scheduler")
    b.add_argument("--max-distance", type=nonnegative, default=None)
    b.add_argument("--physical", action="store_true", help="points files hold physical coordinates")
    _write_option(b)
    _metric_options(b, "batch")
    b.set_defaults(run=batch.run)
    _mesh_commands(sub, fmt)
    meshing_cli.add_commands(sub, fmt)
    shapes.add_command(sub, fmt)
    return p
