"""``geodesia mesh``, ``geodesia compress`` and ``geodesia decompress``: anisotropic meshes of
grey images and the mesh image codec (:mod:`geodesia.meshing`).

A colour image is read as its luminance (Pillow's ``L``); 16-bit and float images keep
their values (the codec stores their range).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from .. import meshing
from ..io import read_image, write_image, write_mesh
from ._errors import UsageError
from ._progress import progress_bars
from .values import at_least

__all__ = ["add_commands", "compress", "decompress", "mesh"]


def add_commands(sub: Any, fmt: type) -> None:  # sub: what ArgumentParser.add_subparsers returns
    """Register ``mesh``, ``compress`` and ``decompress`` on the sub-parsers.

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_commands(p.add_subparsers(), argparse.HelpFormatter)
    >>> p.parse_args(["compress", "in.png", "-o", "out.gtri"]).bpp
    0.1
    """
    m = sub.add_parser("mesh", help="anisotropic triangle mesh of a grey image (L2-optimal P1 values)", formatter_class=fmt,
                       description="Farthest-point samples under the image's sizing field, geodesic Delaunay triangles\n"
                                   "conformed to the image square, the L2-optimal piecewise linear fit.",
                       epilog="example:\n  geodesia mesh cameraman.png --vertices 2000 -o mesh.ply")  # fmt: skip
    m.add_argument("input", help="grey image (PNG, TIFF, JPEG, ...)")
    m.add_argument("-o", "--output", required=True, help="mesh (.off, .obj; .ply, .vtp with pyvista): x = column, y = row")
    m.add_argument("--vertices", type=int, default=1000, metavar="N", help="vertex count (default: %(default)s)")
    m.add_argument("--lift", type=float, default=0.0, metavar="S",
                   help="z = S * value (the height field; default 0: a flat mesh)")  # fmt: skip
    m.add_argument("--optimize", type=at_least(0), default=0, metavar="K",
                   help="rounds of vertex relocation with L2 edge flips (default: %(default)s)")  # fmt: skip
    m.add_argument("--render", default=None, metavar="PATH", help="also write the P1 approximation as an image")
    m.set_defaults(run=mesh)
    c = sub.add_parser("compress", help="compress a grey image with the mesh codec", formatter_class=fmt,
                       description="The mesh codec of geodesia.meshing (format v2, docs/meshing.md).",
                       epilog="example:\n  geodesia compress cameraman.png --bpp 0.1 -o out.gtri")  # fmt: skip
    c.add_argument("input", help="grey image")
    c.add_argument("-o", "--output", required=True, help="the stream (.gtri)")
    c.add_argument("--bpp", type=float, default=0.1, help="target rate in bits per pixel (default: %(default)s)")
    c.add_argument("--optimize", type=at_least(0), default=20, metavar="K",
                   help="rounds of vertex relocation (default: %(default)s; 0 is faster and codes the samples as placed)")  # fmt: skip
    c.set_defaults(run=compress)
    d = sub.add_parser("decompress", help="decode a mesh codec stream to an image", formatter_class=fmt,
                       epilog="example:\n  geodesia decompress out.gtri -o back.png")  # fmt: skip
    d.add_argument("input", help="a stream of geodesia compress")
    d.add_argument("-o", "--output", required=True, help="image (.png for 8-bit streams; .tif keeps float values)")
    d.set_defaults(run=decompress)


def _grey(path: str) -> np.ndarray:
    a = read_image(path).array
    if a.ndim == 3 and a.shape[-1] in (3, 4):  # colour: ITU-R 601 luminance, as Pillow's "L"
        a = np.clip(np.round(a[..., :3].astype(np.float64) @ [0.299, 0.587, 0.114]), 0, 255).astype(np.uint8)
    if a.ndim != 2:
        raise UsageError(f"{path}: expected a 2-D grey or colour image, got shape {a.shape}")
    return a


def mesh(args: argparse.Namespace) -> int:
    """Run ``geodesia mesh``.

    Examples
    --------
    >>> mesh(argparse.Namespace(vertices=2))
    Traceback (most recent call last):
    ...
    geodesia.cli._errors.UsageError: --vertices: expected at least 4, got 2
    """
    if args.vertices < 4:
        raise UsageError(f"--vertices: expected at least 4, got {args.vertices}")
    img = _grey(args.input)
    if args.vertices > img.size:
        raise UsageError(f"--vertices: {args.vertices} exceeds the image's {img.size} pixels")
    m = meshing.mesh_image(img.astype(np.float64), args.vertices, optimize=args.optimize)
    write_mesh(args.output, m.lift(args.lift))
    if args.render:
        write_image(args.render, np.clip(np.round(m.render()), 0, 255).astype(np.uint8) if img.dtype == np.uint8 else m.render())
    print(
        f"geodesia mesh: {m.n_vertices} vertices, {m.n_faces} triangles, PSNR {m.psnr(img, _peak(img)):.2f} dB; wrote {args.output}"
    )
    return 0


def _peak(img: np.ndarray) -> float:
    return 255.0 if img.dtype == np.uint8 else float(np.ptp(img)) or 1.0


def compress(args: argparse.Namespace) -> int:
    """Run ``geodesia compress``.

    Examples
    --------
    >>> compress(argparse.Namespace(bpp=0.0))
    Traceback (most recent call last):
    ...
    geodesia.cli._errors.UsageError: --bpp: expected a rate > 0, got 0.0
    """
    if not args.bpp > 0:
        raise UsageError(f"--bpp: expected a rate > 0, got {args.bpp}")
    img = _grey(args.input)
    with progress_bars(getattr(args, "quiet", False)) as bar:
        data = meshing.compress(img, args.bpp, optimize=args.optimize, progress=None if bar is None else (lambda f: bar("compress", f)))
    Path(args.output).write_bytes(data)
    back = meshing.decompress(data)
    print(f"geodesia compress: {len(data)} bytes, {8 * len(data) / img.size:.4f} bpp, "
          f"PSNR {meshing.psnr(back, img, _peak(img)):.2f} dB; wrote {args.output}")  # fmt: skip
    return 0


def decompress(args: argparse.Namespace) -> int:
    """Run ``geodesia decompress``.

    Examples
    --------
    >>> decompress(argparse.Namespace(input="missing.gtri", output="x.png"))
    Traceback (most recent call last):
    ...
    FileNotFoundError: [Errno 2] No such file or directory: 'missing.gtri'
    """
    data = Path(args.input).read_bytes()
    img = meshing.decompress(data)
    if img.dtype != np.uint8 and Path(args.output).suffix.lower() == ".png":
        raise UsageError(f"{args.output}: the stream holds float values; write a .tif")
    write_image(args.output, img)
    print(f"geodesia decompress: {img.shape[0]} x {img.shape[1]}; wrote {args.output}")
    return 0
