"""Obtuse triangles: the naive update is not causal there; unfolding (Kimmel-Sethian) is.

On a flat lattice of 153-degree isosceles triangles the exact distance is Euclidean.
Measured (41 x 121 points, source in the middle), max / mean error:
naive 7.1 / 2.2, unfolded 0.26 / 0.076 (linear update), 3.2e-3 / 8.6e-6 with virtual
sources; distances reach 21.7.
"""

from __future__ import annotations

import numpy as np
import pytest
from mesh.cases import great_circle, needle_lattice, perturbed_sphere

import geodesia


@pytest.fixture(scope="module")
def lattice():
    return needle_lattice()


def test_every_face_is_obtuse(lattice):
    assert (np.degrees(lattice.angles.max(axis=1)) > 150).all()
    metric = geodesia.MeshMetric(lattice)
    assert metric.n_obtuse == lattice.n_faces
    assert metric.n_unsplit < 0.01 * lattice.n_faces  # only along the border


@pytest.mark.parametrize("factoring", [False, True])
def test_naive_update_fails_unfolding_passes(lattice, factoring):
    source = 60 * 41 + 20
    exact = np.linalg.norm(lattice.vertices - lattice.vertices[source], axis=1)
    naive = geodesia.march(geodesia.MeshMetric(lattice, unfolding=False), source, factoring=factoring).distance
    unfolded = geodesia.march(lattice, source, factoring=factoring).distance
    e_naive, e_unf = np.abs(naive - exact), np.abs(unfolded - exact)
    assert exact.max() == pytest.approx(21.69, abs=0.01)
    assert e_naive.max() > 5.0 and e_naive.mean() > 1.5  # 25 % and more of the distance
    assert e_unf.max() < (0.3 if not factoring else 4.5e-3)  # measured 0.257, 3.19e-3
    assert e_unf.mean() < (0.08 if not factoring else 1.2e-5)  # measured 0.0762, 8.57e-6


def test_perturbed_sphere(lattice):
    gdist = pytest.importorskip("gdist")
    mesh = perturbed_sphere(4, 0.35, seed=0)
    metric = geodesia.MeshMetric(mesh)
    assert metric.n_obtuse > 0.15 * 3 * mesh.n_faces / 3  # a corner in ~half the faces
    exact = gdist.compute_gdist(mesh.vertices, mesh.faces.astype(np.int32), np.array([0], dtype=np.int32))
    naive = geodesia.march(geodesia.MeshMetric(mesh, unfolding=False), 0, factoring=False).distance
    unfolded = geodesia.march(mesh, 0).distance
    assert np.abs(unfolded - exact).mean() < 0.5 * np.abs(naive - exact).mean()
    assert np.abs(unfolded - exact).max() < 0.6 * np.abs(naive - exact).max()
    assert np.abs(unfolded - great_circle(mesh, 0)).max() < 0.15


def test_iterative_scheme_agrees_with_fast_marching(lattice):
    """The Gauss-Seidel fixed point of the same (causal) update is the fast-marching map."""
    source = 60 * 41 + 20
    for factoring in (False, True):
        fm = geodesia.march(lattice, source, factoring=factoring)
        it = geodesia.march(lattice, source, factoring=factoring, method="iterative", max_sweeps=400)
        assert it.stop == "complete" and it.sweeps < 400
        assert np.abs(fm.distance - it.distance).max() < (1e-9 if not factoring else 2e-3)
