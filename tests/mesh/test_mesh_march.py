"""geodesia.march on triangle meshes: options, metrics, stopping rules, bad input."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia
from geodesia import MeshMetric, State, TriMesh

from .cases import flat_grid, great_circle


@pytest.fixture(scope="module")
def sphere():
    return TriMesh.icosphere(4)


@pytest.fixture(scope="module")
def plane():
    return flat_grid(41, 2.0)


def test_flat_plane_is_exact_with_virtual_sources(plane):
    s = 20 * 41 + 20  # the centre
    exact = np.linalg.norm(plane.vertices - plane.vertices[s], axis=1)
    d = geodesia.march(plane, s).distance
    assert np.abs(d - exact).max() < 1e-12
    lin = geodesia.march(plane, s, factoring=False).distance
    assert 1e-3 < np.abs(lin - exact).max() < 0.06  # first order: 0.051 with h = 0.05


def test_cost_and_tensors(plane, sphere):
    s = 20 * 41 + 20
    d = geodesia.march(plane, s).distance
    np.testing.assert_allclose(geodesia.march(MeshMetric(plane, cost=3.0), s).distance, 3 * d, rtol=1e-12)
    # a constant tensor M: the distance is ||x - s||_M, exactly on a flat mesh
    M = np.array([[4.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 7.0]])
    front = geodesia.march(MeshMetric(plane, tensors=np.broadcast_to(M, (plane.n_faces, 3, 3))), s)
    x = plane.vertices - plane.vertices[s]
    exact = np.sqrt(np.einsum("ni,ij,nj->n", x, M, x))
    assert np.abs(front.distance - exact).max() < 1e-8
    # isotropic tensors W^2 I on the sphere agree with cost W
    w = 1.5 + np.sin(np.arange(sphere.n_faces))
    a = geodesia.march(MeshMetric(sphere, cost=w), 0).distance
    b = geodesia.march(MeshMetric(sphere, tensors=w[:, None, None] ** 2 * np.eye(3)), 0).distance
    np.testing.assert_allclose(a, b, rtol=1e-12)


def test_walls_and_mask(sphere):
    z = sphere.vertices[sphere.faces].mean(axis=1)[:, 2]
    cost = np.where(np.abs(z) < 0.1, np.inf, 1.0)  # a band around the equator
    top = int(np.argmax(sphere.vertices[:, 2]))
    front = geodesia.march(MeshMetric(sphere, cost=cost), top)
    below = sphere.vertices[:, 2] < -0.2
    assert np.isinf(front.distance[below]).all() and (front.state[below] == State.FAR).all()
    mask = sphere.vertices[:, 2] > -0.1
    masked = geodesia.march(sphere, top, mask=mask)
    assert np.isinf(masked.distance[~mask]).all() and (masked.state[~mask] == State.WALL).all()
    with pytest.raises(ValueError, match=r"seeds\[0\] = .* is in no open face"):
        geodesia.march(sphere, int(np.argmin(sphere.vertices[:, 2])), mask=mask)


def test_labels_voronoi_and_seed_values(sphere):
    top, bottom = int(np.argmax(sphere.vertices[:, 2])), int(np.argmin(sphere.vertices[:, 2]))
    front = geodesia.march(sphere, [top, bottom], labels=True)
    z = sphere.vertices[:, 2]
    assert (front.labels[z > 0.05] == 0).all() and (front.labels[z < -0.05] == 1).all()
    exact = np.minimum(great_circle(sphere, top), great_circle(sphere, bottom))
    assert np.abs(front.distance - exact).max() < 0.02
    shifted = geodesia.march(sphere, [top, bottom], seed_values=[0.0, 0.5], labels=True)
    assert (shifted.labels[z < -0.3] == 1).all() and (shifted.labels[(z > -0.2)] == 0).all()
    region = geodesia.march(sphere, z > 0.9)  # a boolean vertex mask of seeds (a cap)
    assert region.distance[z > 0.9].max() == 0 and np.isfinite(region.distance).all()


def test_stopping_rules(sphere):
    target = int(np.argmin(sphere.vertices[:, 2]) + 0)
    front = geodesia.march(sphere, 0, targets=[5, 100])
    assert front.stop == "targets" and front.reached[[5, 100]].all() and np.isinf(front.distance).any()
    full = geodesia.march(sphere, 0)
    np.testing.assert_array_equal(front.distance[front.reached], full.distance[front.reached])
    capped = geodesia.march(sphere, 0, max_distance=1.0)
    assert capped.stop == "max_distance"
    assert np.isinf(capped.distance[full.distance > 1.0 + 1e-9]).all()
    assert (capped.state[full.distance > 1.2] != State.ACCEPTED).all()
    assert capped.distance[np.isfinite(capped.distance)].max() <= 1.0
    assert geodesia.march(sphere, 0, targets=target).stop == "targets"


def test_disconnected_components_are_unreached():
    a = TriMesh.icosphere(2)
    two = TriMesh(np.vstack([a.vertices, a.vertices + [3, 0, 0]]), np.vstack([a.faces, a.faces + a.n_vertices]))
    front = geodesia.march(two, 0, labels=True)
    other = np.arange(two.n_vertices) >= a.n_vertices
    assert np.isinf(front.distance[other]).all() and (front.labels[other] == -1).all()
    assert (front.state[other] == State.FAR).all() and front.stop == "complete"
    assert np.isfinite(front.distance[~other]).all() and (front.labels[~other] == 0).all()


def test_iterative_cross_check(sphere):
    fm = geodesia.march(sphere, [0, 50], labels=True, factoring=False)
    it = geodesia.march(sphere, [0, 50], labels=True, factoring=False, method="iterative")
    assert it.stop == "complete" and it.sweeps > 0
    assert np.abs(fm.distance - it.distance).max() < 1e-9
    assert (fm.labels == it.labels).mean() > 0.99


def test_surface_distance_interpolation(sphere):
    front = geodesia.march(sphere, 0)
    f = 10
    bary = np.array([[0.2, 0.3, 0.5]])
    expected = front.distance[sphere.faces[f]] @ bary[0]
    assert front.distance_at([f], bary)[0] == pytest.approx(expected)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"seeds": 10**6}, ValueError, r"seeds: 1 index\(es\) out of range \[0, 2562\), the first is seeds\[0\] = 1000000"),
        ({"seeds": [0, -3]}, ValueError, r"seeds: 1 index\(es\) out of range.*seeds\[1\] = -3"),
        ({"seeds": [0.5]}, TypeError, r"seeds: expected vertex indices \(integers\)"),
        ({"seeds": []}, TypeError, r"seeds"),
        ({"seeds": 0, "targets": [1.5]}, TypeError, r"targets"),
        ({"seeds": 0, "order": 2}, ValueError, r"order"),
        ({"seeds": 0, "bucket_width": 0.1}, ValueError, r"bucket_width"),
        ({"seeds": 0, "spacing": 2.0}, ValueError, r"spacing"),
        ({"seeds": 0, "max_distance": -1.0}, ValueError, r"max_distance"),
        ({"seeds": 0, "method": "dijkstra"}, ValueError, r"method"),
        ({"seeds": 0, "mask": np.ones(3, bool)}, ValueError, r"mask"),
        ({"seeds": 0, "seed_values": np.nan}, ValueError, r"seed_values"),
    ],
)
def test_bad_arguments(sphere, kwargs, error, match):
    with pytest.raises(error, match=match):
        geodesia.march(sphere, **kwargs)


def test_bad_metrics(sphere):
    m = sphere.n_faces
    with pytest.raises(ValueError, match=r"cost: 1 value\(s\) are NaN or <= 0.*cost\[7\]"):
        MeshMetric(sphere, cost=np.where(np.arange(m) == 7, -1.0, 1.0))
    with pytest.raises(ValueError, match=r"cost: expected one value per face"):
        MeshMetric(sphere, cost=np.ones(m + 1))
    with pytest.raises(ValueError, match="tensors: expected shape"):
        MeshMetric(sphere, tensors=np.eye(3))
    t = np.broadcast_to(np.diag([1.0, 1.0, 0.0]), (m, 3, 3))  # degenerate on faces facing x or y
    with pytest.raises(ValueError, match="tensors: .* not positive definite on their face's plane"):
        MeshMetric(sphere, tensors=t)
    with pytest.raises(ValueError, match="cost, tensors"):
        MeshMetric(sphere, cost=1.0, tensors=t)
    with pytest.raises(TypeError, match="mesh"):
        MeshMetric(np.zeros((3, 3)))


def test_tensor_metric_equals_the_lifted_surface():
    """ANCHORS 2.7: on the plane, M = I + grad z grad z^T is the metric of the surface
    z = 0.75 sin(3 pi x) sin(3 pi y); per face (z linear on the lifted face) the flat face in
    M is isometric to the lifted face, so both marches see the same edge lengths."""
    flat = flat_grid(41, 1.0)
    x, y = flat.vertices[:, 0] + 0.5, flat.vertices[:, 1] + 0.5
    z = 0.75 * np.sin(3 * np.pi * x) * np.sin(3 * np.pi * y)
    lifted = TriMesh(np.stack([x, y, z], 1), flat.faces)
    v, f = flat.vertices, flat.faces
    e1, e2 = v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]
    dz1, dz2 = z[f[:, 1]] - z[f[:, 0]], z[f[:, 2]] - z[f[:, 0]]
    A = np.stack([e1[:, :2], e2[:, :2]], axis=1)  # (m, 2, 2): grad z solves A g = dz
    g = np.linalg.solve(A, np.stack([dz1, dz2], 1)[..., None])[..., 0]
    G = np.zeros((flat.n_faces, 3))
    G[:, :2] = g
    M = np.eye(3) + G[:, :, None] * G[:, None, :]
    s = 20 * 41 + 20
    a = geodesia.march(MeshMetric(flat, tensors=M), s).distance
    b = geodesia.march(lifted, s).distance
    assert np.abs(a - b).max() < 1e-9 * b.max()
    assert b.max() > 1.2 * np.linalg.norm(flat.vertices - flat.vertices[s], axis=1).max()  # the bumps lengthen paths


def test_progress_reports(sphere):
    seen = []
    front = geodesia.march(sphere, 0, progress=seen.append)
    assert front.stop == "complete" and seen[-1] == 1.0
    with pytest.raises(TypeError, match="progress"):
        geodesia.march(sphere, 0, progress="yes")
