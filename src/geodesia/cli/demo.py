"""``geodesia demo``: the main jobs on the bundled samples, with the files they write."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from .. import metrics
from ..data import load_sample, load_vessel_tree
from ..eikonal import march
from ..grid.trace import minimal_path
from ..io.polyline import write_csv
from ..io.swc import write_swc
from ..viz import distance_picture


def run(args: argparse.Namespace) -> int:
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    written = []

    # 1. vessel tracing in the 3D sample (64 x 96 x 96, voxels 1.5 x 1 x 1 mm)
    tree = load_vessel_tree()
    t0 = time.perf_counter()
    cost = metrics.vesselness(tree.image, sigmas=(1.5, 2.5, 3.5, 5.0), bright=True, spacing=tree.spacing)
    t_metric = time.perf_counter() - t0
    trunk = tree.centerlines[0]
    clicks = [[trunk[5], trunk[len(trunk) // 2], trunk[-5]]]
    for b in range(1, len(tree.centerlines)):
        parent, at = tree.parents[b]
        clicks.append([tree.centerlines[parent][at], tree.centerlines[b][-3]])
    t0 = time.perf_counter()
    paths = [minimal_path(cost, c, roi="auto") for c in clicks]
    t_trace = time.perf_counter() - t0
    write_swc(out / "trace.swc", paths)
    write_csv(out / "trace.csv", paths)
    mip = (255 * np.clip(tree.image.max(axis=0), 0, 1)).astype(np.uint8)
    pic = Image.fromarray(mip).convert("RGB").resize((mip.shape[1] * 4, mip.shape[0] * 4))
    draw = ImageDraw.Draw(pic)
    for p in paths:
        draw.line([(4 * x + 2, 4 * y + 2) for _, y, x in p.points], fill=(255, 80, 40), width=3)
    pic.save(out / "trace.png")
    written += ["trace.swc", "trace.csv", "trace.png"]
    print(f"geodesia demo: traced {len(paths)} vessels ({sum(p.length for p in paths):.0f} mm) in the 3D sample "
          f"{tree.image.shape}: vesselness {t_metric:.2f} s, {sum(len(c) - 1 for c in clicks)} legs {t_trace * 1e3:.0f} ms")

    # 2. geodesic distance and Voronoi regions on the 2D sample image
    image = load_sample("vessels2d")
    cost2 = metrics.vesselness(image, sigmas=(1, 2, 3), bright=True)
    seeds = np.array([[40.0, 2.0], [250.0, 128.0]])
    t0 = time.perf_counter()
    front = march(cost2, seeds, labels=True)
    elapsed = time.perf_counter() - t0
    np.save(out / "distance.npy", front.distance)
    np.save(out / "labels.npy", front.labels)
    Image.fromarray(distance_picture(front.distance, image)).save(out / "distance.png")
    written += ["distance.npy", "labels.npy", "distance.png"]
    print(f"geodesia demo: 2D sample {image.shape}, {len(seeds)} seeds, fast marching in {elapsed * 1e3:.1f} ms")
    for name in written:
        print(f"  wrote {out / name}")
    return 0
