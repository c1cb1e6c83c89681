"""Farthest-point sampling, Voronoi cells, Delaunay triangles and geodesic remeshing."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia
from geodesia import TriMesh

from .cases import dataset_mesh, great_circle


def toth_bound(n: int) -> float:
    """Fejes Toth's lower bound of the covering radius of n points on the unit sphere:
    cos r <= cot(n pi / (6 (n - 2))) / sqrt(3); equality for n = 4, 6, 12."""
    return float(np.arccos(1 / np.tan(n * np.pi / (6 * (n - 2))) / np.sqrt(3)))


@pytest.fixture(scope="module")
def sphere():
    return TriMesh.icosphere(5)


def test_fps_on_the_sphere_covering_radius(sphere):
    gc_all = None
    for n in (32, 100):
        s = geodesia.farthest_point_sampling(sphere, n)
        assert len(np.unique(s.points)) == n and (np.diff(s.radii) <= 1e-12).all()
        assert s.covering_radius == pytest.approx(float(s.distance.max()))
        # greedy: within 2x of the optimum; measured 1.31 (n = 32) and 1.36 (n = 100) x the bound
        assert toth_bound(n) < s.covering_radius < 1.4 * toth_bound(n)
        # the map is the distance to the nearest sample, and the labels its Voronoi cells
        gc_all = np.stack([great_circle(sphere, p) for p in s.points])
        assert np.abs(s.distance - gc_all.min(axis=0)).max() < 0.02
        assert (s.labels == gc_all.argmin(axis=0)).mean() > 0.97
        # samples are at least radii[-2] apart
        d = gc_all[:, s.points]
        np.fill_diagonal(d, np.inf)
        assert d.min() > s.separation - 0.02
        relaxed = geodesia.geodesic_lloyd(s, 10)
        assert relaxed.covering_radius < 1.22 * toth_bound(n)  # measured 1.14 and 1.21
        minimax = geodesia.geodesic_lloyd(s, 10, centre="minimax")
        assert minimax.covering_radius < 1.2 * toth_bound(n)  # measured 1.12 and 1.16 (icosphere 5)
        true = np.stack([great_circle(sphere, p) for p in minimax.points]).min(axis=0).max()
        assert true == pytest.approx(minimax.covering_radius, abs=0.01)


def test_fps_12_points_relax_to_the_icosahedron():
    fine = TriMesh.icosphere(6)
    s = geodesia.geodesic_lloyd(geodesia.farthest_point_sampling(fine, 12), 20)
    assert s.covering_radius == pytest.approx(toth_bound(12), rel=0.01)  # 0.6524: the optimum


def test_grid_fps_matches_brute_force_and_takes_march_arguments():
    cost = 1 + np.add.outer(np.sin(np.arange(48) / 5), np.cos(np.arange(40) / 7)) ** 2
    s = geodesia.farthest_point_sampling(cost, 15, start=(3, 4), spacing=(1.0, 0.5))
    # the capped marches lose nothing: the map is the minimum of full single-seed marches
    singles = np.stack([geodesia.march(cost, p[None].astype(float), spacing=(1.0, 0.5)).distance for p in s.points])
    np.testing.assert_array_equal(s.distance, singles.min(axis=0))
    assert (s.labels == singles.argmin(axis=0)).mean() > 0.999
    for k in range(1, 15):  # each sample was the farthest point of the map before it
        assert singles[:k, s.points[k][0], s.points[k][1]].min() == pytest.approx(s.radii[k - 1])
    assert (np.diff(s.radii) <= 1e-12).all() and s.points[0].tolist() == [3, 4]
    tri = geodesia.geodesic_delaunay(s)
    assert len(tri) > 0 and tri.max() < 15
    p = s.points.astype(float)
    e1, e2 = p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]]
    assert (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] > 0).all()
    metric = geodesia.RiemannianMetric(np.broadcast_to(np.diag([4.0, 1.0]), (32, 32, 2, 2)))
    r = geodesia.farthest_point_sampling(metric, 6)  # any metric march accepts
    assert len(r.points) == 6 and np.isfinite(r.distance).all()


def test_remesh_sphere_valid_manifold_and_hausdorff(sphere):
    out = geodesia.geodesic_remesh(sphere, 200)
    assert out.n_vertices == 200 and out.is_closed and out.is_oriented and out.euler_characteristic == 2
    assert out.signed_volume > 0  # orientation kept from the input
    h = geodesia.hausdorff_distance(out, sphere)
    # a chord triangle of the unit sphere deviates by 1 - (distance of its plane to 0)
    v, f = out.vertices, out.faces
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    sag = 1 - np.einsum("ij,ij->i", n / np.linalg.norm(n, axis=1, keepdims=True), v[f[:, 0]]).min()
    assert 0.8 * sag < h < 1.2 * sag and h < 0.03  # measured 0.020


def test_remesh_bunny():
    mesh = dataset_mesh("bunny")
    if mesh is None:
        pytest.skip("../shared/datasets is absent")
    out = geodesia.geodesic_remesh(mesh, 500)
    assert out.is_closed and out.euler_characteristic == mesh.euler_characteristic
    diag = np.linalg.norm(np.ptp(mesh.vertices, axis=0))
    assert geodesia.hausdorff_distance(out, mesh) < 0.03 * diag  # measured 0.0057 (2.3 %)


def test_remesh_retries_on_a_finer_mesh_when_no_sampling_gives_a_manifold():
    """cheburashka, 500 samples, no relaxation: every sampling of the mesh as subdivided for
    30 vertices per cell left cells that are not discs; once more subdivided, it remeshes."""
    mesh = dataset_mesh("cheburashka")
    if mesh is None:
        pytest.skip("../shared/datasets is absent")
    out = geodesia.geodesic_remesh(mesh, 500, relax=0)
    assert out.n_vertices == 500 and out.is_closed and out.euler_characteristic == mesh.euler_characteristic


@pytest.mark.parametrize(("name", "n"), [("bunny", 100), ("fertility", 300), ("elephant-50kv", 500)])
def test_remesh_with_too_few_samples_asks_for_more(name, n):
    mesh = dataset_mesh(name)
    if mesh is None:
        pytest.skip("../shared/datasets is absent")
    with pytest.raises(ValueError, match="use more samples"):
        geodesia.geodesic_remesh(mesh, n)


def test_hausdorff_of_offset_spheres():
    a = TriMesh.icosphere(3)
    b = TriMesh(a.vertices * 1.1, a.faces)
    assert geodesia.hausdorff_distance(a, b) == pytest.approx(0.1, rel=0.05)


def test_bad_sampling_arguments(sphere):
    with pytest.raises(ValueError, match="n: expected an integer >= 1"):
        geodesia.farthest_point_sampling(sphere, 0)
    with pytest.raises(ValueError, match="n: 20000 samples requested"):
        geodesia.farthest_point_sampling(sphere, 20_000)
    with pytest.raises(ValueError, match="start"):
        geodesia.farthest_point_sampling(sphere, 3, start=10**7)
    with pytest.raises(ValueError, match="start"):
        geodesia.farthest_point_sampling(np.ones((8, 8)), 3, start=(9, 0))
    with pytest.raises(ValueError, match="labels: set by farthest_point_sampling"):
        geodesia.farthest_point_sampling(np.ones((8, 8)), 3, labels=True)
    with pytest.raises(ValueError, match="centre"):
        geodesia.geodesic_lloyd(geodesia.farthest_point_sampling(sphere, 3), 1, centre="median")
    with pytest.raises(ValueError, match="iterations"):
        geodesia.geodesic_lloyd(geodesia.farthest_point_sampling(sphere, 3), -1)
    with pytest.raises(TypeError, match="mesh"):
        geodesia.geodesic_remesh(np.ones((8, 8)), 10)
    with pytest.raises(ValueError, match="n: .*use more samples"):
        geodesia.geodesic_remesh(sphere, 3)
