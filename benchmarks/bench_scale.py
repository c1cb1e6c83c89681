"""Tracing in a volume bigger than memory (issue 22): a synthetic vessel tree in a
2048 x 2048 x 1024 uint8 OME-Zarr store, written chunk by chunk, then the first trace of a
150-voxel arc from a cold start (a fresh interpreter: imports, opening the store, the lazy
vesselness of the boxes the trace goes through, the march), its peak RSS, and the same
trace on an in-memory crop around the arc (equal paths expected).

    python benchmarks/bench_scale.py [--store /tmp/geodesia-big.zarr] [--runs 3]

Writes benchmarks/RESULTS_scale.md. The store (a few hundred MB: chunks away from the tree
are never written) is kept for reruns; ``--rebuild`` writes it again.
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

SHAPE = (1024, 2048, 2048)  # z, y, x: 4 G voxels of uint8
CHUNK = 64
MARCH_DISTANCE = 40.0  # the march: travel time from the arc's start (the cost is about 1 per voxel on a vessel)
SIGMAS = (1.4142, 2.1213, 2.8284)  # vessel radii 2, 3, 4 voxels (RADIUS_FACTOR sqrt(2) in 3-D)
HERE = Path(__file__).resolve().parent


def tree_segments(seed: int = 0) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """A trunk across x (a smooth wave in y and z) and branches off it: (a, b, radius)."""
    rng = np.random.default_rng(seed)
    x = np.linspace(40, SHAPE[2] - 40, 121)
    trunk = np.c_[SHAPE[0] / 2 + 120 * np.sin(x / 400), SHAPE[1] / 2 + 300 * np.sin(x / 700 + 1), x]
    segs = [(trunk[i], trunk[i + 1], 4.0) for i in range(len(trunk) - 1)]
    for _ in range(40):
        p = trunk[rng.integers(5, len(trunk) - 5)].copy()
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        r = 3.0
        for _ in range(rng.integers(8, 20)):
            d = d + 0.3 * rng.normal(size=3)
            d /= np.linalg.norm(d)
            q = np.clip(p + 30 * d, 20, np.array(SHAPE) - 21)
            segs.append((p, q, r))
            p, r = q, max(2.0, r - 0.08)
    return segs


def _chunk_block(key: tuple[int, ...], segs: list, rng: np.random.Generator) -> np.ndarray:
    lo = np.array(key) * CHUNK
    hi = np.minimum(lo + CHUNK, SHAPE)
    grid = np.stack(np.meshgrid(*[np.arange(a, b, dtype=np.float32) for a, b in zip(lo, hi)], indexing="ij"), -1)
    val = np.zeros(grid.shape[:-1], np.float32)
    for a, b, r in segs:
        ab = (b - a).astype(np.float32)
        t = np.clip(((grid - a.astype(np.float32)) @ ab) / float(ab @ ab), 0, 1)
        d2 = np.sum((grid - (a.astype(np.float32) + t[..., None] * ab)) ** 2, axis=-1)
        np.maximum(val, 200 * np.exp(-d2 / (2 * (r / 1.4) ** 2)), out=val)
    val += rng.normal(0, 6, val.shape).astype(np.float32)  # noise in the chunks that hold vessels
    return np.clip(val + 20, 0, 255).astype(np.uint8)


def write_store(path: Path, segs: list) -> dict:
    """Write the tree chunk by chunk: each chunk that a segment's capsule touches."""
    from geodesia.io.chunked import write_zarr

    touched: dict[tuple[int, ...], list] = {}
    for a, b, r in segs:
        reach = r * 3 + 2
        lo = np.floor((np.minimum(a, b) - reach) / CHUNK).astype(int)
        hi = np.floor((np.maximum(a, b) + reach) / CHUNK).astype(int)
        for k in np.ndindex(*(hi - lo + 1)):
            touched.setdefault(tuple(int(v) for v in lo + k), []).append((a, b, r))
    rng = np.random.default_rng(1)
    t = time.perf_counter()

    def blocks():
        for i, (key, ss) in enumerate(sorted(touched.items())):
            lo = np.array(key) * CHUNK
            box = tuple(slice(int(a), int(min(a + CHUNK, n))) for a, n in zip(lo, SHAPE))
            if i % 200 == 0:
                print(f"  chunk {i}/{len(touched)}", file=sys.stderr)
            yield box, _chunk_block(key, ss, rng)

    write_zarr(path, blocks(), shape=SHAPE, dtype=np.uint8, chunks=CHUNK, spacing=(1.0, 1.0, 1.0))
    size = sum(f.stat().st_size for f in path.rglob("*") if f.is_file())
    return {"chunks_written": len(touched), "seconds": time.perf_counter() - t, "bytes": size}


def arc_points(segs: list) -> list[list[float]]:
    """Two trunk points 150 voxels apart (along the trunk) in the middle of the volume."""
    trunk = np.array([s[0] for s in segs[:120]])
    steps = np.r_[0, np.cumsum(np.linalg.norm(np.diff(trunk, axis=0), axis=1))]
    i = int(np.searchsorted(steps, steps[-1] / 2))
    j = int(np.searchsorted(steps, steps[i] + 150))
    return [np.round(trunk[i]).tolist(), np.round(trunk[j]).tolist()]


CHILD = r"""
import json, resource, sys, time
t0 = time.perf_counter()
import numpy as np, zarr
import geodesia
from geodesia.io import read_image
from geodesia.metrics import vesselness
store, pts, sigmas = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3])
t1 = time.perf_counter()
im = read_image(store)
lazy = vesselness(im.array, sigmas, spacing=im.spacing, lazy=True)
path = geodesia.minimal_path(lazy, pts)
t2 = time.perf_counter()
out = {"total_s": t2 - t0, "import_s": t1 - t0, "trace_s": t2 - t1, "rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
       "computed": lazy.computed, "gamma": lazy.gamma, "vmax": lazy.vmax, "points": path.points.tolist(), "length": path.length}
print(json.dumps(out))
"""


CHILD_MARCH = r"""
import json, resource, sys, time
t0 = time.perf_counter()
import numpy as np
import geodesia
from geodesia.io import read_image
from geodesia.metrics import vesselness
store, pts, sigmas, dmax = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3]), float(sys.argv[4])
im = read_image(store)
lazy = vesselness(im.array, sigmas, spacing=im.spacing, lazy=True)
t1 = time.perf_counter()
lazy.calibrate()
t2 = time.perf_counter()
front = geodesia.march(lazy, [pts[0]], max_distance=dmax)
t3 = time.perf_counter()
out = {"calibrate_s": t2 - t1, "march_s": t3 - t2, "total_s": t3 - t0, "rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
       "box": front.box, "accepted": front.accepted, "computed": lazy.computed, "stop": front.stop}
print(json.dumps(out))
"""


def cold_march(store: Path, pts: list, dmax: float) -> dict:
    r = subprocess.run([sys.executable, "-c", CHILD_MARCH, str(store), json.dumps(pts), json.dumps(SIGMAS), str(dmax)],
                       capture_output=True, text=True, check=True, timeout=600)  # fmt: skip
    return json.loads(r.stdout.strip().splitlines()[-1])


def cold_trace(store: Path, pts: list) -> dict:
    r = subprocess.run([sys.executable, "-c", CHILD, str(store), json.dumps(pts), json.dumps(SIGMAS)],
                       capture_output=True, text=True, check=True, timeout=600)  # fmt: skip
    return json.loads(r.stdout.strip().splitlines()[-1])


def crop_trace(store: Path, pts: list, cold: dict) -> dict:
    """The same trace on an in-memory crop: the arc's box, 64 voxels and twice the filter's halo
    around it."""
    import zarr

    import geodesia
    from geodesia.metrics import LazyVesselness, vesselness

    arr = zarr.open(str(store), mode="r")["0"]
    halo = LazyVesselness(np.zeros((8, 8, 8)), SIGMAS).halo
    p = np.array(pts)
    lo = np.maximum(np.floor(p.min(0) - 64 - 2 * halo).astype(int), 0)
    hi = np.minimum(np.ceil(p.max(0) + 64 + 2 * halo).astype(int), SHAPE)
    crop = np.asarray(arr[tuple(slice(int(a), int(b)) for a, b in zip(lo, hi))])
    t = time.perf_counter()
    m = vesselness(crop, SIGMAS, gamma=cold["gamma"], vmax=cold["vmax"])
    path = geodesia.minimal_path(m, p - lo, roi=16)
    dt = time.perf_counter() - t
    lazy_pts = np.array(cold["points"])
    dev = float(np.abs(path.points + lo - lazy_pts).max()) if path.points.shape == lazy_pts.shape else float("inf")
    same = dev < 1e-9  # the same vertices up to the rounding of the two offsets (crop vs window origin)
    return {"crop_shape": crop.shape, "crop_s": dt, "equal": same, "max_dev": dev, "vertices": len(path.points)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--store", default="/tmp/geodesia-big.zarr")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--rebuild", action="store_true")
    args = ap.parse_args()
    store = Path(args.store)
    segs = tree_segments()
    made = None
    if args.rebuild and store.exists():
        import shutil

        shutil.rmtree(store)
    if not store.exists():
        made = write_store(store, segs)
        print("store", made, file=sys.stderr)
    pts = arc_points(segs)
    runs = [cold_trace(store, pts) for _ in range(args.runs)]
    for r in runs:
        print({k: v for k, v in r.items() if k != "points"}, file=sys.stderr)
    # the children before the in-memory crop: a child's ru_maxrss starts from its parent's
    # resident size when it was spawned (Linux keeps it across exec), and the crop is large
    marches = [cold_march(store, pts, MARCH_DISTANCE) for _ in range(args.runs)]
    for r in marches:
        print(r, file=sys.stderr)
    crop = crop_trace(store, pts, runs[0])
    print(crop, file=sys.stderr)
    mm = {k: float(np.median([r[k] for r in marches])) for k in ("calibrate_s", "march_s", "total_s", "rss_mib")}
    box = np.array(marches[0]["box"])
    med = {k: float(np.median([r[k] for r in runs])) for k in ("total_s", "import_s", "trace_s", "rss_mib")}
    totals = ", ".join(f"{r['total_s']:.2f}" for r in runs)
    rss = ", ".join(f"{r['rss_mib']:.0f}" for r in runs)
    lines = [
        "# Tracing in a volume bigger than memory",
        "",
        f"`python benchmarks/bench_scale.py --runs {args.runs}` on {time.strftime('%Y-%m-%d')}, {platform.machine()}, "
        "2 cores (a shared machine: times are indicative).",
        "",
        f"Store: a synthetic vessel tree (a trunk across x and 40 branches, radii 2-4 voxels) in a {SHAPE[0]} x {SHAPE[1]} x "
        f"{SHAPE[2]} uint8 OME-Zarr ({np.prod(SHAPE) / 2**30:.0f} GiB of voxels), chunks {CHUNK}^3, written chunk by chunk"
        + (f" ({made['chunks_written']} chunks, {made['bytes'] / 2**20:.0f} MiB on disk, {made['seconds']:.0f} s)." if made else "."),
        f"Trace: points {pts[0]} -> {pts[1]} (150 voxels along the trunk), `vesselness(..., lazy=True)` with sigmas {list(SIGMAS)} "
        "(radii 2-4), `minimal_path` with its windowed default (a 16-voxel margin, grown while the path touches it).",
        "",
        f"| cold start (fresh interpreter), median of {args.runs} | value | target |",
        "|---|---|---|",
        f"| total: imports + open + filter the boxes + march + backtrack | {med['total_s']:.2f} s | < 5 s |",
        f"| of which imports | {med['import_s']:.2f} s | |",
        f"| peak RSS | {med['rss_mib']:.0f} MiB | < 2048 MiB |",
        f"| voxels filtered (halo excluded) | {runs[0]['computed']:,} ({runs[0]['computed'] / np.prod(SHAPE):.2e} of the volume) | |",
        "",
        f"Every run: total {totals} s; RSS {rss} MiB.",
        "",
        f"In-memory crop {tuple(int(n) for n in crop['crop_shape'])} around the arc (the lazy metric's gamma and vmax, `roi=16`): "
        f"paths {'equal' if crop['equal'] else 'NOT equal'} ({crop['vertices']} vertices, largest difference {crop['max_dev']:.2g} voxels, "
        "the rounding of the two origins); "
        f"filtering the crop and tracing took {crop['crop_s']:.2f} s.",
        "",
        f"`geodesia.march(lazy, [start], max_distance={MARCH_DISTANCE:g})` from the arc's start after `lazy.calibrate()` (8 boxes "
        f"of 64^3 spread over the volume: gamma and vmax independent of where one marches), cold start, median of {args.runs}; "
        "the box grows until the front stops inside it:",
        "",
        "| march on the windowed metric | value |",
        "|---|---|",
        f"| calibrate (8 boxes) | {mm['calibrate_s']:.2f} s |",
        f"| march (filter the boxes + fast marching, regrown boxes included) | {mm['march_s']:.2f} s |",
        f"| total from a cold start, imports included | {mm['total_s']:.2f} s |",
        f"| peak RSS | {mm['rss_mib']:.0f} MiB |",
        f"| final box | {tuple(int(n) for n in box[1] - box[0])} voxels ({np.prod(box[1] - box[0]) / np.prod(SHAPE):.1e} of the "
        f"volume), {marches[0]['accepted']:,} points accepted, stop: {marches[0]['stop']} |",
        f"| voxels filtered | {marches[0]['computed']:,} |",
    ]
    (HERE / "RESULTS_scale.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
