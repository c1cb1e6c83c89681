"""Metric conformity of anisotropic image meshes, side by side with MMG2D (issue 18).

    python benchmarks/bench_conformity.py

Writes benchmarks/RESULTS_conformity.md. The metric is a front along a circle (radius 80 on
the 256 x 256 pixel square): across it the size falls from 12 to ``h_min`` pixels with a
Gaussian profile ``h_n = h_min + (12 - h_min) (1 - exp(-((r - 80) / 12)^2))``, along it 12 (the
front's anisotropy is 12 / h_min). MMG2D (mmgpy) adapts a uniform Delaunay mesh of the square
to the metric given at its vertices (no gradation, ``hgrad=-1``); geodesia meshes the square
with as many vertices: anisotropic farthest points from the corners under the same metric on
the pixel grid and the geodesic Delaunay triangles conformed to the square
(``meshing.mesh_image``). Both are measured in the same metric: the share of edges whose
metric length (the mean of ``sqrt(e^T M e)`` at 9 points along the edge) lies in
``[1/sqrt 2, sqrt 2]``, the median length, and the meshes' smallest angles in the metric.
"""

from __future__ import annotations

import platform
import time
from pathlib import Path

import numpy as np
from scipy.spatial import Delaunay

from geodesia import meshing

HERE = Path(__file__).resolve().parent
N = 256
R, WIDTH, H_MAX = 80.0, 12.0, 12.0


def tensors(p: np.ndarray, h_min: float) -> np.ndarray:
    """The metric at points p (row, col): eigenvalue 1/h^2 across and along the front."""
    d = p - (N - 1) / 2
    r = np.linalg.norm(d, axis=1)
    nrm = d / np.maximum(r, 1e-9)[:, None]
    tan = np.c_[-nrm[:, 1], nrm[:, 0]]
    hn = h_min + (H_MAX - h_min) * (1 - np.exp(-(((r - R) / WIDTH) ** 2)))
    return (nrm[:, :, None] * nrm[:, None, :]) / hn[:, None, None] ** 2 + (tan[:, :, None] * tan[:, None, :]) / H_MAX**2


def edges(faces: np.ndarray) -> np.ndarray:
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    return np.unique(e, axis=0)


def metric_lengths(points: np.ndarray, faces: np.ndarray, h_min: float) -> np.ndarray:
    e = edges(faces)
    a, b = points[e[:, 0]], points[e[:, 1]]
    v = b - a
    out = np.zeros(len(e))
    for t in np.linspace(0, 1, 9):
        m = tensors(a + t * v, h_min)
        out += np.sqrt(np.einsum("ei,eij,ej->e", v, m, v))
    return out / 9


def metric_angles(points: np.ndarray, faces: np.ndarray, h_min: float) -> np.ndarray:
    """Each triangle's smallest angle (degrees) in the metric at its centroid."""
    m = tensors(points[faces].mean(axis=1), h_min)
    w, q = np.linalg.eigh(m)
    half = np.einsum("fij,fj,fkj->fik", q, np.sqrt(w), q)  # M^(1/2): the metric's Euclidean frame
    p = np.einsum("fij,fkj->fki", half, points[faces])
    ang = []
    for k in range(3):
        u, v = p[:, (k + 1) % 3] - p[:, k], p[:, (k + 2) % 3] - p[:, k]
        c = np.einsum("fi,fi->f", u, v) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
        ang.append(np.degrees(np.arccos(np.clip(c, -1, 1))))
    return np.min(ang, axis=0)


def mmg(h_min: float) -> tuple[np.ndarray, np.ndarray, float]:
    import mmgpy

    g = np.linspace(0, N - 1, 65)
    rr, cc = np.meshgrid(g, g, indexing="ij")
    p = np.c_[rr.ravel(), cc.ravel()]
    mesh = mmgpy.MmgMesh2D(p.astype(np.float64), Delaunay(p).simplices.astype(np.int32))
    m = tensors(p, h_min)
    mesh.set_field("tensor", np.c_[m[:, 0, 0], m[:, 0, 1], m[:, 1, 1]])
    t = time.perf_counter()
    mesh.remesh(verbose=-1, hgrad=-1, hmin=0.1, hmax=1.5 * H_MAX)  # without hmin/hmax MMG keeps the input's sizes
    return np.asarray(mesh.get_vertices()), np.asarray(mesh.get_triangles()), time.perf_counter() - t


def ours(n: int, h_min: float) -> tuple[np.ndarray, np.ndarray, float]:
    rr, cc = np.mgrid[:N, :N]
    grid = tensors(np.c_[rr.ravel(), cc.ravel()].astype(float), h_min).reshape(N, N, 2, 2)
    t = time.perf_counter()
    m = meshing.mesh_image(np.zeros((N, N)), n, metric=grid)
    return m.points, m.faces, time.perf_counter() - t


def row(name: str, pts: np.ndarray, faces: np.ndarray, secs: float, h_min: float) -> str:
    lengths = metric_lengths(pts, faces, h_min)
    good = float(np.mean((lengths >= 2**-0.5) & (lengths <= 2**0.5)))
    ang = metric_angles(pts, faces, h_min)
    return (f"| {name} | {len(pts)} | {len(faces)} | {100 * good:.1f} % | {np.median(lengths):.2f} | "
            f"{np.quantile(lengths, 0.05):.2f}-{np.quantile(lengths, 0.95):.2f} | {np.median(ang):.1f} | {100 * np.mean(ang < 20):.1f} % | {secs:.2f} |")  # fmt: skip


def main() -> None:
    import mmgpy

    lines = [
        "# Metric conformity: geodesia's anisotropic image meshes and MMG2D",
        "",
        f"`python benchmarks/bench_conformity.py` on {time.strftime('%Y-%m-%d')}, {platform.machine()}, 2 cores (shared: times "
        f"indicative, single runs); mmgpy {getattr(mmgpy, '__version__', '?')} (MMG {getattr(mmgpy, 'MMG_VERSION', '?')}).",
        "",
        "A front along a circle of radius 80 px on the 256^2 square: size across it from 12 px down to `h_min` (Gaussian profile,",
        "width 12 px), 12 px along it. MMG2D adapts a uniform mesh to the metric (no gradation, hmin 0.1, hmax 18); geodesia meshes with as many",
        "vertices (anisotropic farthest points from the corners, geodesic Delaunay triangles conformed to the square). Both",
        "measured in the same metric: edges with metric length in [1/sqrt 2, sqrt 2], the length's median and 5-95 % range,",
        "and each triangle's smallest angle in the metric (median, share below 20 degrees).",
        "",
        "| h_min (anisotropy) | mesher | vertices | triangles | edges in [0.71, 1.41] | median length | 5-95 % | median min angle | min angle < 20 deg | seconds |",
        "|---|---|---:|---:|---:|---:|---|---:|---:|---:|",
    ]
    for h_min in (3.0, 1.5, 0.75):
        vp, vf, vt = mmg(h_min)
        op, of, ot = ours(len(vp), h_min)
        tag = f"{h_min:g} ({H_MAX / h_min:g}x)"
        for name, (p, f, t) in (("MMG2D", (vp, vf, vt)), ("geodesia", (op, of, ot))):
            lines.append(f"| {tag} " + row(name, p, f, t, h_min))
            print(lines[-1], flush=True)
    (HERE / "RESULTS_conformity.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
