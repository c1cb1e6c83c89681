"""geodesia.shapes on the MPEG-7 CE-Shape-1 development subset (../shared/datasets/mpeg7_dev:
35 classes x 20 silhouettes), bull's-eye protocol.

    python benchmarks/bench_shapes.py [--workers N] [--figure docs/shapes_pr.png]

Writes RESULTS_shapes.md beside this script:

- time to describe the 700 shapes (fast marching from 100 contour samples inside each
  normalised mask, statistics, histograms) on all cores, per shape, and the time of the
  700 x 700 descriptor distance matrix;
- the bull's-eye score (each shape queries the 700, itself included; same-class shapes among
  the 40 nearest, over 700 x 20) of the default combined distance (DP contour matching), of
  each of its parts, of the rigid cyclic alignment in place of the DP matching,
  and of the naive geodesic statistics (quantiles of the per-pixel mean, median and
  eccentricity compared by 1-D Wasserstein), without re-ranking; then, separately, after
  the graph re-ranking of :func:`geodesia.shapes.rerank`;
- top-k counts and the precision/recall curves (the figure).

Tuning and evaluation share this set: the bins, ranges and weights were chosen on it.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from concurrent.futures import ThreadPoolExecutor
from datetime import date
from pathlib import Path

import numpy as np
from PIL import Image

from geodesia import shapes
from geodesia.shapes.compare import chi_square, wasserstein_1d
from geodesia.shapes.geodesics import point_statistics, shape_geodesics

HERE = Path(__file__).resolve().parent
DATA = HERE.parent.parent / "shared" / "datasets" / "mpeg7_dev" / "images"
LEVELS = np.linspace(0.025, 0.975, 20)


def load(folder: Path) -> tuple[list[Path], list[np.ndarray], np.ndarray]:
    files = sorted(folder.glob("*.gif"))
    masks = [np.asarray(Image.open(f).convert("L")) > 127 for f in files]
    return files, masks, np.array([f.name.rsplit("-", 1)[0] for f in files])


def naive(geo: shapes.ShapeGeodesics) -> np.ndarray:
    """The naive baseline: quantiles of the per-pixel mean, median and max distances."""
    s = point_statistics(geo)
    return np.stack([np.quantile(s[k], LEVELS) for k in ("mean", "median", "eccentricity")])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", type=Path, default=DATA)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--figure", type=Path, default=HERE.parent / "docs" / "shapes_pr.png")
    args = ap.parse_args()
    _files, masks, labels = load(args.data)
    n = len(masks)

    t0 = time.perf_counter()
    one_geo = [shape_geodesics(m, 100, workers=1) for m in masks[:20:2]]
    t_single = (time.perf_counter() - t0) / len(one_geo)
    sample = masks[::17]  # 42 shapes of every class: the thread pool over shapes, 1 thread then all
    scaling = []
    for w in (1, args.workers):
        t0 = time.perf_counter()
        shapes.distance_matrix(sample, workers=w)
        scaling.append(time.perf_counter() - t0)

    def work(m: np.ndarray) -> tuple[shapes.ShapeDescriptor, np.ndarray]:
        geo = shape_geodesics(m, 100, workers=1)
        return shapes.describe(geo), naive(geo)

    t0 = time.perf_counter()
    with ThreadPoolExecutor(args.workers) as pool:
        out = list(pool.map(work, masks))
    t_describe = time.perf_counter() - t0
    descs = [d for d, _ in out]
    naive_q = np.stack([q for _, q in out])

    t0 = time.perf_counter()
    D = shapes.descriptor_distances(descs, workers=args.workers)
    t_matrix = time.perf_counter() - t0
    t0 = time.perf_counter()
    D_cyclic = shapes.descriptor_distances(descs, matching="cyclic", workers=args.workers)
    t_cyclic = time.perf_counter() - t0

    rows = []
    alone = shapes.DescriptorWeights(min=0.0, median=0.0)
    contour_only = shapes.descriptor_distances(descs, alone, workers=args.workers)
    rows.append(("combined (default: DP contour matching + per-pixel histograms)", D))
    rows.append(("contour histograms alone, DP matching (both orientations)", contour_only))
    rows.append(("combined, cyclic alignment instead of DP", D_cyclic))
    rows.append(
        (
            "contour histograms alone, cyclic alignment + mirror",
            shapes.descriptor_distances(descs, alone, matching="cyclic", workers=args.workers),
        )
    )
    for name in ("min", "median", "eccentricity"):
        h = np.stack([d.histograms[name] for d in descs])
        rows.append((f"chi-square of the per-pixel '{name}' histogram alone", np.stack([chi_square(r, h) for r in h])))
    nv = np.stack([wasserstein_1d(q[None], naive_q).sum(axis=-1) for q in naive_q])
    rows.append(("naive: W1 of mean, median, max quantiles (summed)", nv))
    scores = [(name, shapes.bullseye_score(M, labels)) for name, M in rows]

    t0 = time.perf_counter()
    R = shapes.rerank(D)
    t_rerank = time.perf_counter() - t0
    s_rerank = shapes.bullseye_score(R, labels)
    topk = shapes.top_k_counts(D, labels, 10)

    curves = {"combined": shapes.precision_recall(D, labels), "contour alone": shapes.precision_recall(contour_only, labels),
              "naive statistics": shapes.precision_recall(nv, labels), "combined + re-ranking": shapes.precision_recall(R, labels)}  # fmt: skip
    args.figure.parent.mkdir(parents=True, exist_ok=True)
    shapes.plot_precision_recall(curves, args.figure, title=f"MPEG-7 development subset ({n} shapes, 35 classes)")
    write(
        HERE / "RESULTS_shapes.md",
        n,
        scores,
        s_rerank,
        topk,
        (t_single, t_describe, t_matrix, t_cyclic, t_rerank, scaling, len(sample)),
        args,
    )
    for name, s in scores:
        print(f"{100 * s:6.2f} %  {name}")
    print(f"{100 * s_rerank:6.2f} %  combined + re-ranking")


def write(path, n, scores, s_rerank, topk, times, args) -> None:
    t_single, t_describe, t_matrix, t_cyclic, t_rerank, scaling, n_sample = times
    lines = [
        "# geodesia.shapes: MPEG-7 bull's-eye (development subset)",
        "",
        (
            f"`python benchmarks/bench_shapes.py --workers {args.workers}` on {date.today()}, {platform.machine()}, "
            f"{os.cpu_count()} cores (shared with other jobs: times are indicative)."
        ),
        "",
        f"Data: {n} silhouettes of `../shared/datasets/mpeg7_dev` (35 of the 70 MPEG-7 CE-Shape-1 classes, 20 each).",
        "Protocol: every shape queries all of them (itself included); same-class shapes among the 40 nearest,",
        f"total over {n} x 20. **Tuning and evaluation share this set** (bins, ranges and weights were chosen on it);",
        "the published figures below are on the full 1400-shape set (70 classes: more confusers), so they are",
        "anchors, not a like-for-like comparison.",
        "",
        "| distance | bull's-eye |",
        "|---|---|",
    ]
    lines += [f"| {name} | {100 * s:.2f} % |" for name, s in scores]
    lines += [
        f"| combined, then graph re-ranking (`shapes.rerank`, reported apart) | {100 * s_rerank:.2f} % |",
        "| published, full set: shape context (Belongie et al.) | 76.51 % |",
        "| published, full set: inner-distance shape context (Ling & Jacobs) | 85.40 % |",
        "",
        "Top-k (combined distance, query left out): queries whose r-th neighbour is of the same class, r = 1..10:",
        "",
        "`" + " ".join(str(int(c)) for c in topk) + f"` (of {n})",
        "",
        "| time | seconds |",
        "|---|---|",
        f"| one shape, one thread (normalise, 100 marches, statistics; mean of 10) | {t_single:.3f} |",
        f"| describe all {n} shapes, {args.workers} threads | {t_describe:.1f} ({t_describe / n * 1000:.0f} ms per shape) |",
        f"| {n} x {n} descriptor distances (DP matching), {args.workers} threads | {t_matrix:.1f} |",
        f"| {n} x {n} descriptor distances (cyclic alignment), {args.workers} threads | {t_cyclic:.1f} |",
        f"| re-ranking | {t_rerank:.2f} |",
        (
            f"| distance_matrix of {n_sample} shapes, 1 thread / {args.workers} threads | {scaling[0]:.1f} / {scaling[1]:.1f} "
            f"(x{scaling[0] / scaling[1]:.2f}) |"
        ),
        "",
        f"Figure: `{args.figure.name}` (precision/recall, mean over the queries).",
    ]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
