#!/usr/bin/env python
"""Minimal paths on real fundus photographs (HRF), scored against the manual vessel masks.

    python benchmarks/validate_hrf.py [--pairs 40] [--out benchmarks/RESULTS_hrf.md] [--figure docs/hrf_trace.png]

Protocol (issue "Image metrics and minimal paths"): skeletonise the manual mask; pick
endpoint pairs on the skeleton 30-300 px apart along it (random, fixed seed), each pair's
reference being the skeleton path between them; trace with geodesia on the green channel
(the vesselness cost with the library's defaults, ``METRIC_KINDS["vesselness"]``, dark
vessels, cropped to the pair's box plus a margin) and score

* the share of the path's samples (every pixel of length) inside the manual mask, and
  within 2 px of it (the thin vessels of 01_dr are annotated narrower than the dark band
  seen in the photograph, and off its centre by a few pixels in places: see the figure);
* the path length over the reference length. The reference is the 8-connected skeleton
  path, whose staircase overestimates lengths; it is smoothed (moving average over 7
  pixels) before measuring. Both the raw and the smoothed ratios are reported.

Needs ``../shared/datasets/hrf_subset`` and scikit-image.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
HRF = ROOT.parent / "shared" / "datasets" / "hrf_subset"
IMAGES = ("01_h", "01_dr")
TOLERANCE = 2.0  # px


@dataclass
class Case:
    image: np.ndarray  # green channel in [0, 1]
    vessels: np.ndarray  # manual mask
    skeleton: np.ndarray
    gap: np.ndarray  # distance (px) to the manual mask


def load(name: str) -> Case:
    from PIL import Image
    from skimage.morphology import skeletonize

    img = next(p for p in (HRF / "images").iterdir() if p.stem == name)
    with Image.open(img) as im:
        green = np.asarray(im, dtype=np.float64)[..., 1] / 255.0
    with Image.open(HRF / "manual1" / f"{name}.tif") as im:
        vessels = np.asarray(im.convert("L")) > 127
    from scipy.ndimage import distance_transform_edt

    return Case(green, vessels, skeletonize(vessels), distance_transform_edt(~vessels))


def _graph(skeleton: np.ndarray):
    from scipy.sparse import coo_matrix

    idx = -np.ones(skeleton.shape, dtype=np.int64)
    ys, xs = np.nonzero(skeleton)
    idx[ys, xs] = np.arange(len(ys))
    rows, cols, w = [], [], []
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        y2, x2 = ys + dy, xs + dx
        ok = (y2 >= 0) & (y2 < skeleton.shape[0]) & (x2 >= 0) & (x2 < skeleton.shape[1])
        j = np.full(len(ys), -1)
        j[ok] = idx[y2[ok], x2[ok]]
        keep = j >= 0
        rows.append(np.flatnonzero(keep))
        cols.append(j[keep])
        w.append(np.full(keep.sum(), np.hypot(dy, dx)))
    r, c, ww = np.concatenate(rows), np.concatenate(cols), np.concatenate(w)
    g = coo_matrix((np.concatenate([ww, ww]), (np.concatenate([r, c]), np.concatenate([c, r]))), shape=(len(ys),) * 2)
    return g.tocsr(), np.stack([ys, xs], 1)


def pairs(case: Case, n: int, seed: int = 0, lo: float = 30.0, hi: float = 300.0) -> list[np.ndarray]:
    """``n`` skeleton paths (pixel polylines) whose length along the skeleton is in [lo, hi]."""
    from scipy.sparse.csgraph import dijkstra

    g, pix = _graph(case.skeleton)
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        a = int(rng.integers(len(pix)))
        dist, pred = dijkstra(g, indices=a, limit=hi, return_predecessors=True)
        cand = np.flatnonzero((dist >= lo) & (dist <= hi))
        if len(cand) == 0:
            continue
        b = int(rng.choice(cand))
        chain = [b]
        while chain[-1] != a:
            chain.append(int(pred[chain[-1]]))
        out.append(pix[chain[::-1]].astype(np.float64))
    return out


def smooth_length(poly: np.ndarray, window: int = 7) -> float:
    if len(poly) > window:
        k = np.ones(window) / window
        inner = np.stack([np.convolve(poly[:, j], k, mode="valid") for j in range(2)], 1)
        poly = np.vstack([poly[:1], inner, poly[-1:]])
    return float(np.linalg.norm(np.diff(poly, axis=0), axis=1).sum())


def trace(case: Case, ref: np.ndarray, margin: int = 40):
    """Trace between the ends of ``ref`` on a crop; returns (path points in image
    coordinates, share inside the mask, length ratio raw, length ratio smoothed)."""
    import geodesia

    lo = np.maximum(ref.min(0).astype(int) - margin, 0)
    hi = np.minimum(ref.max(0).astype(int) + margin + 1, case.image.shape)
    crop = case.image[lo[0] : hi[0], lo[1] : hi[1]]
    metric = geodesia.metrics.from_name("vesselness", crop, bright=False)  # the defaults of the CLI and the plugin
    path = geodesia.minimal_path(metric, [ref[0] - lo, ref[-1] - lo]).resample(1.0)
    pts = path.points + lo
    ij = np.rint(pts).astype(int)
    inside = float(case.vessels[ij[:, 0], ij[:, 1]].mean())
    near = float((case.gap[ij[:, 0], ij[:, 1]] <= TOLERANCE).mean())
    raw = float(np.linalg.norm(np.diff(ref, axis=0), axis=1).sum())
    return pts, inside, near, path.length / raw, path.length / smooth_length(ref)


def evaluate_image(name: str, n_pairs: int, seed: int = 0) -> np.ndarray:
    """Per pair: share inside the mask, share within TOLERANCE, length ratios raw and smoothed."""
    case = load(name)
    return np.array([trace(case, ref)[1:] for ref in pairs(case, n_pairs, seed)])


def evaluate(n_pairs: int, seed: int = 0) -> dict:
    results = {}
    for name in IMAGES:
        t0 = time.perf_counter()
        rows = evaluate_image(name, n_pairs, seed)
        results[name] = (rows, time.perf_counter() - t0)
    return results


def figure(out: Path, seed: int = 0) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    case = load(IMAGES[0])
    refs = pairs(case, 300, seed)
    starts = np.array([r[0] for r in refs])
    crowd = [(np.abs(starts - s).max(1) < 350).sum() for s in starts]
    centre = starts[int(np.argmax(crowd))]
    refs = [r for r in refs if np.all(np.abs(r - centre) < 400)][:15]  # one neighbourhood
    lo = np.min([r.min(0) for r in refs], axis=0) - 60
    hi = np.max([r.max(0) for r in refs], axis=0) + 60
    fig, ax = plt.subplots(1, 2, figsize=(13, 5))
    ax[0].imshow(case.image, cmap="gray")
    ax[1].imshow(case.vessels, cmap="gray")
    for ref in refs:
        pts, inside, _, _, _ = trace(case, ref)
        for a in ax:
            a.plot(pts[:, 1], pts[:, 0], "-", lw=1.5, color="tab:red" if inside < 0.95 else "tab:orange")
            a.plot(pts[[0, -1], 1], pts[[0, -1], 0], "o", ms=3, color="tab:cyan")
    for a, title in zip(
        ax,
        ["HRF 01_h, green channel: geodesia traces (orange: >= 95 % in the mask, red: less)", "manual vessel mask"],
        strict=True,
    ):
        a.set_title(title)
        a.set_xlim(lo[1], hi[1])
        a.set_ylim(hi[0], lo[0])
        a.axis("off")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)


def main(argv=None) -> int:
    from geodesia.metrics import METRIC_KINDS, default_sigmas

    d = {**METRIC_KINDS["vesselness"].options, "sigmas": default_sigmas(2)}
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "RESULTS_hrf.md"))
    ap.add_argument("--figure", default=str(ROOT / "docs" / "hrf_trace.png"))
    args = ap.parse_args(argv)
    if not HRF.is_dir():
        raise SystemExit(f"needs {HRF}")
    res = evaluate(args.pairs, args.seed)
    lines = [
        "# Minimal paths on HRF fundus images against the manual vessel masks",
        "",
        (
            f"`python benchmarks/validate_hrf.py --pairs {args.pairs} --seed {args.seed}`: endpoint pairs on the skeleton "
            f"of the manual mask, 30-300 px apart along it; vesselness cost with the library's defaults (sigmas {tuple(d['sigmas'])} px, "
            f"p={d['p']:g}, eps={d['eps']:g}, dark vessels) on the green channel, cropped to the pair's box + 40 px."
        ),
        "",
        "| image | pairs | samples inside the mask: mean (min) | within 2 px of the mask: mean (min) | length / skeleton length (8-connected) | length / smoothed skeleton length: mean (min, max) | pairs within 10 % (smoothed) | time |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, (rows, t) in res.items():
        ins, near, raw, sm = rows.T
        lines.append(
            f"| {name} | {len(rows)} | {100 * ins.mean():.1f} % ({100 * ins.min():.1f} %) "
            f"| {100 * near.mean():.1f} % ({100 * near.min():.1f} %) | {raw.mean():.3f} "
            f"| {sm.mean():.3f} ({sm.min():.3f}, {sm.max():.3f}) | {int((np.abs(sm - 1) <= 0.1).sum())}/{len(rows)} | {t:.1f} s |"
        )
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    if args.figure:
        figure(Path(args.figure), args.seed)
        print(f"wrote {args.figure}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
