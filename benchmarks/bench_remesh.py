"""Curvature-adapted anisotropic remeshing against uniform geodesic remeshing (issue 18):
the Hausdorff distance to the input at the same vertex count.

    python benchmarks/bench_remesh.py [--sizes 500 1500]

Writes benchmarks/RESULTS_remesh.md. Both remeshes are geodesic farthest points and their
geodesic Delaunay faces without Lloyd relaxation (``relax=0``): ``geodesia.geodesic_remesh``
in the surface's own metric, ``geodesia.meshing.remesh_surface`` in its curvature metric
(anisotropy 4). Hausdorff distances (``geodesia.mesh.compare.hausdorff_distance``, both
ways, 4 samples per face) are over the input's bounding-box diagonal.
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np

import geodesia
from geodesia.mesh.compare import hausdorff_distance
from geodesia.meshing import remesh_surface

HERE = Path(__file__).resolve().parent
DATA = HERE.parents[1] / "shared" / "datasets" / "libigl_tutorial_meshes"


def meshes() -> dict[str, geodesia.TriMesh]:
    sphere = geodesia.TriMesh.icosphere(5)
    out = {"ellipsoid 1 x 1 x 3 (icosphere 5)": geodesia.TriMesh(sphere.vertices * [1.0, 1.0, 3.0], sphere.faces)}
    for name in ("bunny.off", "fertility.off", "cheburashka.off"):
        if (DATA / name).exists():
            out[name] = geodesia.io.read_mesh(DATA / name)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[500, 1500])
    args = ap.parse_args()
    rows = ["| mesh (vertices) | n | uniform: Hausdorff / diagonal | curvature-adapted | ratio | seconds (uniform / adapted) |",
            "|---|---:|---:|---:|---:|---|"]  # fmt: skip
    ratios = []
    for name, m in meshes().items():
        diag = float(np.linalg.norm(np.ptp(m.vertices, axis=0)))
        for n in args.sizes:
            res = {}
            for kind, fn in (("uniform", lambda: geodesia.geodesic_remesh(m, n, relax=0)), ("adapted", lambda: remesh_surface(m, n))):
                t = time.perf_counter()
                try:
                    out = fn()
                    res[kind] = (hausdorff_distance(m, out) / diag, time.perf_counter() - t)
                except ValueError as exc:
                    res[kind] = (None, f"fails ({str(exc).split(' samples ')[-1].split(';')[0]})")
            (hu, tu), (ha, ta) = res["uniform"], res["adapted"]
            fmt = lambda h, t: f"{h:.4f}" if h is not None else str(t)  # noqa: E731
            ratio = f"{hu / ha:.2f}x" if hu is not None and ha is not None else "-"
            if hu is not None and ha is not None:
                ratios.append(hu / ha)
            secs = " / ".join(f"{x:.1f}" if isinstance(x, float) else "-" for x in (tu, ta))
            rows.append(f"| {name} ({m.n_vertices}) | {n} | {fmt(hu, tu)} | {fmt(ha, ta)} | {ratio} | {secs} |")
            print(rows[-1], flush=True)
    lines = [
        "# Curvature-adapted remeshing against uniform geodesic remeshing",
        "",
        f"`python benchmarks/bench_remesh.py --sizes {' '.join(map(str, args.sizes))}` on {time.strftime('%Y-%m-%d')}, "
        f"{platform.machine()}, 2 cores (shared; times are single runs, indicative).",
        "",
        "Hausdorff distance to the input (both ways) over its bounding-box diagonal, at the same vertex count;",
        "ratio = uniform / adapted (above 1: the curvature-adapted mesh is closer).",
        "",
        *rows,
        "",
        f"Median ratio {np.median(ratios):.2f}x over {len(ratios)} cases (range {min(ratios):.2f}-{max(ratios):.2f}x).",
    ]
    (HERE / "RESULTS_remesh.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
