"""Mesh fast marching on the unit icosphere against the great-circle distance, and against
exact polyhedral distances (gdist, MMP) on the icosphere and on scanned meshes.

Measured (default scheme: unfolding + curvature-corrected virtual sources), max / mean
error against the great-circle distance, source at a vertex:

    vertices   642      2,562    10,242   40,962   163,842
    max        3.8e-2   1.9e-2   9.3e-3   4.6e-3   2.3e-3     (first order: the antipodal cusp)
    mean       2.3e-3   5.8e-4   1.5e-4   3.7e-5   9.3e-6     (second order)

potpourri3d's fast marching: 1.1e-2 / 5.7e-3 at 40,962 vertices (ANCHORS.md).
"""

from __future__ import annotations

import numpy as np
import pytest
from mesh.cases import dataset_mesh, great_circle

import geodesia
from geodesia import TriMesh


@pytest.fixture(scope="module")
def gdist():
    """gdist (exact polyhedral distances, MMP): ``pip install --no-binary gdist gdist``."""
    return pytest.importorskip("gdist")


@pytest.fixture(scope="module")
def spheres():
    return {k: TriMesh.icosphere(k) for k in (3, 4, 5, 6)}


def sphere_errors(mesh, source=0, **kw):
    e = np.abs(geodesia.march(mesh, source, **kw).distance - great_circle(mesh, source))
    return e.max(), e.mean()


def test_icosphere_40962_beats_potpourri3d(spheres):
    mesh = spheres[6]
    assert mesh.n_vertices == 40_962
    emax, emean = sphere_errors(mesh)
    assert emax < 0.5 * 1.1e-2 and emean < 5.2e-5, (emax, emean)  # measured 4.59e-3 / 3.72e-5
    # the course's linear update alone (no virtual sources) is first order everywhere
    lmax, lmean = sphere_errors(mesh, factoring=False)
    assert 5e-3 < lmax < 2e-2 and lmean < 1e-2


def test_icosphere_convergence(spheres):
    errs = np.array([sphere_errors(spheres[k]) for k in (3, 4, 5, 6)])
    max_order = np.log2(errs[:-1, 0] / errs[1:, 0])  # h halves per subdivision
    mean_order = np.log2(errs[:-1, 1] / errs[1:, 1])
    assert (max_order > 0.8).all(), max_order
    assert (mean_order > 1.7).all(), mean_order


def test_icosphere_other_sources_and_seed_value(spheres):
    mesh = spheres[5]
    for s in (17, 4321):
        emax, emean = sphere_errors(mesh, s)
        assert emax < 1.2e-2 and emean < 3e-4
    d = geodesia.march(mesh, 17, seed_values=2.5).distance
    assert abs(np.abs(d - 2.5 - great_circle(mesh, 17)).mean()) < 3e-4


@pytest.mark.parametrize("level", [3, 4])
def test_icosphere_against_gdist(spheres, level, gdist):
    mesh = spheres[level]
    exact = gdist.compute_gdist(mesh.vertices, mesh.faces.astype(np.int32), np.array([0], dtype=np.int32))
    d = geodesia.march(mesh, 0).distance
    # the polyhedral distance itself differs from the great circle by ~ h^2
    assert np.abs(exact - great_circle(mesh, 0)).max() < 2e-2 / 4 ** (level - 3)
    assert np.abs(d - exact).mean() < 3e-3 / 4 ** (level - 3)


@pytest.mark.parametrize(("name", "max_rel", "mean_rel"), [("bunny", 0.02, 0.003), ("fertility", 0.012, 0.002)])
def test_scanned_meshes_against_gdist(name, max_rel, mean_rel, gdist):
    mesh = dataset_mesh(name)
    if mesh is None:
        pytest.skip("../shared/datasets is absent")
    exact = gdist.compute_gdist(mesh.vertices, mesh.faces.astype(np.int32), np.array([0], dtype=np.int32))
    d = geodesia.march(mesh, 0).distance
    assert np.isfinite(d).all()
    scale = exact.max()
    err = np.abs(d - exact)
    assert err.max() < max_rel * scale and err.mean() < mean_rel * scale, (err.max() / scale, err.mean() / scale)
    # unfolding and virtual sources each help on scanned meshes (many obtuse faces)
    naive = geodesia.march(geodesia.MeshMetric(mesh, unfolding=False), 0, factoring=False).distance
    assert np.abs(naive - exact).mean() > 3 * err.mean()
