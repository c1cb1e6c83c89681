"""geodesia.embedding and the surface modules built on it, against scikit-learn, in one run.

    python benchmarks/bench_embedding.py [--repeat 3]

Writes RESULTS_embedding.md beside this script. Three parts, as issue 20 asks:

- flattening of a developable surface: the swiss-roll mesh of ``geodesia.data.swiss_roll``
  (60 x 15 vertices); the geodesic distances by mesh fast marching once (timed apart), then
  geodesia's ``smacof`` and ``mds`` against scikit-learn's ``MDS`` (metric, precomputed,
  ``init="random"`` with ``n_init=4`` and ``init="classical_mds"``) on the same matrix:
  time (median of --repeat), normalised stress (Kruskal's stress-1, computed the same way
  for all), and the RMS residual to the exact unrolled sheet after the best rigid motion;
- Isomap of an image library (one image translated over a 12 x 12 grid of offsets, 48 x 48
  pixels): geodesia's ``isomap`` against ``sklearn.manifold.Isomap`` (same k), time and the
  residual of an affine fit of the embedding to the offsets;
- canonical forms (``surface.canonical_form``, 300 landmarks) of Sumner's cat poses and of
  the camel and horse of ../shared/datasets: time, stress, and the form distances.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from datetime import date
from pathlib import Path

import numpy as np
import scipy.ndimage as ndi

HERE = Path(__file__).resolve().parent
DATASETS = HERE.parent / ".." / "shared" / "datasets"


def _median_time(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def _rigid_residual(x, y):
    a, b = x - x.mean(axis=0), y - y.mean(axis=0)
    U, _, Vt = np.linalg.svd(a.T @ b)
    return float(np.sqrt(np.mean(np.sum((a @ U @ Vt - b) ** 2, axis=1))))


def _affine_residual(x, y):
    A = np.c_[x, np.ones(len(x))]
    fit, *_ = np.linalg.lstsq(A, y, rcond=None)
    return float(np.sqrt(np.mean(np.sum((A @ fit - y) ** 2, axis=1))))


def part_flatten(repeat):
    from sklearn.manifold import MDS

    from geodesia.data import swiss_roll
    from geodesia.embedding import distance_matrix, mds, normalized_stress, smacof

    mesh, sheet = swiss_roll(60, 15)
    t_dist, D = _median_time(lambda: distance_matrix(mesh, np.arange(mesh.n_vertices)), repeat)
    runs = {
        "geodesia smacof": lambda: smacof(D, 2).coords,
        "geodesia mds": lambda: mds(D, 2).coords,
        "sklearn MDS, random init, n_init=4": lambda: MDS(2, metric="precomputed", init="random", n_init=4,
                                                           random_state=0).fit(D).embedding_,  # fmt: skip
        "sklearn MDS, classical_mds init": lambda: MDS(2, metric="precomputed", init="classical_mds", n_init=1,
                                                        random_state=0).fit(D).embedding_,  # fmt: skip
    }
    rows = []
    for name, fn in runs.items():
        t, x = _median_time(fn, repeat)
        rows.append((name, t, normalized_stress(x, D), _rigid_residual(x, sheet)))
        print(f"flatten {name}: {t * 1e3:.1f} ms, stress {rows[-1][2]:.3g}, residual {rows[-1][3]:.3g}", flush=True)
    base = rows[0][1]
    lines = [
        f"## Flattening a developable surface ({mesh.n_vertices} vertices, sheet {np.ptp(sheet[:, 0]):.1f} x "
        f"{np.ptp(sheet[:, 1]):.1f})",
        "",
        f"All-pairs geodesic distances by mesh fast marching: {t_dist * 1e3:.0f} ms ({mesh.n_vertices} marches, "
        f"{os.cpu_count()} threads). Then, on the same matrix:",
        "",
        "| method | ms | time / geodesia smacof | normalised stress | rigid residual to the sheet |",
        "|---|---|---|---|---|",
        *[f"| {n} | {t * 1e3:.1f} | {t / base:.2f} | {s:.3g} | {r:.3g} |" for n, t, s, r in rows],
        "",
    ]
    return lines


def _library(steps=12):
    base = np.zeros((48, 48))
    base[14:22, 12:26] = 1.0
    base[18:30, 16:20] = 1.0
    base = ndi.gaussian_filter(base, 2.0)
    offsets = np.array([(i, j) for i in range(steps) for j in range(steps)], dtype=float)
    return np.stack([ndi.shift(base, o, order=1) for o in offsets]).reshape(len(offsets), -1), offsets


def part_isomap(repeat):
    from sklearn.manifold import Isomap

    from geodesia.embedding import isomap, laplacian_eigenmaps

    X, offsets = _library()
    runs = {
        "geodesia isomap": lambda: isomap(X, 8, 2).coords,
        "sklearn Isomap": lambda: Isomap(n_neighbors=8, n_components=2).fit_transform(X),
        "geodesia laplacian_eigenmaps": lambda: laplacian_eigenmaps(X, 8, 2).coords,
    }
    rows = []
    for name, fn in runs.items():
        t, x = _median_time(fn, repeat)
        rows.append((name, t, _affine_residual(x, offsets)))
        print(f"isomap {name}: {t * 1e3:.1f} ms, residual {rows[-1][2]:.3g}", flush=True)
    return [
        f"## Isomap of an image library ({len(X)} images of {X.shape[1]} pixels, offsets on a 12 x 12 grid of step 1)",
        "",
        "| method | ms | time / geodesia isomap | affine residual (pixels) |",
        "|---|---|---|---|",
        *[f"| {n} | {t * 1e3:.1f} | {t / rows[0][1]:.2f} | {r:.3g} |" for n, t, r in rows],
        "",
    ]


def part_canonical(repeat):
    from geodesia.io import read_mesh
    from geodesia.surface import canonical_form, form_distances

    paths = {
        "cat-reference": DATASETS / "sumner_deformation_transfer_poses" / "cat-reference.obj",
        "cat-01": DATASETS / "sumner_deformation_transfer_poses" / "cat-01.obj",
        "cat-05": DATASETS / "sumner_deformation_transfer_poses" / "cat-05.obj",
        "camel": DATASETS / "peyre_meshes" / "camel.off",
        "horse": DATASETS / "peyre_meshes" / "horse.off",
    }
    present = {k: p for k, p in paths.items() if p.exists()}
    if len(present) < 3:
        return ["## Canonical forms", "", f"skipped: the meshes are not under {DATASETS}", ""]
    forms, rows = [], []
    for name, path in present.items():
        mesh = read_mesh(path, repair=True)
        t, f = _median_time(lambda m=mesh: canonical_form(m, n_landmarks=min(300, m.n_vertices)), repeat)
        forms.append(f)
        rows.append((name, mesh.n_vertices, t, f.stress))
        print(f"canonical {name}: {t:.2f} s, stress {f.stress:.3g}", flush=True)
    t_cmp, D = _median_time(lambda: form_distances(forms), 1)
    names = list(present)
    lines = [
        "## Canonical forms (bending invariants)",
        "",
        "| mesh | vertices | s | normalised stress |",
        "|---|---|---|---|",
        *[f"| {n} | {v} | {t:.2f} | {s:.3g} |" for n, v, t, s in rows],
        "",
        f"Form distances (symmetric mean closest-point distance after alignment, forms scaled to unit RMS radius; "
        f"all pairs in {t_cmp:.1f} s):",
        "",
        "| | " + " | ".join(names) + " |",
        "|---|" + "---|" * len(names),
        *[f"| {a} | " + " | ".join(f"{D[i, j]:.3f}" for j in range(len(names))) + " |" for i, a in enumerate(names)],
        "",
    ]
    nearest = [names[int(np.argsort(D[i])[1])] for i in range(len(names))]
    lines += ["Nearest form of each: " + ", ".join(f"{a} -> {b}" for a, b in zip(names, nearest, strict=True)) + ".", ""]
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    import sklearn

    lines = [
        "# geodesia.embedding against scikit-learn",
        "",
        f"`python benchmarks/bench_embedding.py --repeat {args.repeat}`, {date.today()}, Python {platform.python_version()}, "
        f"scikit-learn {sklearn.__version__}, {platform.machine()}, {os.cpu_count()} cores. Times: medians of "
        f"{args.repeat} runs in this process. Normalised stress: sqrt(sum (|x_i - x_j| - D_ij)^2 / sum D_ij^2) over all "
        "pairs, computed by `geodesia.embedding.normalized_stress` for every method.",
        "",
    ]
    for part in (part_flatten, part_isomap, part_canonical):
        lines += part(args.repeat)
    (HERE / "RESULTS_embedding.md").write_text("\n".join(lines), encoding="utf-8")
    print(f"wrote {HERE / 'RESULTS_embedding.md'}")


if __name__ == "__main__":
    main()
