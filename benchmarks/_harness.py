"""Benchmark harness: solver adapters, the per-(solver, case) worker, and table formatting.

A *solver spec* is a JSON-able dict ``{"id", "label", "kind", "params"}``.  ``kind`` selects an
adapter in ``ADAPTERS``; an adapter gets ``(shape, src, **params)`` and returns
``(solve, finish, notes)``:

* ``solve()`` is the timed call; it returns the raw result (kept alive while memory is read);
* ``finish(raw)`` turns that result into a float64 ndarray of distances (not timed);
* ``notes`` is a list of strings shown in the table.

Each (solver, case) runs in a fresh interpreter (``python _harness.py --worker SPEC CASE``), so
the peak-memory reading of one solver is not polluted by another.
"""
from __future__ import annotations

import gc
import json
import os
import platform
import resource
import statistics
import sys
import time

import numpy as np

RESULT_TAG = "BENCH-RESULT "


# --------------------------------------------------------------------------------------------
# memory
def _status_kb(key: str) -> int | None:
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(key + ":"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def _maxrss_kb() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux


def _reset_peak() -> bool:
    """Reset the kernel's peak-RSS watermark (Linux >= 4.0: ``echo 5 > /proc/self/clear_refs``).

    After a reset ``ru_maxrss`` restarts from the current RSS, so the next reading is the peak of
    the solve alone, even when building the inputs had a higher, since-freed peak."""
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


def _nbytes(obj) -> int:
    """Bytes of the solver's output array (what we subtract from the RSS increase)."""
    if isinstance(obj, np.ndarray):
        return obj.nbytes
    dist = getattr(obj, "distance", None)  # geodesia Front
    if isinstance(dist, np.ndarray):
        return dist.nbytes
    try:  # SimpleITK image
        import SimpleITK as sitk

        if isinstance(obj, sitk.Image):
            return obj.GetNumberOfPixels() * obj.GetSizeOfPixelComponent() * obj.GetNumberOfComponentsPerPixel()
    except ImportError:
        pass
    return 0


# --------------------------------------------------------------------------------------------
# adapters
def adapt_geodesia(shape, src, kwargs=None):
    import geodesia

    kwargs = dict(kwargs or {})
    cost = np.ones(shape, dtype=np.float64)  # C-contiguous, unit cost
    seeds = np.array([src], dtype=np.float64)  # (1, d), index coordinates, numpy axis order

    def solve():
        return geodesia.march(cost, seeds, **kwargs)

    def finish(front):
        return np.asarray(front.distance, dtype=np.float64)

    notes = []
    if kwargs and set(kwargs) != {"order"}:
        notes.append(", ".join(f"{k}={v!r}" for k, v in kwargs.items()))
    return solve, finish, notes


def adapt_skfmm(shape, src, order=2):
    import skfmm

    # scikit-fmm has no point source: phi = +1 everywhere, -1 at the source.  The zero level set
    # then crosses each axis edge at 0.5 from the source, skfmm gives those 2d neighbours the
    # value 0.5 and marches outward.  travel_time is unsigned, so distance = T + 0.5 outside and
    # 0 at the source (offset applied in finish(), untimed).
    phi = np.ones(shape, dtype=np.float64)
    phi[src] = -1.0
    speed = np.ones(shape, dtype=np.float64)

    def solve():
        return skfmm.travel_time(phi, speed, dx=1.0, order=order)

    def finish(t):
        d = np.asarray(t, dtype=np.float64) + 0.5
        d[src] = 0.0
        return d

    return solve, finish, ["phi=1, phi[src]=-1; +0.5"]


def adapt_sitk(shape, src, threads=1):
    import SimpleITK as sitk

    sitk.ProcessObject.SetGlobalDefaultNumberOfThreads(int(threads))
    speed = sitk.GetImageFromArray(np.ones(shape, dtype=np.float64))
    filt = sitk.FastMarchingImageFilter()
    filt.AddTrialPoint([int(i) for i in reversed(src)])  # SimpleITK indices are (x, y, z)
    filt.SetInitialTrialValues([0.0])
    filt.SetStoppingValue(1e30)
    filt.SetNormalizationFactor(1.0)

    def solve():
        return filt.Execute(speed)

    def finish(img):
        return sitk.GetArrayFromImage(img).astype(np.float64, copy=False)

    return solve, finish, []


def adapt_eikonalfm(shape, src, order=2, factored=False):
    import eikonalfm

    c = np.ones(shape, dtype=np.float64)  # velocity
    dx = tuple(1.0 for _ in shape)
    x_s = tuple(int(i) for i in src)
    sub = {}

    if not factored:
        def solve():
            return eikonalfm.fast_marching(c, x_s, dx, order)
    else:
        # factored: tau = tau0 * tau1, tau0 = |x - x_s| from eikonalfm.distance (indexing="ij"
        # matches numpy axis order).  All three steps are timed: a user needs all of them.
        def solve():
            t0 = time.perf_counter()
            tau1 = eikonalfm.factored_fast_marching(c, x_s, dx, order)
            t1 = time.perf_counter()
            tau0 = eikonalfm.distance(shape, dx, x_s, indexing="ij")
            tau1 *= tau0
            del tau0
            sub.setdefault("tau1", []).append(t1 - t0)
            return tau1

    def finish(tau):
        return np.asarray(tau, dtype=np.float64)

    notes = []
    if factored:
        notes.append("time = tau1 solve + eikonalfm.distance + product")
        notes.append(sub)  # filled during the runs; formatted by the worker
    return solve, finish, notes


def adapt_edt(shape, src):
    from scipy import ndimage

    mask = np.ones(shape, dtype=bool)
    mask[src] = False

    def solve():
        return ndimage.distance_transform_edt(mask)

    def finish(d):
        return np.asarray(d, dtype=np.float64)

    return solve, finish, ["not an eikonal solver (floor)"]


ADAPTERS = {
    "geodesia": adapt_geodesia,
    "skfmm": adapt_skfmm,
    "sitk": adapt_sitk,
    "eikonalfm": adapt_eikonalfm,
    "edt": adapt_edt,
}


# --------------------------------------------------------------------------------------------
# errors
def errors_vs_point_distance(d: np.ndarray, src) -> dict:
    """Max / mean |d - |x - src|| over reached points, computed slab by slab along axis 0."""
    shape = d.shape
    rest = np.zeros(shape[1:], dtype=np.float64)
    for ax, (n, s) in enumerate(zip(shape[1:], src[1:])):
        g = (np.arange(n, dtype=np.float64) - s) ** 2
        rest = rest + g.reshape((n,) + (1,) * (len(shape) - 2 - ax))
    emax, esum, count, unreached = 0.0, 0.0, 0, 0
    for i in range(shape[0]):
        exact = np.sqrt(rest + float(i - src[0]) ** 2)
        row = d[i]
        ok = np.isfinite(row) & (row < 1e30)
        unreached += int(row.size - np.count_nonzero(ok))
        e = np.abs(row[ok] - exact[ok])
        if e.size:
            emax = max(emax, float(e.max()))
            esum += float(e.sum())
            count += e.size
    return {"max_err": emax, "mean_err": esum / count if count else float("nan"), "unreached": unreached}


# --------------------------------------------------------------------------------------------
# worker (runs in its own interpreter)
def run_worker(spec: dict, case: dict, repeat: int) -> dict:
    shape = tuple(case["shape"])
    src = tuple(case["src"])
    out = {"id": spec["id"], "label": spec["label"], "case": case["name"], "status": "ok", "notes": []}
    try:
        adapter = ADAPTERS[spec["kind"]]
        solve, finish, notes = adapter(shape, src, **spec.get("params", {}))
    except ImportError as exc:
        out.update(status="skipped", notes=[f"not importable: {exc}"])
        return out
    gc.collect()
    times, deltas, raw = [], [], None
    hwm_reset = True
    out_bytes = 0
    for _ in range(max(1, repeat)):
        del raw
        raw = None
        gc.collect()
        hwm_reset = _reset_peak() and hwm_reset
        before = _status_kb("VmRSS") if hwm_reset else _maxrss_kb()
        before = before if before is not None else _maxrss_kb()
        t0 = time.perf_counter()
        raw = solve()
        t1 = time.perf_counter()
        after = _maxrss_kb()
        times.append(t1 - t0)
        deltas.append(after - before)
        out_bytes = _nbytes(raw)
    d = finish(raw)
    del raw
    out.update(errors_vs_point_distance(d, src))
    peak_kb = max(deltas)
    out.update(
        times=times,
        time=statistics.median(times),
        rss_increase_mb=peak_kb / 1024.0,
        output_mb=out_bytes / 2**20,
        extra_mb=peak_kb / 1024.0 - out_bytes / 2**20,
        hwm_reset=hwm_reset,
    )
    for n in notes:
        if isinstance(n, dict):
            for k, v in n.items():
                out["notes"].append(f"{k} solve {statistics.median(v):.3g} s")
        else:
            out["notes"].append(n)
    if out["unreached"]:
        out["notes"].append(f"{out['unreached']} unreached")
    if not hwm_reset:
        out["notes"].append("peak RSS not resettable: memory is a lower bound")
    return out


def worker_main(argv) -> None:
    spec, case, repeat = json.loads(argv[0]), json.loads(argv[1]), int(argv[2])
    threads = str(case.get("threads", 1))
    try:
        res = run_worker(spec, case, repeat)
    except Exception as exc:  # report, don't crash the whole benchmark
        res = {"id": spec["id"], "label": spec["label"], "case": case["name"], "status": "error",
               "notes": [f"{type(exc).__name__}: {exc}"[:300]]}
    res["threads"] = threads
    print(RESULT_TAG + json.dumps(res), flush=True)


# --------------------------------------------------------------------------------------------
# machine / versions
def machine_info() -> dict:
    cpu = platform.processor() or "?"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = "?"
    try:
        with open("/proc/meminfo") as fh:
            mem = f"{int(fh.readline().split()[1]) / 2**20:.0f} GiB"
    except (OSError, ValueError, IndexError):
        pass
    return {"nproc": os.cpu_count(), "cpu": cpu, "mem": mem, "python": platform.python_version(),
            "kernel": platform.release()}


def versions() -> dict:
    from importlib import metadata

    out = {}
    for dist in ("geodesia", "numpy", "scipy", "scikit-fmm", "SimpleITK", "eikonalfm"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = None
    if out["geodesia"] is None:  # importable from a path without metadata?
        try:
            import geodesia

            out["geodesia"] = getattr(geodesia, "__version__", "unknown")
        except Exception:
            pass
    return out


# --------------------------------------------------------------------------------------------
# formatting
def _g(x, fmt="{:.3g}"):
    return "-" if x is None or (isinstance(x, float) and not np.isfinite(x)) else fmt.format(x)


def _mb(x: float) -> str:
    return f"{x:.1f}" if abs(x) < 10 else f"{x:.0f}"


def case_table(case_name: str, rows: list[dict], ref_id: str) -> str:
    ref = next((r for r in rows if r["id"] == ref_id and r["status"] == "ok"), None)
    head = ("| solver | time s | time ratio | peak extra MB | mem ratio | output MB | max error "
            "| mean error | notes |")
    lines = [head, "|" + "---|" * 9]
    for r in rows:
        if r["status"] != "ok":
            lines.append(f"| {r['label']} | - | - | - | - | - | - | - | {r['status']}: "
                         f"{'; '.join(r.get('notes', []))} |")
            continue
        tr = mr = None
        if ref is not None:
            tr = r["time"] / ref["time"] if ref["time"] > 0 else None
            if ref["extra_mb"] >= 1.0:
                mr = r["extra_mb"] / ref["extra_mb"]
        lines.append(
            f"| {r['label']} | {r['time']:.3f} | {_g(tr, '{:.2f}')} | {_mb(r['extra_mb'])} | "
            f"{_g(mr, '{:.2f}')} | {_mb(r['output_mb'])} | {_g(r['max_err'])} | {_g(r['mean_err'])} "
            f"| {'; '.join(r.get('notes', []))} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    if len(sys.argv) >= 2 and sys.argv[1] == "--worker":
        worker_main(sys.argv[2:])
    else:
        sys.exit("internal worker; run bench_isotropic.py")
