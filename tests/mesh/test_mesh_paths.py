"""Geodesic paths on meshes: straight on flat meshes (obtuse ones too), great circles on
the sphere, surface-point starts, labels, bad input."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia
from geodesia import TriMesh

from .cases import flat_grid, great_circle, needle_lattice, perturbed_sphere


def off_line(path, a, b):
    d = (b - a) / np.linalg.norm(b - a)
    rel = path.points - a
    return np.linalg.norm(rel - np.outer(rel @ d, d), axis=1).max()


@pytest.mark.parametrize("make", [lambda: flat_grid(41, 2.0), needle_lattice])
def test_straight_lines_on_flat_meshes(make):
    mesh = make()
    source = mesh.n_vertices // 2
    front = geodesia.march(mesh, source)
    rng = np.random.default_rng(0)
    for v in rng.integers(0, mesh.n_vertices, 25):
        path = front.geodesic(int(v))
        exact = np.linalg.norm(mesh.vertices[v] - mesh.vertices[source])
        assert path.complete and path.seed == source
        np.testing.assert_allclose(path.points[[0, -1]], mesh.vertices[[v, source]], atol=1e-12)
        assert abs(path.length - exact) < 5e-3 * max(exact, 1) and path.length >= exact - 1e-12
        if exact > 0:
            assert off_line(path, mesh.vertices[v], mesh.vertices[source]) < 0.06


def test_great_circles_on_the_sphere():
    mesh = TriMesh.icosphere(5)
    front = geodesia.march(mesh, 0)
    gc = great_circle(mesh, 0)
    rng = np.random.default_rng(1)
    for v in rng.integers(0, mesh.n_vertices, 20):
        path = front.geodesic(int(v))
        assert path.complete and abs(path.length - gc[v]) < 2e-3
        assert (np.diff(front.distance_at(path.faces, path.barycentric)) <= 1e-9).all()  # descends
        if gc[v] < 2.8:  # away from the antipode every great circle is the geodesic
            n = np.cross(mesh.vertices[0], mesh.vertices[v])
            assert np.abs(path.points @ (n / np.linalg.norm(n))).max() < 0.02
        on_surface = np.linalg.norm(path.points, axis=1)
        assert on_surface.min() > 0.99 and on_surface.max() <= 1 + 1e-12


def test_surface_point_start_and_labels():
    mesh = TriMesh.icosphere(4)
    top, bottom = int(np.argmax(mesh.vertices[:, 2])), int(np.argmin(mesh.vertices[:, 2]))
    front = geodesia.march(mesh, [top, bottom], labels=True)
    f = int(np.argmin(mesh.vertices[mesh.faces].mean(axis=1)[:, 2]))  # a face near the bottom
    path = front.geodesic(f, [0.2, 0.3, 0.5])
    assert path.complete and path.seed == bottom
    assert path.geodesic_length == pytest.approx(front.distance_at([f], [[0.2, 0.3, 0.5]])[0])
    far = geodesia.march(mesh, [top, bottom]).geodesic(int(np.argmin(np.abs(mesh.vertices[:, 2] - 0.5))))
    assert far.seed == top


def test_weighted_metric_path_avoids_the_slow_band():
    mesh = flat_grid(41, 2.0)
    c = mesh.vertices[mesh.faces].mean(axis=1)
    cost = np.where((np.abs(c[:, 0]) < 0.3) & (c[:, 1] < 0.6), 20.0, 1.0)  # a slow wall, open at the top
    front = geodesia.march(geodesia.MeshMetric(mesh, cost=cost), 20 * 41 + 2)  # left
    path = front.geodesic(20 * 41 + 38)  # right
    assert path.complete and path.points[:, 1].max() > 0.55  # goes round


def test_bad_path_arguments():
    mesh = TriMesh.icosphere(2)
    front = geodesia.march(mesh, 0)
    with pytest.raises(ValueError, match="start: vertex 999 is out of range"):
        front.geodesic(999)
    with pytest.raises(TypeError, match="start"):
        front.geodesic(1.5)
    with pytest.raises(ValueError, match=r"faces: 1 index\(es\) out of range"):
        front.geodesic(10_000, [1, 0, 0])
    with pytest.raises(ValueError, match="barycentric"):
        front.geodesic(3, [0.5, 0.6, 0.2])
    with pytest.raises(ValueError, match="barycentric: expected shape"):
        front.geodesic(3, [0.5, 0.5])
    stopped = geodesia.march(mesh, 0, max_distance=0.5)
    with pytest.raises(ValueError, match="did not reach"):
        stopped.geodesic(int(np.argmin(mesh.vertices @ mesh.vertices[0])))


def _excess_over_gdist(gdist, mesh):
    """Relative excess of path lengths over gdist (exact polyhedral distances) from vertex 0
    to 30 random vertices, pulled taut and not."""
    exact = gdist.compute_gdist(mesh.vertices, mesh.faces.astype(np.int32), np.array([0], dtype=np.int32))
    front = geodesia.march(mesh, 0)
    rng = np.random.default_rng(0)
    excess = {False: [], True: []}
    for v in rng.integers(1, mesh.n_vertices, 30):
        for straighten in (False, True):
            path = front.geodesic(int(v), straighten=straighten)
            assert path.complete
            excess[straighten].append(path.length / exact[v] - 1)
    return np.array(excess[True]), np.array(excess[False])


def test_paths_against_exact_polyhedral_geodesics():
    """Path lengths against gdist on the bunny, with and without pulling the path taut.
    Measured over 30 paths: mean excess 2.2e-3 traced, 6.1e-4 straightened (max 1.5e-2 /
    9.8e-3)."""
    gdist = pytest.importorskip("gdist")
    from .cases import dataset_mesh

    mesh = dataset_mesh("bunny")
    if mesh is None:
        pytest.skip("../shared/datasets is absent")
    taut, traced = _excess_over_gdist(gdist, mesh)
    assert taut.min() > -1e-9 and taut.mean() < 8.5e-4 and taut.max() < 1.35e-2
    assert taut.mean() < traced.mean()


@pytest.mark.parametrize(
    ("make", "mean_max", "max_max"),
    [
        (lambda: TriMesh.icosphere(5), 3.2e-6, 3.1e-5),  # measured 2.26e-6 / 2.20e-5
        (lambda: perturbed_sphere(4, 0.35, seed=0), 3.8e-2, 0.155),  # measured 2.69e-2 / 0.112
    ],
    ids=["icosphere", "perturbed"],
)
def test_taut_paths_against_gdist_on_spheres(make, mean_max, max_max):
    """Straightened path lengths over gdist's on the icosphere (10,242 vertices) and on a
    sphere with strongly perturbed vertices (2,562)."""
    gdist = pytest.importorskip("gdist")
    taut, traced = _excess_over_gdist(gdist, make())
    assert taut.min() > -1e-9 and taut.mean() < mean_max and taut.max() < max_max
    assert taut.mean() < traced.mean()
