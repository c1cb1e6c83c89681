"""Meshes for the mesh tests: closed forms, obtuse lattices and the shared data sets."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from geodesia import TriMesh
from geodesia.io import read_mesh

DATASETS = Path(__file__).resolve().parents[2] / ".." / "shared" / "datasets"


def dataset_mesh(name: str) -> TriMesh | None:
    """A mesh of ../shared/datasets (libigl tutorial or Peyre's meshes), or None if absent."""
    for folder in ("libigl_tutorial_meshes", "peyre_meshes"):
        path = DATASETS / folder / f"{name}.off"
        if path.exists():
            return read_mesh(path, repair=True)
    return None


def great_circle(mesh: TriMesh, source: int) -> np.ndarray:
    """Great-circle distance on the unit sphere from a vertex."""
    v = mesh.vertices / np.linalg.norm(mesh.vertices, axis=1, keepdims=True)
    return np.arccos(np.clip(v @ v[source], -1.0, 1.0))


def needle_lattice(nx: int = 41, ny: int = 121, hy: float = 0.12) -> TriMesh:
    """Flat mesh of isosceles triangles with a 153 degree apex (every face is obtuse).

    Rows of points ``hy`` apart, every other row shifted by half a unit: the exact
    geodesic distance is the Euclidean distance (a convex flat domain).
    """
    j, i = np.mgrid[0:ny, 0:nx]
    pts = np.stack([i + 0.5 * (j % 2), j * hy, np.zeros_like(i, dtype=float)], axis=-1).reshape(-1, 3)
    idx = np.arange(nx * ny).reshape(ny, nx)
    faces = []
    for r in range(ny - 1):
        a, b, c, d = idx[r, :-1], idx[r, 1:], idx[r + 1, :-1], idx[r + 1, 1:]
        if r % 2 == 0:
            faces += [np.stack([a, b, c], 1), np.stack([b, d, c], 1)]
        else:
            faces += [np.stack([a, d, c], 1), np.stack([a, b, d], 1)]
    return TriMesh(pts, np.concatenate(faces))


def perturbed_sphere(subdivisions: int = 4, amount: float = 0.35, seed: int = 0) -> TriMesh:
    """Unit icosphere whose vertices moved tangentially at random (many obtuse faces)."""
    base = TriMesh.icosphere(subdivisions)
    rng = np.random.default_rng(seed)
    h = base.edge_lengths.mean()
    v = base.vertices + amount * h * rng.normal(size=base.vertices.shape)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return TriMesh(v, base.faces)


def flat_grid(n: int = 21, size: float = 2.0) -> TriMesh:
    """Flat square [-size/2, size/2]^2 in the plane z = 0, right triangles."""
    t = np.linspace(-size / 2, size / 2, n)
    y, x = np.meshgrid(t, t, indexing="ij")
    pts = np.stack([x.ravel(), y.ravel(), np.zeros(n * n)], axis=1)
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    return TriMesh(pts, np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)]))
