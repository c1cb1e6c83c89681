"""The ``geodesia`` command line.

    geodesia demo [-o DIR]      distance map of the bundled sample image

Exit codes: 0 success, 1 processing error, 2 usage error.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

__all__ = ["main"]


def _demo(args: argparse.Namespace) -> int:
    from PIL import Image

    from . import march
    from .data import load_sample, sample_path
    from .viz import distance_picture

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    image = load_sample("vessels2d")
    from scipy.ndimage import gaussian_filter

    # bright tubes are cheap to travel along: cost = 1 / (eps + smoothed intensity^2)
    cost = 1.0 / (0.02 + gaussian_filter(image, 1.0) ** 2)
    seeds = np.array([[40.0, 2.0], [250.0, 128.0]])
    t0 = time.perf_counter()
    front = march(cost, seeds, labels=True)
    elapsed = time.perf_counter() - t0
    np.save(out / "distance.npy", front.distance)
    np.save(out / "labels.npy", front.labels)
    Image.fromarray(distance_picture(front.distance, image)).save(out / "distance.png")
    print(f"geodesia demo: sample image {sample_path('vessels2d').name} {image.shape}, "
          f"{len(seeds)} seeds, fast marching order {front.order} in {elapsed * 1e3:.1f} ms")
    for name in ("distance.npy", "labels.npy", "distance.png"):
        print(f"  wrote {out / name}")
    return 0


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="geodesia",
        description="Geodesic distances, paths and segmentations of images and volumes.",
        epilog="example: geodesia demo -o geodesia-demo",
    )
    p.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = p.add_subparsers(dest="command", required=True)
    d = sub.add_parser("demo", help="run the main job on the bundled sample data",
                       description="Distance map and geodesic Voronoi labels of the bundled sample image.")
    d.add_argument("-o", "--output", default="geodesia-demo", help="output folder (default: %(default)s)")
    d.set_defaults(run=_demo)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``geodesia`` command."""
    args = _parser().parse_args(argv)
    try:
        return args.run(args)
    except Exception as exc:  # one-line message unless --debug
        if args.debug:
            raise
        print(f"geodesia {args.command}: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
