"""Bending-invariant 3-D retrieval with geodesic statistics on meshes (issue 21).

    python benchmarks/bench_shapes3d.py [--sources 64]

Writes benchmarks/RESULTS_shapes3d.md. The set: the three cat poses of Sumner's
deformation-transfer data (one shape, articulated), the two camels and the two cows of the
libigl / Peyre mesh folders (the same animal, other tessellations), and ten other meshes as
distractors, all in ../shared/datasets. Each mesh is described by
``shapes.describe_mesh`` (mesh fast marching from farthest-point sources, distances over
sqrt(area), area-weighted quantiles of eccentricity, mean and median distance) and compared
with ``shapes.mesh_descriptor_distance`` (summed 1-D Wasserstein). For each mesh of a class
of two or more: the rank of its nearest same-class mesh among all the others (1: the
nearest of all is of its class).
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np

from geodesia.io import read_mesh
from geodesia.shapes import describe_mesh, mesh_descriptor_distance

HERE = Path(__file__).resolve().parent
DATA = HERE.parents[1] / "shared" / "datasets"
SET = {
    "cat-reference": ("cat", "sumner_deformation_transfer_poses/cat-reference.obj"),
    "cat-01": ("cat", "sumner_deformation_transfer_poses/cat-01.obj"),
    "cat-05": ("cat", "sumner_deformation_transfer_poses/cat-05.obj"),
    "camel (Peyre)": ("camel", "peyre_meshes/camel.off"),
    "camel_b (libigl)": ("camel", "libigl_tutorial_meshes/camel_b.obj"),
    "cow (Peyre)": ("cow", "peyre_meshes/cow.off"),
    "cow (libigl)": ("cow", "libigl_tutorial_meshes/cow.off"),
    "horse": ("horse", "peyre_meshes/horse.off"),
    "elephant": ("elephant", "peyre_meshes/elephant-50kv.off"),
    "bunny": ("bunny", "libigl_tutorial_meshes/bunny.off"),
    "fertility": ("fertility", "libigl_tutorial_meshes/fertility.off"),
    "lion": ("lion", "libigl_tutorial_meshes/lion.off"),
    "cheburashka": ("cheburashka", "libigl_tutorial_meshes/cheburashka.off"),
    "mannequin": ("mannequin", "peyre_meshes/mannequin.off"),
    "beetle": ("beetle", "peyre_meshes/beetle.off"),
    "mushroom": ("mushroom", "peyre_meshes/mushroom.off"),
    "venus": ("venus", "peyre_meshes/venus.off"),
}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sources", type=int, default=64)
    args = ap.parse_args()
    names, labels, descs, secs, sizes = [], [], [], [], []
    for name, (label, rel) in SET.items():
        path = DATA / rel
        if not path.exists():
            continue
        mesh = read_mesh(path, repair=True)
        t = time.perf_counter()
        descs.append(describe_mesh(mesh, args.sources))
        secs.append(time.perf_counter() - t)
        names.append(name)
        labels.append(label)
        sizes.append(mesh.n_vertices)
        print(f"{name}: {mesh.n_vertices} vertices, {secs[-1]:.2f} s", flush=True)
    n = len(names)
    lab = np.array(labels)
    summary = []
    for kind in ("chi_square",):  # the other kind: its table below is the default's
        dk = np.array([[mesh_descriptor_distance(descs[i], descs[j], kind=kind) for j in range(n)] for i in range(n)])
        rk = [1 + min([j for j in np.argsort(dk[i]) if j != i].index(j) for j in range(n) if j != i and lab[j] == lab[i])
              for i in range(n) if (lab == lab[i]).sum() > 1]  # fmt: skip
        summary.append(f"With `kind=\"{kind}\"` (histograms): top-1 {sum(r == 1 for r in rk)} of {len(rk)}, mean rank {np.mean(rk):.2f}.")
    d = np.array([[mesh_descriptor_distance(descs[i], descs[j]) for j in range(n)] for i in range(n)])
    rows, ranks = [], []
    for i in range(n):
        same = [j for j in range(n) if j != i and lab[j] == lab[i]]
        if not same:
            continue
        order = [j for j in np.argsort(d[i]) if j != i]
        rank = 1 + min(order.index(j) for j in same)
        ranks.append(rank)
        nearest = order[0]
        rows.append(f"| {names[i]} | {lab[i]} | {rank} | {names[nearest]} ({d[i, nearest]:.4f}) | "
                    f"{min(d[i, j] for j in same):.4f} | {min(d[i, j] for j in range(n) if lab[j] != lab[i]):.4f} |")  # fmt: skip
    top1 = float(np.mean(np.array(ranks) == 1))
    lines = [
        "# Bending-invariant 3-D retrieval (geodesic statistics on meshes)",
        "",
        f"`python benchmarks/bench_shapes3d.py --sources {args.sources}` on {time.strftime('%Y-%m-%d')}, {platform.machine()}, "
        "2 cores (shared: times indicative, single runs).",
        "",
        f"{n} meshes of ../shared/datasets ({min(sizes)}-{max(sizes)} vertices): three cat poses (one animal, articulated), two "
        "camels and two cows (the same animal in two tessellations) and the others as distractors. Descriptor: "
        "`shapes.describe_mesh` (quantiles of per-vertex eccentricity, mean and median geodesic distance over sqrt(area)); "
        "distance: `shapes.mesh_descriptor_distance` (summed 1-D Wasserstein).",
        "",
        "| query | class | rank of the nearest same-class mesh | nearest mesh (distance) | nearest same-class | nearest other class |",
        "|---|---|---:|---|---:|---:|",
        *rows,
        "",
        f"Top-1 (the nearest mesh is of the query's class): {sum(r == 1 for r in ranks)} of {len(ranks)} queries ({100 * top1:.0f} %); "
        f"mean rank {np.mean(ranks):.2f}. Describing a mesh took {np.median(secs):.2f} s (median; {min(secs):.2f}-{max(secs):.2f} s).",
        *summary,
    ]
    (HERE / "RESULTS_shapes3d.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
