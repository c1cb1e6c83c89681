"""``geodesia shapes DIR --out scores.csv``: retrieval of a folder of binary silhouettes by
geodesic statistics (:mod:`geodesia.shapes`).

Every image of the folder (PNG, GIF, BMP, TIFF, JPEG; pixels above half the maximum are
the shape) queries all of them. The class of a file is its name up to the last ``-`` or
``_`` (``bone-3.gif`` -> ``bone``), as in MPEG-7. The CSV has one row per file: its
class, its nearest shapes, and, when every class has the same size ``m``, how many of its
``2 m`` nearest share its class (the bull's-eye protocol); the score is printed.
"""

from __future__ import annotations

import argparse
import csv
import re
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from .. import shapes
from ._errors import UsageError
from ._progress import progress_bars

__all__ = ["add_command", "class_of", "run"]

SUFFIXES = (".png", ".gif", ".bmp", ".tif", ".tiff", ".jpg", ".jpeg")


def class_of(name: str) -> str:
    """The class in a file name: the stem up to its last ``-`` or ``_``.

    Examples
    --------
    >>> class_of("device0-13.gif"), class_of("cat_2.png"), class_of("single.png")
    ('device0', 'cat', 'single')
    """
    stem = Path(name).stem
    return re.split(r"[-_](?=[^-_]*$)", stem)[0]


def add_command(sub: Any, fmt: type) -> None:  # sub: what ArgumentParser.add_subparsers returns
    """Register ``shapes`` on the sub-parsers."""
    c = sub.add_parser("shapes", help="retrieval of binary silhouettes by geodesic statistics", formatter_class=fmt,
                       description=__doc__.split("\n\n")[1],
                       epilog="example:\n  geodesia shapes mpeg7/ --out scores.csv --matrix D.npy")  # fmt: skip
    c.add_argument("folder", help="folder of silhouette images")
    c.add_argument("--out", "-o", required=True, help="CSV of the retrieval: one row per file")
    c.add_argument("--matrix", default=None, help="also save the distance matrix (.npy, files in sorted order)")
    c.add_argument("--sources", type=int, default=100, help="contour samples per shape (default: %(default)s)")
    c.add_argument("--neighbours", type=int, default=5, help="nearest shapes listed per row (default: %(default)s)")
    c.add_argument(
        "--matching",
        choices=("dp", "cyclic"),
        default="dp",
        help="contour matching: order-preserving DP, or the faster rigid cyclic alignment (default: %(default)s)",
    )
    c.add_argument("--workers", type=int, default=None, help="threads (default: all cores)")
    c.add_argument("--rerank", action="store_true", help="re-rank by kNN-graph diffusion (shapes.rerank)")
    c.set_defaults(run=run)


def _load(folder: Path) -> tuple[list[Path], list[np.ndarray]]:
    if not folder.is_dir():
        raise UsageError(f"{folder}: not a folder")
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in SUFFIXES)
    if len(files) < 2:
        raise UsageError(f"{folder}: fewer than 2 images ({', '.join(SUFFIXES)})")
    masks = []
    for f in files:
        try:
            a = np.asarray(Image.open(f).convert("L"), dtype=np.float64)
        except OSError as exc:
            raise OSError(f"{f}: cannot read the image ({exc})") from None
        if a.max() <= 0:
            raise ValueError(f"{f}: the image is empty (no shape pixel)")
        masks.append(a > 0.5 * a.max())
    return files, masks


def run(args: argparse.Namespace) -> int:
    if args.sources < 8:
        raise UsageError(f"--sources: expected at least 8, got {args.sources}")
    if args.neighbours < 1:
        raise UsageError(f"--neighbours: expected at least 1, got {args.neighbours}")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: expected at least 1, got {args.workers}")
    files, masks = _load(Path(args.folder))
    n = len(files)
    with progress_bars(args.quiet) as bar:
        step = None if bar is None else (lambda done, total: bar("shapes", done / total))
        D = shapes.distance_matrix(masks, n_sources=args.sources, matching=args.matching, workers=args.workers, progress=step)
    if args.rerank:
        D = shapes.rerank(D, k=min(8, n - 1))
    labels = np.array([class_of(f.name) for f in files])
    _, counts = np.unique(labels, return_counts=True)
    top = 2 * int(counts[0]) if len(set(counts.tolist())) == 1 and counts[0] > 1 else None
    order = np.argsort(np.where(np.eye(n, dtype=bool), -np.inf, D), axis=1, kind="stable")
    k = min(args.neighbours, n - 1)
    with open(args.out, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["file", "class", *(f"nearest_{i + 1}" for i in range(k)), *(["bullseye_hits"] if top else [])])
        for i, f in enumerate(files):
            hits = [int((labels[order[i, : min(top, n)]] == labels[i]).sum())] if top else []
            w.writerow([f.name, labels[i], *(files[j].name for j in order[i, 1 : k + 1]), *hits])
    if args.matrix:
        np.save(args.matrix, D)
    if top:
        score = shapes.bullseye_score(D, labels, top=min(top, n))
        print(f"geodesia shapes: {n} shapes, {len(counts)} classes, bull's-eye {100 * score:.2f} % (top {min(top, n)})")
    else:
        print(f"geodesia shapes: {n} shapes, {len(counts)} classes of different sizes (no bull's-eye score)")
    print(f"geodesia shapes: wrote {args.out}")
    return 0
