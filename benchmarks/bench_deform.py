#!/usr/bin/env python
"""Handle-based deformation (``geodesia.surface.deform``) vs libigl: the cost of an
interactive drag. Writes ``RESULTS_deform.md``.

    python benchmarks/bench_deform.py            # bunny, cheburashka, camelhead, icosphere(6)
    python benchmarks/bench_deform.py --quick    # bunny only

The scenario on each mesh: the vertices in the lowest 15 % along the longest axis stay
fixed, the vertices within 5 % of the diagonal of the top-most vertex are the handle, and
the handle is dragged by 30 % of the diagonal, sideways and up, in ``--frames`` steps.

- *construct*: ``LaplacianDeformer(mesh, handles, method=...)`` (weights, factorisations;
  a TriMesh made before the clock, its cached geometry computed inside).
- *per frame*: one ``deform()``; ARAP warm-started from the previous frame with
  ``--iterations`` iterations per frame (the interactive use), and to convergence from
  the biharmonic guess (``tol`` 1e-4 of the diagonal) for the final pose.
- libigl 2.6: ``igl.harmonic(V, F, b, bc, 2)`` on the handle displacement (the same
  biharmonic operator ``L M^-1 L`` with Voronoi areas, refactorised at every call: it has
  no precomputed form), and ``igl.arap_precomputation`` / ``igl.arap_solve`` with the
  spokes energy (Sorkine and Alexa's, as ours) and ``max_iter`` = ``--iterations``.
  Deviations are max |geodesia - igl| / diagonal at the final pose. libigl keeps the
  negative cotangent weights in its ARAP energy (we clamp them to zero: see
  ``deform.py``), so the two minimise different energies; "our energy of its result"
  evaluates libigl's final pose in ours. ARAP converges slowly on large drags (hundreds of
  iterations to 1e-4 of the diagonal), which is why dragging runs a few warm-started
  iterations per frame.

Times are medians of ``--repeat`` runs (the machine is shared: compare within one run).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import platform
import statistics
import time
from pathlib import Path

import numpy as np
import scipy

from geodesia import TriMesh
from geodesia.io import read_mesh
from geodesia.surface.deform import LaplacianDeformer

HERE = Path(__file__).resolve().parent
DATASETS = HERE.parent / ".." / "shared" / "datasets" / "libigl_tutorial_meshes"
RESULTS = HERE / "RESULTS_deform.md"


def median_time(fn, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def scenario(mesh: TriMesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Handles (fixed region then the dragged region), the dragged mask among them, and
    the drag vector."""
    v = mesh.vertices
    diag = float(np.linalg.norm(np.ptp(v, axis=0)))
    axis = int(np.argmax(np.ptp(v, axis=0)))
    lo, hi = v[:, axis].min(), v[:, axis].max()
    fixed = np.flatnonzero(v[:, axis] < lo + 0.15 * (hi - lo))
    top = int(np.argmax(v[:, axis]))
    handle = np.setdiff1d(np.flatnonzero(np.linalg.norm(v - v[top], axis=1) < 0.05 * diag), fixed)
    drag = np.zeros(3)
    drag[axis] = 0.15 * diag
    drag[(axis + 1) % 3] = 0.26 * diag
    handles = np.concatenate([fixed, handle])
    moving = np.r_[np.zeros(len(fixed), bool), np.ones(len(handle), bool)]
    return handles, moving, drag


def frames(mesh: TriMesh, handles: np.ndarray, moving: np.ndarray, drag: np.ndarray, n: int) -> list[np.ndarray]:
    rest = mesh.vertices[handles]
    return [rest + moving[:, None] * drag * (k + 1) / n for k in range(n)]


def bench_mesh(name: str, mesh: TriMesh, args: argparse.Namespace) -> list[str]:
    handles, moving, drag = scenario(mesh)
    poses = frames(mesh, handles, moving, drag, args.frames)
    diag = float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))
    rows, results = [], {}
    for method in ("laplacian", "detail", "arap"):
        t_build, deformer = median_time(lambda m=method: LaplacianDeformer(TriMesh(mesh.vertices, mesh.faces), handles, method=m), 1)
        if method == "arap":
            def drag_once(d=deformer):
                x = None
                for p in poses:
                    x = d.deform(p, iterations=args.iterations, tol=1e-12, initial=x)
                return x
            t_drag, _ = median_time(drag_once, args.repeat)
            t_frame = t_drag / len(poses)
            t_conv, res = median_time(lambda d=deformer: d.solve(poses[-1], iterations=500, tol=1e-4), 1)
            results[method], results["arap_deformer"] = res.vertices, deformer
            note = (f"{args.iterations} it./frame warm; to tol 1e-4: {res.iterations} it., {1e3 * t_conv:.0f} ms, "
                    f"energy {res.energy[0]:.3g} -> {res.energy[-1]:.3g}")
        else:
            t_frame, x = median_time(lambda d=deformer: d.deform(poses[-1]), args.repeat)
            results[method] = x
            note = ""
        rows.append(f"| {name} | {mesh.n_vertices} | {method} | {1e3 * t_build:.0f} | {1e3 * t_frame:.1f} | {note} |")
    rows += igl_rows(name, mesh, handles, poses, results, diag, args)
    return rows


def igl_rows(name, mesh, handles, poses, results, diag, args) -> list[str]:
    try:
        import igl
    except ImportError:
        return [f"| {name} | {mesh.n_vertices} | libigl | - | - | not installed |"]
    V, F = np.ascontiguousarray(mesh.vertices), np.ascontiguousarray(mesh.faces)
    b = handles.astype(np.int64)
    disp = poses[-1] - V[handles]
    t_h, d = median_time(lambda: igl.harmonic(V, F, b, disp, 2), args.repeat)
    dev_h = float(np.abs(V + d - results["laplacian"]).max()) / diag
    rows = [
        (f"| {name} | {mesh.n_vertices} | libigl harmonic k=2 | - | {1e3 * t_h:.1f} | refactorised per call; "
         f"max dev. from ours {dev_h:.1e} diag |")
    ]
    data = igl.ARAPData()
    data.energy = igl.ARAP_ENERGY_TYPE_SPOKES
    data.max_iter = args.iterations
    t0 = time.perf_counter()
    igl.arap_precomputation(V, F, 3, handles.astype(np.int32), data)
    t_pre = time.perf_counter() - t0

    def drag_once():
        U = V.copy()
        for p in poses:
            U = igl.arap_solve(p, data, U)
        return U
    t_drag, _ = median_time(drag_once, args.repeat)
    data.max_iter = 500
    U = igl.arap_solve(poses[-1], data, V + d)
    dev_a = float(np.abs(U - results["arap"]).max()) / diag
    mine = results["arap_deformer"]
    rows.append(f"| {name} | {mesh.n_vertices} | libigl arap (spokes) | {1e3 * t_pre:.0f} | {1e3 * t_drag / len(poses):.1f} | "
                f"{args.iterations} it./frame warm; 500 it. from the biharmonic guess: max dev. from ours {dev_a:.1e} diag, "
                f"our energy of its result {mine._local(U)[1]:.3g} |")
    return rows


def meshes(quick: bool) -> list[tuple[str, TriMesh]]:
    out = []
    for name in ("bunny",) if quick else ("bunny", "cheburashka", "camelhead"):
        path = DATASETS / f"{name}.off"
        if path.exists():
            out.append((name, read_mesh(path, repair=True)))
        else:
            print(f"skipping {name}: {path} absent")
    if not quick:
        out.append(("icosphere(6)", TriMesh.icosphere(6)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--iterations", type=int, default=5, help="ARAP iterations per frame while dragging")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    try:
        import sksparse  # noqa: F401

        backend = "CHOLMOD (scikit-sparse)"
    except ImportError:
        backend = "SuperLU (scikit-sparse not installed)"
    lines = [
        "# Deformation: geodesia.surface.deform vs libigl",
        "",
        (f"`python benchmarks/bench_deform.py{' --quick' if args.quick else ''}` on {_dt.date.today()}, "
         f"{platform.processor() or platform.machine()}, Python {platform.python_version()}, numpy {np.__version__}, "
         f"scipy {scipy.__version__}; factorisations: {backend}. {args.frames} frames, {args.iterations} ARAP iterations "
         f"per frame, median of {args.repeat}. See the script's docstring for the scenario."),
        "",
        "| mesh | vertices | method | construct (ms) | per frame (ms) | notes |",
        "|---|---|---|---|---|---|",
    ]
    for name, mesh in meshes(args.quick):
        rows = bench_mesh(name, mesh, args)
        print("\n".join(rows), flush=True)
        lines += rows
    RESULTS.write_text("\n".join(lines) + "\n")
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
