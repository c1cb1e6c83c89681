"""Handle-based deformation: rest shapes, rigid and affine motions, the biharmonic
equations, ARAP's local step and monotone energy, details that turn with their base, and
the checks of the handles."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from geodesia import TriMesh
from geodesia.surface.deform import Deformation, LaplacianDeformer, fit_rotations
from geodesia.surface.operators import laplacian, vertex_areas
from tests.mesh.cases import flat_grid, perturbed_sphere

METHODS = ["laplacian", "detail", "arap"]


def rotation(angles: tuple[float, float, float]) -> np.ndarray:
    a, b, c = angles
    rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    rz = np.array([[np.cos(c), -np.sin(c), 0], [np.sin(c), np.cos(c), 0], [0, 0, 1]])
    return rz @ ry @ rx


def bumpy_plane(n: int = 31) -> tuple[TriMesh, np.ndarray]:
    """A 2 x 2 square with bumps (0.1 high) away from its border, and the vertices of its
    two outer rings."""
    g = flat_grid(n, 2.0)
    v = g.vertices.copy()
    v[:, 2] = 0.1 * np.cos(4 * np.pi * v[:, 0]) * np.cos(4 * np.pi * v[:, 1]) * np.prod(np.clip(0.9 - np.abs(v[:, :2]), 0, None), axis=1)
    rings = np.flatnonzero(np.abs(v[:, :2]).max(axis=1) > 1 - 1.5 * 2.0 / (n - 1))
    return TriMesh(v, g.faces), rings


@pytest.fixture(scope="module")
def sphere() -> TriMesh:
    return perturbed_sphere(3, 0.2)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("kind", ["cotan", "combinatorial"])
def test_handles_at_rest_give_the_rest_shape(sphere: TriMesh, method: str, kind: str) -> None:
    rng = np.random.default_rng(0)
    handles = rng.choice(sphere.n_vertices, 12, replace=False)
    deformer = LaplacianDeformer(sphere, handles, method=method, kind=kind)
    assert np.abs(deformer.deform(sphere.vertices[handles]) - sphere.vertices).max() < 1e-10
    plane, rings = bumpy_plane(15)
    assert np.abs(LaplacianDeformer(plane, rings, method=method, kind=kind).deform(plane.vertices[rings]) - plane.vertices).max() < 1e-10


@pytest.mark.parametrize("method", METHODS)
def test_translation_of_the_handles_translates_the_mesh_and_handles_are_met(sphere: TriMesh, method: str) -> None:
    rng = np.random.default_rng(1)
    handles = rng.choice(sphere.n_vertices, 6, replace=False)
    deformer = LaplacianDeformer(sphere, handles, method=method)
    shift = np.array([0.3, -1.2, 2.5])
    # exact up to the solver's rounding (measured 6.5e-12 for the biharmonic solve)
    assert np.abs(deformer.deform(sphere.vertices[handles] + shift) - (sphere.vertices + shift)).max() < 1e-10
    target = sphere.vertices[handles] + rng.normal(scale=0.2, size=(6, 3))
    assert np.array_equal(deformer.deform(target)[handles], target)


def test_arap_reproduces_a_rigid_motion_of_the_handles(sphere: TriMesh) -> None:
    rng = np.random.default_rng(2)
    handles = rng.choice(sphere.n_vertices, 8, replace=False)
    R, t = rotation((0.7, -0.4, 1.1)), np.array([0.3, -1.0, 2.0])
    deformer = LaplacianDeformer(sphere, handles, method="arap")
    result = deformer.solve(sphere.vertices[handles] @ R.T + t, iterations=400, tol=1e-11)
    assert result.converged and result.iterations < 400
    assert np.abs(result.vertices - (sphere.vertices @ R.T + t)).max() < 1e-8
    assert result.energy[-1] < 1e-12 * result.energy[0]  # the energy to rounding
    # the local step finds the motion's rotation at every vertex
    assert np.abs(deformer.rotations(sphere.vertices @ R.T + t) - R).max() < 1e-12
    # the linear methods do not turn the shape (a rotation is not a translation)
    linear = LaplacianDeformer(sphere, handles, method="laplacian").deform(sphere.vertices[handles] @ R.T + t)
    assert np.abs(linear - (sphere.vertices @ R.T + t)).max() > 0.1


def svd_rotations(S: np.ndarray) -> np.ndarray:
    """The textbook local step: R = V U^T, the reflection fixed on the smallest singular value."""
    U, _, Vt = np.linalg.svd(S)
    U[np.linalg.det(U) * np.linalg.det(Vt) < 0, :, 2] *= -1
    return np.swapaxes(Vt, 1, 2) @ np.swapaxes(U, 1, 2)


def test_fit_rotations_matches_the_svd_solution() -> None:
    rng = np.random.default_rng(5)
    a, b, w = rng.normal(size=(2000, 6, 3)), rng.normal(size=(2000, 6, 3)), rng.uniform(0, 1, (2000, 6))
    R0 = rotation((0.3, -1.2, 2.0))
    cases = {
        "random": b,  # det S of either sign: half need the reflection fix
        "rotated": a @ R0.T,
        "mirrored": a * [1, 1, -1],
        "flat": a * [1, 1, 0],  # rank 2 covariances (a flat one-ring at rest)
    }
    for name, target in cases.items():
        source = a * [1, 1, 0] if name == "flat" else a
        S = np.einsum("nk,nki,nkj->nij", w, source, target)
        R = fit_rotations(S)
        assert np.abs(R - svd_rotations(S)).max() < 1e-11, name
        assert np.abs(R @ np.swapaxes(R, 1, 2) - np.eye(3)).max() < 1e-13 and np.all(np.linalg.det(R) > 0), name
    assert np.abs(fit_rotations(np.einsum("nk,nki,nkj->nij", w, a, a @ R0.T)) - R0).max() < 1e-13
    # ties (every half-turn is best for -I; I and two half-turns for diag(1, 1, -1); all for 0):
    # a rotation reaching the optimum
    S = np.stack([-np.eye(3), np.diag([1.0, 1.0, -1.0]), np.zeros((3, 3)), np.diag([2.0, -1.0, -1.0])])
    R = fit_rotations(S)
    assert np.all(np.abs(np.linalg.det(R) - 1) < 1e-14)
    np.testing.assert_allclose(np.einsum("nab,nba->n", R, S), np.einsum("nab,nba->n", svd_rotations(S), S), atol=1e-14)


@pytest.mark.parametrize("kind", ["cotan", "combinatorial"])
def test_arap_energy_never_increases(kind: str) -> None:
    mesh = TriMesh.icosphere(3)
    z = mesh.vertices[:, 2]
    north, fixed = int(np.argmax(z)), np.flatnonzero(z < -0.7)
    handles = np.concatenate([[north], fixed])
    target = mesh.vertices[handles].copy()
    target[0] += [0.4, 0.0, 0.8]  # pull the pole up and sideways, the south cap stays
    result = LaplacianDeformer(mesh, handles, method="arap", kind=kind).solve(target, iterations=30, tol=1e-9)
    e = result.energy
    assert len(e) == result.iterations + 1 == 31
    assert np.all(np.diff(e) <= 1e-12 * e[0])
    assert e[-1] < 0.5 * e[0]  # and it does decrease (measured: 2.82 -> 0.910 for cotan)
    assert repr(result).startswith("Deformation(642 vertices, 30 iterations, energy ")


def test_arap_warm_start_continues_where_the_last_call_stopped() -> None:
    mesh = TriMesh.icosphere(3)
    z = mesh.vertices[:, 2]
    handles = np.concatenate([[int(np.argmax(z))], np.flatnonzero(z < -0.7)])
    target = mesh.vertices[handles].copy()
    target[0] += [0.0, 0.5, 0.5]
    deformer = LaplacianDeformer(mesh, handles)
    first = deformer.solve(target, iterations=10)
    second = deformer.solve(target, iterations=10, initial=first.vertices)
    twenty = deformer.solve(target, iterations=20)
    assert np.abs(second.vertices - twenty.vertices).max() < 1e-12
    assert second.energy[0] == pytest.approx(first.energy[-1], rel=1e-12)


def test_laplacian_solves_the_biharmonic_equations_and_is_affine_exact_on_a_flat_mesh() -> None:
    plane, rings = bumpy_plane(21)
    rng = np.random.default_rng(3)
    target = plane.vertices[rings] + rng.normal(scale=0.05, size=(len(rings), 3))
    x = LaplacianDeformer(plane, rings, method="laplacian").deform(target)
    L = laplacian(plane)
    K = L @ sp.diags(1 / vertex_areas(plane)) @ L
    free = np.setdiff1d(np.arange(plane.n_vertices), rings)
    d = x - plane.vertices
    assert np.abs((K @ d)[free]).max() < 1e-10 * np.abs(K).max()
    # two rings of handles on a flat mesh: any affine motion is reproduced, rotations too
    flat = flat_grid(21, 2.0)
    A, t = rotation((0.3, 0.2, -0.5)) @ np.diag([1.2, 0.8, 1.0]), np.array([1.0, 2.0, 3.0])
    moved = LaplacianDeformer(flat, rings, method="laplacian").deform(flat.vertices[rings] @ A.T + t)
    assert np.abs(moved - (flat.vertices @ A.T + t)).max() < 1e-12


def test_detail_turns_the_bumps_with_their_base() -> None:
    plane, rings = bumpy_plane(31)
    R = rotation((np.pi / 3, 0.0, 0.0))
    rigid = plane.vertices @ R.T
    errors = {m: float(np.abs(LaplacianDeformer(plane, rings, method=m).deform(plane.vertices[rings] @ R.T) - rigid).max())
              for m in ("laplacian", "detail")}  # fmt: skip
    # measured: laplacian 0.070 (the bumps stay vertical), detail 0.0135 (the residue is
    # the base's own bumps, 0.015 high with detail_scale 5 % of the diagonal)
    assert errors["detail"] < 1.5 * 0.0135
    assert errors["laplacian"] > 4 * errors["detail"]
    smooth = LaplacianDeformer(plane, rings, method="detail", detail_scale=1.0).deform(plane.vertices[rings] @ R.T)
    assert np.abs(smooth - rigid).max() < 1.5 * 3.5e-4  # a flatter base, a better rotation (measured 3.54e-4)


def test_bad_handles_raise_naming_handles(sphere: TriMesh) -> None:
    n = sphere.n_vertices
    with pytest.raises(ValueError, match=rf"^handles: 1 index\(es\) out of range \[0, {n}\), the first is handles\[1\] = {n}"):
        LaplacianDeformer(sphere, [0, n])
    with pytest.raises(ValueError, match=r"^handles: 1 vertex\(es\) repeated, the first is 5"):
        LaplacianDeformer(sphere, [5, 7, 5])
    with pytest.raises(ValueError, match="^handles: no vertex given"):
        LaplacianDeformer(sphere, np.zeros(0, dtype=int))
    with pytest.raises(TypeError, match="^handles: expected vertex indices"):
        LaplacianDeformer(sphere, [0.5, 1.0])
    two = TriMesh(np.vstack([sphere.vertices, sphere.vertices + 3]), np.vstack([sphere.faces, sphere.faces + n]))
    with pytest.raises(ValueError, match=rf"^handles: 1 connected component\(s\) of the mesh have no handle, the first holds vertex {n}"):
        LaplacianDeformer(two, [0, 1, 2])
    LaplacianDeformer(two, [0, n])  # one handle per component is enough


def test_bad_arguments_raise_naming_them(sphere: TriMesh) -> None:
    deformer = LaplacianDeformer(sphere, [0, 1, 2], method="laplacian")
    assert repr(deformer) == f"LaplacianDeformer(method='laplacian', n_vertices={sphere.n_vertices}, handles=3)"
    with pytest.raises(ValueError, match=r"^handle_positions: expected shape \(3, 3\), one row per handle, got \(2, 3\)"):
        deformer.deform(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="^handle_positions: positions must be finite"):
        deformer.deform(np.full((3, 3), np.nan))
    with pytest.raises(ValueError, match="^method: expected one of 'laplacian', 'detail', 'arap'"):
        LaplacianDeformer(sphere, [0], method="rigid")
    with pytest.raises(ValueError, match="^kind: "):
        LaplacianDeformer(sphere, [0], kind="heat")
    with pytest.raises(TypeError, match="^mesh: expected a geodesia.TriMesh"):
        LaplacianDeformer(sphere.vertices, [0])
    with pytest.raises(ValueError, match="^iterations: expected an integer >= 0"):
        LaplacianDeformer(sphere, [0], iterations=-1)
    with pytest.raises(ValueError, match="^tol: expected a finite number > 0"):
        LaplacianDeformer(sphere, [0], tol=0.0)
    with pytest.raises(ValueError, match="^detail_scale: expected a finite number > 0"):
        LaplacianDeformer(sphere, [0], method="detail", detail_scale=-1.0)
    arap = LaplacianDeformer(sphere, [0, 1, 2])
    with pytest.raises(ValueError, match=r"^initial: expected finite vertices of shape"):
        arap.solve(sphere.vertices[[0, 1, 2]], initial=np.zeros((3, 3)))
    assert isinstance(arap.solve(sphere.vertices[[0, 1, 2]], iterations=0), Deformation)
