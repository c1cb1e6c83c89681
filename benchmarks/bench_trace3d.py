#!/usr/bin/env python
"""3D vessel trace on a 256^3 synthetic vessel tree: time and accuracy, side by side.

    python benchmarks/bench_trace3d.py [--size 256] [--repeat 1] [--out benchmarks/RESULTS_trace3d.md]

All tracers get the same cost image (geodesia's multiscale vesselness cost, computed once
and timed separately) and the same two endpoints on the trunk's true centreline, about 200
voxels apart:

* geodesia ``minimal_path`` (fast marching stopped at the target + sub-voxel backtracking),
  on the whole grid and cropped (``roi="auto"``);
* scikit-image ``route_through_array`` (MCP on the 26-neighbour graph, geometric costs);
* SimpleITK ``FastMarchingImageFilter`` (speed = 1 / cost) followed by an ITK-style
  gradient descent on the arrival time (normalised gradient, 0.5-voxel steps);
* ITK ``SpeedFunctionToPathFilter`` (itk-minimalpathextraction), if it imports.

Accuracy against the known centreline: mean and max distance of the path's samples (in
voxels), the share of samples inside the tube, and the path length relative to the true
one. Each tracer runs in a fresh subprocess (so memory readings and caches do not mix).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
TAG = "TRACE-RESULT "

WORKER = r"""
import json, sys, time, resource
import numpy as np
method, folder, repeat = sys.argv[1], sys.argv[2], int(sys.argv[3])
cost = np.load(folder + "/cost.npy", mmap_mode=None)
a, b = np.load(folder + "/ends.npy")
ai, bi = tuple(int(x) for x in np.rint(a)), tuple(int(x) for x in np.rint(b))

def trace():
    if method.startswith("geodesia"):
        import geodesia
        roi = "auto" if method.endswith("roi") else None
        return geodesia.minimal_path(cost, [a, b], roi=roi).points
    if method == "skimage":
        from skimage.graph import route_through_array
        path, _ = route_through_array(cost, ai, bi, fully_connected=True, geometric=True)
        return np.asarray(path, dtype=float)
    if method == "simpleitk":
        import SimpleITK as sitk
        from scipy.ndimage import map_coordinates
        speed = sitk.GetImageFromArray(1.0 / cost)
        fm = sitk.FastMarchingImageFilter()
        fm.SetTrialPoints([bi[::-1]])  # SimpleITK points are (x, y, z)
        fm.SetStoppingValue(1e30)
        t = sitk.GetArrayFromImage(fm.Execute(speed))
        t = np.minimum(t, 1e30)
        g = np.stack(np.gradient(t))
        p, pts = np.asarray(a, float), [np.asarray(a, float)]
        for _ in range(20 * sum(cost.shape)):
            if np.linalg.norm(p - b) < 1.0:
                break
            v = np.array([map_coordinates(gk, p[:, None], order=1)[0] for gk in g])
            n = np.linalg.norm(v)
            if not n > 0:
                break
            p = p - 0.5 * v / n
            pts.append(p.copy())
        pts.append(np.asarray(b, float))
        return np.asarray(pts)
    if method == "itk":
        import itk
        img = itk.image_from_array((1.0 / cost).astype(np.float32))
        f = itk.SpeedFunctionToPathFilter[type(img), itk.PolyLineParametricPath[3]].New(Input=img)
        info = itk.SpeedFunctionPathInformation[itk.Point[itk.D, 3]].New()
        info.SetStartPoint(itk.Point[itk.D, 3](list(map(float, bi[::-1]))))
        info.SetEndPoint(itk.Point[itk.D, 3](list(map(float, ai[::-1]))))
        f.AddPathInformation(info)
        f.SetTerminationValue(2.0)
        opt = itk.RegularStepGradientDescentOptimizer.New()
        opt.SetMaximumStepLength(1.0)
        opt.SetMinimumStepLength(0.5)
        opt.SetRelaxationFactor(0.999)
        opt.SetNumberOfIterations(40000)
        f.SetOptimizer(opt)
        f.Update()
        path = f.GetOutput(0)
        verts = path.GetVertexList()
        return np.array([[verts.GetElement(i)[k] for k in (2, 1, 0)] for i in range(verts.Size())], float)
    raise SystemExit("unknown method " + method)

times = []
for _ in range(repeat):
    t0 = time.perf_counter()
    pts = trace()
    times.append(time.perf_counter() - t0)
np.save(folder + f"/path_{method}.npy", pts)
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print("TRACE-RESULT " + json.dumps({"method": method, "time": float(np.median(times)), "rss_mb": rss}))
"""

LABELS = {
    "geodesia": "geodesia minimal_path (whole grid)",
    "geodesia-roi": "geodesia minimal_path, roi='auto'",
    "skimage": "scikit-image route_through_array (MCP)",
    "simpleitk": "SimpleITK FastMarching + gradient descent",
    "itk": "ITK SpeedFunctionToPathFilter",
}


def prepare(folder: Path, size: int, seed: int) -> dict:
    """Volume, metric (timed), endpoints and truth, cached in ``folder``."""
    import time

    import geodesia
    from geodesia.data import synthetic_vessel_tree

    tree = synthetic_vessel_tree((size,) * 3, (1.0, 1.0, 1.0), n_branches=6, radius=(2.0, 5.0), seed=seed)
    t0 = time.perf_counter()
    metric = geodesia.metrics.vesselness(tree.image, sigmas=(1.5, 2.5, 4.0), bright=True)
    t_metric = time.perf_counter() - t0
    trunk = tree.centerlines[0]
    ia, ib = int(0.1 * len(trunk)), int(0.9 * len(trunk))
    a, b = np.rint(trunk[ia]), np.rint(trunk[ib])
    np.save(folder / "cost.npy", metric.cost)
    np.save(folder / "ends.npy", np.stack([a, b]))
    np.save(folder / "truth.npy", trunk[ia : ib + 1])
    np.save(folder / "mask.npy", tree.mask)
    true_len = float(np.linalg.norm(np.diff(trunk[ia : ib + 1], axis=0), axis=1).sum())
    return {"metric_time": t_metric, "true_length": true_len, "ends": [a.tolist(), b.tolist()]}


def score(folder: Path, method: str) -> dict:
    from scipy.spatial import cKDTree

    pts = np.load(folder / f"path_{method}.npy")
    truth = np.load(folder / "truth.npy")
    mask = np.load(folder / "mask.npy")
    dense = np.concatenate([np.linspace(p, q, 20, endpoint=False) for p, q in zip(truth[:-1], truth[1:])] + [truth[-1:]])
    d, _ = cKDTree(dense).query(pts)
    idx = np.clip(np.rint(pts).astype(int), 0, np.array(mask.shape) - 1)
    inside = mask[tuple(idx.T)].mean()
    length = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
    return {"mean_dist": float(d.mean()), "max_dist": float(d.max()), "inside": float(inside), "length": length}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--methods", default="geodesia,geodesia-roi,skimage,simpleitk,itk")
    ap.add_argument("--out", default=str(HERE / "RESULTS_trace3d.md"))
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        print(f"preparing a {args.size}^3 vessel tree and its vesselness cost ...", flush=True)
        prep = prepare(folder, args.size, args.seed)
        rows = []
        for method in args.methods.split(","):
            print(f"  {method} ...", flush=True)
            env = dict(os.environ, OMP_NUM_THREADS="1", ITK_GLOBAL_DEFAULT_NUMBER_OF_THREADS="1")
            r = subprocess.run([sys.executable, "-c", WORKER, method, tmp, str(args.repeat)], capture_output=True, text=True, env=env)
            line = next((s for s in r.stdout.splitlines() if s.startswith(TAG)), None)
            if line is None:
                err = (r.stderr.strip().splitlines() or ["no output"])[-1]
                print(f"    failed: {err}")
                rows.append({"method": method, "error": err})
                continue
            res = json.loads(line[len(TAG):])
            res.update(score(folder, method))
            rows.append(res)
            print(f"    {res['time']:.2f} s, mean distance {res['mean_dist']:.2f} voxels", flush=True)
    base = next((r["time"] for r in rows if r.get("method") == "geodesia" and "time" in r), None)
    lines = [
        f"# 3D trace on a {args.size}^3 vessel tree",
        "",
        f"Run {dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M} UTC on {platform.node()} "
        f"({os.cpu_count()} cores, one thread per tracer), `python benchmarks/bench_trace3d.py --size {args.size}`.",
        f"Endpoints {prep['ends']} (index coordinates) on the trunk, true centreline length "
        f"{prep['true_length']:.1f} voxels. Metric (geodesia vesselness, 3 scales, not in the times "
        f"below): {prep['metric_time']:.2f} s.",
        "",
        "| tracer | time (s) | time / geodesia | mean / max distance to the true centreline (voxels) | samples inside the tube | length / true |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        if "error" in r:
            lines.append(f"| {LABELS.get(r['method'], r['method'])} | failed: {r['error']} | | | | |")
            continue
        ratio = f"{r['time'] / base:.2f}" if base else ""
        lines.append(
            f"| {LABELS.get(r['method'], r['method'])} | {r['time']:.2f} | {ratio} | {r['mean_dist']:.2f} / {r['max_dist']:.2f} "
            f"| {100 * r['inside']:.1f} % | {r['length'] / prep['true_length']:.3f} |"
        )
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
