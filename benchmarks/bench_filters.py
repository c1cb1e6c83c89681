#!/usr/bin/env python
"""Multiscale Hessian vesselness at memory speed (issue 22): geodesia's native core against
the scipy.ndimage path it replaced, SimpleITK and scikit-image, in one run.

    python benchmarks/bench_filters.py [--repeat 5] [--big 512] [--out benchmarks/RESULTS_filters.md]

Case: the 160^3 synthetic vessel tree of ``geodesia.data.synthetic_vessel_tree`` (spacing 1,
seed 3, as benchmarks/bench_astar.py), 3 scales (1, 2, 4), bright vessels, Frangi. Peers:

* geodesia (native): ``geodesia.metrics.vesselness_filter`` (all cores);
* geodesia (scipy path): the former implementation, kept as tests/metrics/scipy_vesselness.py
  (scipy.ndimage.gaussian_filter, one core); its response is compared with the native one's;
* SimpleITK: per scale ``SmoothingRecursiveGaussian`` then ``ObjectnessMeasure`` (objects of
  dimension 1, bright, scale-normalised), the maximum over the scales; all cores;
* scikit-image: ``skimage.filters.frangi(black_ridges=False)`` (one core; fewer repeats).

Times are medians of ``--repeat`` runs (scikit-image: 2), runs interleaved, and the ratios
are taken within this run. Then the native path alone on a ``--big``^3 volume (the 160^3 tree
tiled), in a child process so that its peak RSS is the filter's.
"""

from __future__ import annotations

import argparse
import datetime as dt
import importlib.util
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SIGMAS = (1.0, 2.0, 4.0)


def _scipy_path():
    spec = importlib.util.spec_from_file_location("scipy_vesselness", ROOT / "tests" / "metrics" / "scipy_vesselness.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.vesselness_filter


def _image() -> np.ndarray:
    from geodesia.data import synthetic_vessel_tree

    return np.ascontiguousarray(synthetic_vessel_tree((160, 160, 160), (1.0, 1.0, 1.0), seed=3).image, dtype=np.float32)


def _sitk(img: np.ndarray) -> np.ndarray:
    import SimpleITK as sitk

    im = sitk.GetImageFromArray(img)
    best = None
    for s in SIGMAS:
        sm = sitk.SmoothingRecursiveGaussian(im, s)
        v = sitk.ObjectnessMeasure(sm, objectDimension=1, brightObject=True, scaleObjectnessMeasure=True)
        best = v if best is None else sitk.Maximum(best, v)
    return sitk.GetArrayViewFromImage(best).copy()


def _skimage(img: np.ndarray) -> np.ndarray:
    from skimage.filters import frangi

    return frangi(img, sigmas=SIGMAS, black_ridges=False)


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _timed(fn, img):
    c, t = _cpu(), time.perf_counter()
    out = fn(img)
    return time.perf_counter() - t, _cpu() - c, out


def compare(repeat: int) -> dict:
    import SimpleITK as sitk

    from geodesia.metrics import vesselness_filter

    sitk.ProcessObject.SetGlobalDefaultNumberOfThreads(os.cpu_count() or 1)
    img = _image()
    old = _scipy_path()
    peers = {
        "geodesia (native core)": lambda a: vesselness_filter(a, SIGMAS),
        "geodesia (former scipy.ndimage path)": lambda a: old(a, SIGMAS),
        "SimpleITK (SmoothingRecursiveGaussian + ObjectnessMeasure)": _sitk,
        "scikit-image (filters.frangi)": _skimage,
    }
    runs = {k: 2 if k.startswith("scikit") else repeat for k in peers}
    times: dict[str, list[float]] = {k: [] for k in peers}
    cpus: dict[str, list[float]] = {k: [] for k in peers}
    outs: dict[str, object] = {}
    load = [os.getloadavg()]
    for r in range(repeat):
        for k, fn in peers.items():
            if r < runs[k]:
                t, c, outs[k] = _timed(fn, img)
                times[k].append(t)
                cpus[k].append(c)
    load.append(os.getloadavg())
    new, ref = outs["geodesia (native core)"], outs["geodesia (former scipy.ndimage path)"]
    top = float(ref.response.max())
    on = ref.response >= 1e-2 * top
    agree = {
        "max |response difference| / max response": float(np.abs(new.response - ref.response).max() / top),
        "max relative scale difference (response >= 1 % of max)": float(np.abs(new.scale[on] / ref.scale[on] - 1).max()),
    }
    return {"times": times, "cpus": cpus, "load": load, "agree": agree, "shape": img.shape}


def big_child(n: int) -> None:
    """Child process: the native vesselness of an n^3 tiling of the 160^3 tree."""
    from geodesia.metrics import vesselness_filter

    base = _image()
    reps = -(-n // base.shape[0])
    img = np.ascontiguousarray(np.tile(base, (reps, reps, reps))[:n, :n, :n])
    del base
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    with open("/proc/self/clear_refs", "w") as fh:  # peak of the filter alone (Linux)
        fh.write("5")
    t = time.perf_counter()
    v = vesselness_filter(img, SIGMAS)
    dt_ = time.perf_counter() - t
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(
        json.dumps(
            {
                "n": n,
                "seconds": dt_,
                "peak_rss_mib": peak / 1024,
                "rss_before_mib": rss0 / 1024,
                "input_mib": img.nbytes / 2**20,
                "max_response": float(v.response.max()),
            }
        )
    )


def big(n: int) -> dict | None:
    env = dict(os.environ)
    p = subprocess.run(
        [sys.executable, __file__, "--big-child", str(n)], check=False, capture_output=True, text=True, env=env, timeout=3600
    )
    if p.returncode != 0:
        print(p.stderr[-2000:], file=sys.stderr)
        return None
    return json.loads(p.stdout.strip().splitlines()[-1])


def report(res: dict, bigres: dict | None, cmd: str) -> str:
    t = {k: statistics.median(v) for k, v in res["times"].items()}
    c = {k: statistics.median(v) for k, v in res["cpus"].items()}
    g = t["geodesia (native core)"]
    gc = c["geodesia (native core)"]
    lines = [
        "# Multiscale Hessian vesselness: geodesia's native core vs scipy.ndimage, SimpleITK, scikit-image",
        "",
        (
            f"Produced by `{cmd}` on {dt.date.today().isoformat()} ({platform.processor() or platform.machine()}, "
            f"{os.cpu_count()} cores; load average {res['load'][0][0]:.1f} before, {res['load'][1][0]:.1f} after: "
            "the machine is shared, so compare the ratios, all taken in this one run)."
        ),
        "",
        (
            f"Case: the {'x'.join(map(str, res['shape']))} synthetic vessel tree (`synthetic_vessel_tree((160, 160, 160), "
            f"(1, 1, 1), seed=3)`), scales {SIGMAS}, bright, Frangi. Median wall time of "
            f"{len(res['times']['geodesia (native core)'])} runs (scikit-image: "
            f"{len(res['times']['scikit-image (filters.frangi)'])}), interleaved."
        ),
        "",
        (
            "Wall time is what a user waits; CPU time (user + system, all threads of the process) is "
            "less disturbed by the other jobs on the machine."
        ),
        "",
        "| implementation | median wall (s) | wall runs (s) | wall / geodesia native | median CPU (s) | CPU / geodesia native |",
        "|---|---:|---|---:|---:|---:|",
    ]
    for k, v in res["times"].items():
        lines.append(f"| {k} | {t[k]:.3g} | {', '.join(f'{x:.3g}' for x in v)} | {t[k] / g:.1f} | {c[k]:.3g} | {c[k] / gc:.1f} |")
    lines += [
        "",
        (
            "Agreement of the native core with the former scipy path (same kernels: scipy's Gaussian "
            "derivatives truncated at 5 sigma, reflect boundaries; float32 sums in the core, float64 in scipy):"
        ),
        "",
    ]
    for k, v in res["agree"].items():
        lines.append(f"- {k}: {v:.2g}")
    lines += [
        "",
        (
            "SimpleITK and scikit-image compute other variants (recursive Gaussian or sampled second "
            "derivatives, their own gamma and normalisation): their responses are not compared, only timed."
        ),
        "",
    ]
    if bigres:
        n = bigres["n"]
        lines += [
            f"## {n}^3 (the 160^3 tree tiled), native core only",
            "",
            f"- time: {bigres['seconds']:.3g} s (3 scales; the automatic gamma's terms exceed 1 GiB, so two passes over the scales)",
            (
                f"- peak RSS of the call: {bigres['peak_rss_mib']:.0f} MiB for a {bigres['input_mib']:.0f} MiB float32 input "
                f"({bigres['peak_rss_mib'] / bigres['input_mib']:.1f} x; RSS before the call {bigres['rss_before_mib']:.0f} MiB)"
            ),
            "",
        ]
    return "\n".join(lines)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--big", type=int, default=512, help="side of the large volume (0: skip)")
    ap.add_argument("--out", type=Path, default=HERE / "RESULTS_filters.md")
    ap.add_argument("--big-child", type=int, default=0, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.big_child:
        big_child(a.big_child)
        return
    res = compare(a.repeat)
    bigres = big(a.big) if a.big else None
    cmd = f"python benchmarks/bench_filters.py --repeat {a.repeat} --big {a.big}"
    text = report(res, bigres, cmd)
    a.out.write_text(text + "\n", encoding="utf-8")
    print(text)


if __name__ == "__main__":
    main()
