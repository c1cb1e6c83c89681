#!/usr/bin/env python
"""geodesia vs peers on triangle-mesh geodesic distances from one source vertex.

    python benchmarks/bench_mesh.py                      # icosphere 40,962 and 163,842 + data sets
    python benchmarks/bench_mesh.py --quick              # icosphere 10,242 and 40,962, bunny
    python benchmarks/bench_mesh.py --out /tmp/r.md

Peers, all run in this one process, one after the other: potpourri3d fast marching and
heat method, libigl heat geodesics, gdist (exact polyhedral distances, MMP). Times are the
median of --repeat runs (gdist: one run); "setup" is what a solver builds once per mesh
(geodesia: TriMesh checks + obtuse-corner splits; heat methods: the factorizations),
"solve" one query. Errors: against the great-circle distance on the unit icosphere, and
against gdist everywhere. Ratios are peer time / geodesia time, from the same run.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DATASETS = HERE.parent / ".." / "shared" / "datasets"


def timed(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


# ---- solvers: (setup(V, F) -> state, solve(state, source) -> distances) ----------------------
def geodesia_solver(**kw):
    import geodesia

    def setup(V, F):
        return geodesia.MeshMetric(geodesia.TriMesh(V, F)).precompute()

    def solve(metric, s):
        return geodesia.march(metric, s, **kw).distance

    return setup, solve


def pp3d_fmm():
    import potpourri3d as pp3d

    def setup(V, F):
        return pp3d.MeshFastMarchingDistanceSolver(V, F)

    def solve(solver, s):
        return np.ravel(solver.compute_distance([[(s, [])]]))

    return setup, solve


def pp3d_heat():
    import potpourri3d as pp3d

    def setup(V, F):
        return pp3d.MeshHeatMethodDistanceSolver(V, F)

    def solve(solver, s):
        return solver.compute_distance(s)

    return setup, solve


def igl_heat():
    import igl

    def setup(V, F):
        data = igl.HeatGeodesicsData()
        igl.heat_geodesics_precompute(V, F, data)
        return data

    def solve(data, s):
        return igl.heat_geodesics_solve(data, np.array([s], dtype=np.int64))

    return setup, solve


def gdist_solver():
    import gdist

    def setup(V, F):
        return (np.ascontiguousarray(V), np.ascontiguousarray(F, dtype=np.int32))

    def solve(state, s):
        return gdist.compute_gdist(state[0], state[1], np.array([s], dtype=np.int32))

    return setup, solve


SOLVERS = [
    ("geodesia", "geodesia (default: unfolding + virtual sources)", lambda: geodesia_solver()),
    ("geodesia-linear", "geodesia, course update only (factoring=False)", lambda: geodesia_solver(factoring=False)),
    ("pp3d-fmm", "potpourri3d fast marching", pp3d_fmm),
    ("pp3d-heat", "potpourri3d heat method", pp3d_heat),
    ("igl-heat", "libigl heat geodesics", igl_heat),
    ("gdist", "gdist (exact, MMP)", gdist_solver),
]


def icosphere(level):
    import geodesia

    m = geodesia.TriMesh.icosphere(level)
    return np.array(m.vertices), np.array(m.faces)


def run_case(name, V, F, sphere, repeat, log):
    rows = []
    exact_gc = None
    if sphere:
        u = V / np.linalg.norm(V, axis=1, keepdims=True)
        exact_gc = np.arccos(np.clip(u @ u[0], -1, 1))
    results = {}
    for sid, label, make in SOLVERS:
        try:
            setup, solve = make()
        except ImportError as exc:
            rows.append({"id": sid, "label": label, "status": f"not importable: {exc}"})
            continue
        reps = 1 if sid == "gdist" else repeat
        t_setup, state = timed(lambda setup=setup: setup(V, F), reps)
        solve(state, 0)  # warm (first-call allocations)
        t_solve, d = timed(lambda solve=solve, state=state: solve(state, 0), reps)
        d = np.asarray(d, dtype=np.float64).ravel()
        results[sid] = d
        rows.append({"id": sid, "label": label, "status": "ok", "setup": t_setup, "solve": t_solve})
        log(f"  {name}: {sid} setup {t_setup:.3f} s, solve {t_solve:.4f} s")
    ref = results.get("gdist")
    for r in rows:
        if r["status"] != "ok":
            continue
        d = results[r["id"]]
        if exact_gc is not None:
            e = np.abs(d - exact_gc)
            r["gc"] = (e.max(), e.mean())
        if ref is not None:
            e = np.abs(d - ref)
            r["gd"] = (e.max(), e.mean())
            r["scale"] = ref.max()
    return rows


def table(name, nv, rows):
    g = next((r for r in rows if r["id"] == "geodesia" and r["status"] == "ok"), None)
    head = "| solver | setup s | solve s | setup+solve ratio | solve ratio | max / mean error vs great circle | max / mean error vs gdist |"
    lines = [f"### {name} ({nv:,} vertices)", "", head, "|" + "---|" * 7]
    for r in rows:
        if r["status"] != "ok":
            lines.append(f"| {r['label']} | - | - | - | - | - | {r['status']} |")
            continue
        tot = r["setup"] + r["solve"]
        ratio = f"{tot / (g['setup'] + g['solve']):.2f}" if g else "-"
        sratio = f"{r['solve'] / g['solve']:.2f}" if g else "-"
        gc = f"{r['gc'][0]:.2e} / {r['gc'][1]:.2e}" if "gc" in r else "-"
        gd = f"{r['gd'][0]:.2e} / {r['gd'][1]:.2e}" if "gd" in r and r["id"] != "gdist" else ("(reference)" if r["id"] == "gdist" else "-")
        lines.append(f"| {r['label']} | {r['setup']:.3f} | {r['solve']:.4f} | {ratio} | {sratio} | {gc} | {gd} |")
    return "\n".join(lines)


def toth_bound(n):
    """Fejes Toth's lower bound of the optimal covering radius of n points on the unit sphere."""
    return float(np.arccos(1 / np.tan(n * np.pi / (6 * (n - 2))) / np.sqrt(3)))


def sampling_section(quick, log):
    import geodesia

    sphere = geodesia.TriMesh.icosphere(5 if quick else 6)
    lines = [
        f"### Farthest-point sampling on the unit icosphere ({sphere.n_vertices:,} vertices)",
        "",
        (
            "Covering radius (largest geodesic distance to the samples) against Fejes Toth's lower bound "
            "of the optimum, cos r <= cot(n pi / (6 (n - 2))) / sqrt(3) (exact for n = 12: the icosahedron)."
        ),
        "",
        (
            "| n | FPS covering radius | ratio to the bound | FPS time s | + 10 Lloyd (centroid) | ratio | "
            "+ 10 minimax relaxations | ratio | relaxation time s |"
        ),
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for n in (12, 32, 100, 500, 1000):
        t0 = time.perf_counter()
        s = geodesia.farthest_point_sampling(sphere, n)
        t1 = time.perf_counter()
        r = geodesia.geodesic_lloyd(s, 10)
        t2 = time.perf_counter()
        mm = geodesia.geodesic_lloyd(s, 10, centre="minimax")
        t3 = time.perf_counter()
        b = toth_bound(n)
        lines.append(f"| {n} | {s.covering_radius:.4f} | {s.covering_radius / b:.3f} | {t1 - t0:.3f} | "
                     f"{r.covering_radius:.4f} | {r.covering_radius / b:.3f} | {mm.covering_radius:.4f} | "
                     f"{mm.covering_radius / b:.3f} | {t3 - t2:.2f} |")
        log(f"  FPS n={n}: {s.covering_radius / b:.3f} x bound, Lloyd {r.covering_radius / b:.3f}, minimax {mm.covering_radius / b:.3f}")
    lines += [
        "",
        "### Geodesic remeshing (farthest points + 3 Lloyd iterations, geodesic Delaunay faces)",
        "",
        "| input | n | output faces | closed, Euler characteristic (input) | Hausdorff distance | % of the bounding-box diagonal | time s |",
        "|---|---|---|---|---|---|---|",
    ]
    cases = [("unit icosphere", geodesia.TriMesh.icosphere(5), (200, 500))]
    for stem, ns in (("bunny", (500,)), ("fertility", (1000,)), ("elephant-50kv", (2000,))):
        path = next((p for p in (DATASETS / "libigl_tutorial_meshes" / f"{stem}.off", DATASETS / "peyre_meshes" / f"{stem}.off")
                     if p.exists()), None)
        if path is not None and not (quick and stem != "bunny"):
            cases.append((stem, geodesia.io.read_mesh(path, repair=True), ns))
    for name, mesh, ns in cases:
        diag = float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))
        for n in ns:
            t0 = time.perf_counter()
            try:
                out = geodesia.geodesic_remesh(mesh, n)
            except ValueError as exc:
                lines.append(f"| {name} ({mesh.n_vertices:,} v) | {n} | - | failed: {str(exc)[:80]} | - | - | - |")
                continue
            t = time.perf_counter() - t0
            h = geodesia.hausdorff_distance(out, mesh)
            lines.append(f"| {name} ({mesh.n_vertices:,} v) | {n} | {out.n_faces} | {out.is_closed}, {out.euler_characteristic} "
                         f"({mesh.euler_characteristic}) | {h:.4g} | {100 * h / diag:.2f} | {t:.2f} |")
            log(f"  remesh {name} n={n}: Hausdorff {h:.4g}")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="smaller cases (10,242 and 40,962 vertices, bunny)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=str(HERE / "RESULTS_mesh.md"))
    ap.add_argument("--no-distances", action="store_true", help="only the sampling and remeshing tables")
    args = ap.parse_args(argv)
    cases = [("unit icosphere", 5 if args.quick else 6), ("unit icosphere", 6 if args.quick else 7)]
    data = ["bunny"] if args.quick else ["bunny", "fertility", "elephant-50kv"]

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    sections = []
    for name, level in [] if args.no_distances else cases:
        V, F = icosphere(level)
        log(f"{name}, level {level}: {len(V)} vertices")
        sections.append(table(f"{name}, {level} subdivisions", len(V), run_case(name, V, F, True, args.repeat, log)))
    for stem in [] if args.no_distances else data:
        path = next((p for p in (DATASETS / "libigl_tutorial_meshes" / f"{stem}.off", DATASETS / "peyre_meshes" / f"{stem}.off") if p.exists()), None)
        if path is None:
            log(f"{stem}: not found under {DATASETS}, skipped")
            continue
        import geodesia

        mesh = geodesia.io.read_mesh(path, repair=True)  # the same cleaned mesh for every solver
        V, F = np.array(mesh.vertices), np.array(mesh.faces)
        log(f"{stem}: {len(V)} vertices")
        sections.append(table(f"{stem} ({path.parent.name})", len(V), run_case(stem, V, F, False, args.repeat, log)))
    sections.append(sampling_section(args.quick, log))
    from importlib import metadata

    vers = []
    for dist in ("geodesia", "numpy", "potpourri3d", "libigl", "gdist"):
        try:
            vers.append(f"{dist} {metadata.version(dist)}")
        except metadata.PackageNotFoundError:
            vers.append(f"{dist} -")
    text = [
        "# Triangle-mesh geodesic distances: geodesia vs peers",
        "",
        (
            f"Run {_dt.datetime.now(_dt.UTC):%Y-%m-%d %H:%M} UTC on {platform.node() or '?'} "
            f"({platform.machine()}, Python {platform.python_version()}), one thread, median of {args.repeat} runs "
            "(gdist: 1). " + ", ".join(vers) + "."
        ),
        "",
        (
            "Source: vertex 0. Ratios are peer time / geodesia time in this run (> 1: geodesia is faster). "
            "The machine is shared and noisy: compare ratios from one run only. Errors are absolute "
            "(unit sphere; data sets in their own units)."
        ),
        "",
        "Command: `python benchmarks/bench_mesh.py" + (" --quick" if args.quick else "") + "`",
        "",
    ]
    Path(args.out).write_text("\n".join(text) + "\n" + "\n\n".join(sections) + "\n")
    log(f"wrote {args.out}")


if __name__ == "__main__":
    main()
