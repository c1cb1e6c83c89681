"""Disk-topology meshes for the surface tests, made by the tests themselves."""

from __future__ import annotations

import numpy as np
from scipy.spatial import Delaunay

from geodesia import TriMesh
from geodesia.surface.measures import signed_areas


def hemisphere() -> TriMesh:
    """The upper half (z > -0.01) of an icosphere: a disk with a jagged boundary."""
    sphere = TriMesh.icosphere(3)
    keep = (sphere.vertices[sphere.faces][:, :, 2] > -0.01).all(axis=1)
    used, faces = np.unique(sphere.faces[keep], return_inverse=True)
    return TriMesh(sphere.vertices[used], faces.reshape(-1, 3))


def cut_cylinder(n_around: int = 24, n_up: int = 8, opening: float = 0.3) -> TriMesh:
    """A prism-shaped cylinder of radius 1 and height 2, cut open along a strip of ``opening``
    radians: developable (the faces unroll isometrically onto a rectangle)."""
    theta = np.linspace(0, 2 * np.pi - opening, n_around)
    z = np.linspace(0, 2, n_up)
    t, h = np.meshgrid(theta, z, indexing="ij")
    pts = np.stack([np.cos(t), np.sin(t), h], axis=-1).reshape(-1, 3)
    idx = np.arange(n_around * n_up).reshape(n_around, n_up)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel()
    return TriMesh(pts, np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)]))


def flat_disk(k: int = 48, seed: int = 0) -> TriMesh:
    """A flat disk: k vertices evenly on the unit circle, a jittered grid inside, Delaunay."""
    rng = np.random.default_rng(seed)
    angle = 2 * np.pi * np.arange(k) / k
    rim = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    g = np.linspace(-0.8, 0.8, 13)
    inner = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    inner = inner[np.linalg.norm(inner, axis=1) < 0.8]
    inner = inner + rng.uniform(-0.04, 0.04, inner.shape)
    pts = np.concatenate([rim, inner])
    tri = Delaunay(pts).simplices
    flip = signed_areas(pts, tri) < 0
    tri[flip] = tri[flip][:, [0, 2, 1]]
    return TriMesh(np.column_stack([pts, np.zeros(len(pts))]), tri)
