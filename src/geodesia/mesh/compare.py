"""Comparing surfaces: the symmetric Hausdorff distance between two triangle meshes."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .trimesh import TriMesh

__all__ = ["hausdorff_distance"]


def _surface_samples(mesh: TriMesh, per_face: int) -> np.ndarray:
    """Points on every face: a barycentric lattice with ``per_face`` points per side."""
    k = max(int(per_face), 1)
    i, j = np.meshgrid(np.arange(k + 1), np.arange(k + 1), indexing="ij")
    keep = i + j <= k
    b = np.stack([i[keep], j[keep], k - i[keep] - j[keep]], axis=1) / k
    tri = mesh.vertices[mesh.faces]  # (m, 3, 3)
    return np.einsum("sb,mbd->msd", b, tri).reshape(-1, 3)


def _point_triangle_distance(p: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Distance from points p (k, 3) to triangles tri (k, 3, 3), exactly (Ericson's method)."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = np.einsum("ij,ij->i", ab, ap), np.einsum("ij,ij->i", ac, ap)
    bp = p - b
    d3, d4 = np.einsum("ij,ij->i", ab, bp), np.einsum("ij,ij->i", ac, bp)
    cp = p - c
    d5, d6 = np.einsum("ij,ij->i", ab, cp), np.einsum("ij,ij->i", ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(invalid="ignore", divide="ignore"):
        denom = va + vb + vc
        v, w = vb / denom, vc / denom
        q = a + ab * v[:, None] + ac * w[:, None]  # inside the face
        t_ab = d1 / (d1 - d3)
        t_ac = d2 / (d2 - d6)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
    out = q
    cases = [
        ((d1 <= 0) & (d2 <= 0), a),
        ((d3 >= 0) & (d4 <= d3), b),
        ((d6 >= 0) & (d5 <= d6), c),
        ((vc <= 0) & (d1 >= 0) & (d3 <= 0), a + ab * t_ab[:, None]),
        ((vb <= 0) & (d2 >= 0) & (d6 <= 0), a + ac * t_ac[:, None]),
        ((va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0), b + (c - b) * t_bc[:, None]),
    ]
    done = np.zeros(len(p), dtype=bool)
    for cond, point in cases:
        use = cond & ~done
        out = np.where(use[:, None], point, out)
        done |= use
    return np.linalg.norm(p - out, axis=1)


def _one_sided(points: np.ndarray, mesh: TriMesh, k: int = 8) -> np.ndarray:
    """Distance from points to the surface of mesh: exact distance to the faces around the
    k nearest face centroids (enough for meshes without thin features below that scale)."""
    tri = mesh.vertices[mesh.faces]
    tree = cKDTree(tri.mean(axis=1))
    k = min(k, mesh.n_faces)
    _, near = tree.query(points, k=k)
    near = near.reshape(len(points), k)
    best = np.full(len(points), np.inf)
    for j in range(k):
        best = np.minimum(best, _point_triangle_distance(points, tri[near[:, j]]))
    return best


def hausdorff_distance(a: TriMesh, b: TriMesh, *, per_face: int = 4) -> float:
    """Symmetric Hausdorff distance between two surfaces (sampled on a lattice per face).

    Each surface is sampled with ``per_face`` points per face side; each sample's exact
    distance to the other surface is taken to the faces around its nearest face centroids.

    Examples
    --------
    >>> import geodesia
    >>> s = geodesia.TriMesh.icosphere(3)
    >>> round(hausdorff_distance(s, s), 12)
    0.0
    """
    for name, m in (("a", a), ("b", b)):
        if not isinstance(m, TriMesh):
            raise TypeError(f"{name}: expected a TriMesh, got {type(m).__name__}")
    pa, pb = _surface_samples(a, per_face), _surface_samples(b, per_face)
    return float(max(_one_sided(pa, b).max(), _one_sided(pb, a).max()))
