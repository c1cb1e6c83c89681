"""3D vessel tracing on the bundled synthetic vessel tree (anisotropic voxels 1.5 x 1 x 1):
centrelines within a voxel of the truth, radii within 25 %."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

import geodesia
from geodesia.data import load_vessel_tree


@pytest.fixture(scope="module")
def case():
    tree = load_vessel_tree()
    metric = geodesia.metrics.vesselness(tree.image, sigmas=(1.5, 2.5, 3.5, 5.0), bright=True, spacing=tree.spacing)
    return tree, metric


def _dense(c, k=10):
    return np.concatenate([np.linspace(a, b, k, endpoint=False) for a, b in zip(c[:-1], c[1:], strict=True)] + [c[-1:]])


@pytest.mark.parametrize("branch", range(5))
def test_branch_centreline_and_radius(case, branch):
    tree, metric = case
    c, r = tree.centerlines[branch], tree.radii[branch]
    ia, ib = int(0.1 * len(c)), int(0.9 * len(c))
    p = geodesia.minimal_path(metric, [c[ia], c[ib]], roi="auto")
    dense = _dense(c)
    d, k = cKDTree(dense).query(p.points)  # voxels
    assert d.mean() < 0.45 and d.max() < 0.85  # measured: mean 0.149-0.318, max 0.294-0.607
    rel = np.abs(p.radii / r[np.minimum(k // 10, len(r) - 1)] - 1)
    assert rel.mean() < 0.17  # measured 0.037-0.126
    assert np.median(rel) < 0.25


def test_trace_through_a_bifurcation_with_a_waypoint_and_export(case, tmp_path):
    tree, metric = case
    parent, at = tree.parents[1]
    trunk, branch = tree.centerlines[parent], tree.centerlines[1]
    start, way, end = trunk[int(0.1 * len(trunk))], trunk[at], branch[int(0.9 * len(branch))]
    p = geodesia.minimal_path(metric, [start, way, end], roi="auto")
    both = np.vstack([_dense(trunk), _dense(branch)])
    d, _ = cKDTree(both).query(p.points)
    assert d.mean() < 0.5 and d.max() < 1.5
    assert np.allclose(p.points[p.waypoints], [start, way, end])
    rows = geodesia.io.write_swc(tmp_path / "tree.swc", [p])
    np.testing.assert_allclose(rows[:, 2:5], p.physical_points[:, ::-1], atol=1e-5 * rows[:, 2:5].max())
    assert rows[:, 5].min() > 1.0  # radii from the vesselness scale, mm
