"""Smoothing: constants kept, the Dirichlet energy non-increasing step by step, implicit
steps stable at any size, the exact operators (A^k f, (M + t L)^-1 M f), and noisy spheres
made round."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from geodesia import TriMesh
from geodesia.surface.operators import averaging_operator, dirichlet_energy, laplacian, mass_matrix
from geodesia.surface.smoothing import smooth_function, smooth_mesh
from tests.mesh.cases import perturbed_sphere


def _noisy_sphere(k: int = 3, amount: float = 0.05, seed: int = 0) -> TriMesh:
    s = TriMesh.icosphere(k)
    rng = np.random.default_rng(seed)
    return TriMesh(s.vertices * (1 + amount * rng.normal(size=(s.n_vertices, 1))), s.faces)


def _roughness(mesh: TriMesh) -> float:
    """Relative spread of the distances to the centroid (0 on a sphere)."""
    r = np.linalg.norm(mesh.vertices - mesh.vertices.mean(axis=0), axis=1)
    return float(r.std() / r.mean())


MESH = perturbed_sphere(3, 0.3)


@pytest.mark.parametrize("method", ["explicit", "implicit"])
@pytest.mark.parametrize("kind", ["combinatorial", "distance", "cotan"])
def test_constants_are_kept(method, kind):
    for c in (np.full(MESH.n_vertices, 2.5), np.tile([1.0, -3.0], (MESH.n_vertices, 1))):
        out = smooth_function(MESH, c, 4, method=method, kind=kind, step=0.5 if method == "explicit" else 10.0)
        assert out.shape == c.shape and np.abs(out - c).max() < 1e-12


@pytest.mark.parametrize("kind", ["combinatorial", "distance"])
@pytest.mark.parametrize("step", [0.3, 1.0])
def test_explicit_steps_never_raise_the_dirichlet_energy_of_their_weights(kind, step):
    rng = np.random.default_rng(1)
    f = rng.normal(size=MESH.n_vertices)
    energies = [dirichlet_energy(MESH, f, kind)]
    for _ in range(8):
        f = smooth_function(MESH, f, 1, step=step, kind=kind)
        energies.append(dirichlet_energy(MESH, f, kind))
    assert np.all(np.diff(energies) < 0)
    assert energies[-1] < 0.2 * energies[0]


@pytest.mark.parametrize("kind", ["combinatorial", "cotan"])
def test_implicit_steps_never_raise_the_dirichlet_energy(kind):
    rng = np.random.default_rng(2)
    f = np.stack([rng.normal(size=MESH.n_vertices), MESH.vertices[:, 0] ** 2], axis=1)
    energies = [dirichlet_energy(MESH, f, kind)]
    for _ in range(6):
        f = smooth_function(MESH, f, 1, method="implicit", step=0.01 if kind == "cotan" else 0.5, kind=kind)
        energies.append(dirichlet_energy(MESH, f, kind))
    assert np.all(np.diff(energies) < 0)


def test_explicit_with_a_full_step_is_a_power_of_the_averaging_operator():
    f = MESH.vertices[:, 1] ** 3
    A = averaging_operator(MESH, "distance")
    assert np.abs(smooth_function(MESH, f, 3, kind="distance") - A @ (A @ (A @ f))).max() < 1e-14
    half = smooth_function(MESH, f, 2, step=0.5)
    B = averaging_operator(MESH)
    g = 0.5 * (f + B @ f)
    assert np.abs(half - 0.5 * (g + B @ g)).max() < 1e-14


def test_implicit_step_is_backward_euler_of_the_heat_equation():
    f = MESH.vertices[:, 2]
    t = 0.05
    L, M = laplacian(MESH), mass_matrix(MESH)
    expected = spla.spsolve((M + t * L).tocsc(), spla.spsolve((M + t * L).tocsc(), M @ f) * M.diagonal())
    assert np.abs(smooth_function(MESH, f, 2, method="implicit", step=t) - expected).max() < 1e-12
    # on the unit sphere z is an eigenfunction (l = 1, eigenvalue ~2): damped by 1 / (1 + 2 t) per step
    sphere = TriMesh.icosphere(4)
    z = sphere.vertices[:, 2]
    out = smooth_function(sphere, z, 3, method="implicit", step=t)
    assert np.abs(out - z / (1 + 2 * t) ** 3).max() < 2e-3


def test_implicit_is_stable_for_huge_steps():
    rng = np.random.default_rng(3)
    f = rng.normal(size=MESH.n_vertices)
    M = mass_matrix(MESH)
    mean = (M @ f).sum() / M.sum()
    for t in (1e3, 1e8):
        out = smooth_function(MESH, f, 5, method="implicit", step=t)
        assert np.all(np.isfinite(out))
        assert np.abs(out - mean).max() < 1e-2 * np.abs(f - mean).max() * (1e3 / t) ** 0.5 + 1e-9
        assert (M @ out).sum() == pytest.approx((M @ f).sum(), rel=1e-13 * t)  # heat is conserved (to t |L| eps)
        assert out @ (M @ out) <= f @ (M @ f)
    with pytest.raises(ValueError, match="^step: explicit steps need 0 < step <= 1"):
        smooth_function(MESH, f, 1, step=1.5)


@pytest.mark.parametrize(
    "method,kind,iterations,factor",
    [("explicit", "combinatorial", 5, 0.3), ("explicit", "cotan", 3, 0.3), ("implicit", "cotan", 3, 0.2),
     ("implicit", "combinatorial", 3, 0.3)],
)  # fmt: skip
def test_a_noisy_sphere_gets_rounder(method, kind, iterations, factor):
    mesh = _noisy_sphere()
    out = smooth_mesh(mesh, iterations, method=method, kind=kind)
    assert isinstance(out, TriMesh) and np.array_equal(out.faces, mesh.faces)
    assert _roughness(out) < factor * _roughness(mesh)
    # and closer to the unit sphere's directions: the normals agree with the radial ones
    radial = out.vertices / np.linalg.norm(out.vertices, axis=1, keepdims=True)
    before = mesh.vertices / np.linalg.norm(mesh.vertices, axis=1, keepdims=True)
    assert np.einsum("ij,ij->i", out.vertex_normals, radial).mean() > np.einsum("ij,ij->i", mesh.vertex_normals, before).mean()


def test_implicit_flow_keeps_the_centre_and_shrinks_a_sphere_slowly():
    sphere = TriMesh.icosphere(3)
    out = smooth_mesh(sphere, 4, method="implicit", step=1e-3)
    r = np.linalg.norm(out.vertices, axis=1)
    assert np.abs(out.vertices.mean(axis=0)).max() < 1e-12
    assert r.std() < 4e-7  # a sphere stays round: x, y, z are near eigenvectors (measured 2.7e-7)
    assert 0.98 < r.mean() < 1.0  # r' = r / (1 + 2 t / r^2) per step
    assert r.mean() == pytest.approx(1 / (1 + 2e-3) ** 4, rel=2e-3)
    # big steps stay finite and round (conformalized flow: no pinching)
    big = smooth_mesh(_noisy_sphere(), 3, method="implicit", step=1.0)
    assert np.all(np.isfinite(big.vertices)) and _roughness(big) < 0.1


def test_zero_iterations_and_bad_arguments():
    f = MESH.vertices[:, 0]
    assert np.array_equal(smooth_function(MESH, f, 0), f)
    assert np.array_equal(smooth_mesh(MESH, 0).vertices, MESH.vertices)
    with pytest.raises(ValueError, match="^iterations: expected an integer >= 0"):
        smooth_function(MESH, f, -1)
    with pytest.raises(ValueError, match="^method: expected 'explicit' or 'implicit'"):
        smooth_mesh(MESH, 1, method="jacobi")
    with pytest.raises(ValueError, match="^kind: expected one of"):
        smooth_mesh(MESH, 1, kind="uniform")
    with pytest.raises(ValueError, match="^step: expected a time > 0"):
        smooth_function(MESH, f, 1, method="implicit", step=-1.0)
    with pytest.raises(ValueError, match="^step: expected a finite number"):
        smooth_function(MESH, f, 1, step=np.nan)
    with pytest.raises(ValueError, match=r"^f: expected shape \(642,\) or \(642, k\)"):
        smooth_function(MESH, f[:-1])
    with pytest.raises(TypeError, match="^mesh: expected a geodesia.TriMesh"):
        smooth_mesh(MESH.vertices)
