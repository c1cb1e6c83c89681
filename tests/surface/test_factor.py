"""SparseSolver and the Dirichlet (harmonic extension) solvers against dense solves and
exact discrete solutions."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from geodesia import TriMesh
from geodesia.surface.factor import DirichletSolver, SparseSolver, solve_dirichlet
from geodesia.surface.operators import laplacian, mass_matrix
from tests.mesh.cases import flat_grid, perturbed_sphere


def _boundary(mesh: TriMesh) -> np.ndarray:
    return np.concatenate(mesh.boundary_loops)


def test_sparse_solver_matches_dense_solves():
    rng = np.random.default_rng(0)
    n = 60
    B = sp.random(n, n, density=0.1, random_state=1) + sp.identity(n) * 4
    spd = (B @ B.T).tocsc()
    general = (B + sp.random(n, n, density=0.05, random_state=2)).tocsr()
    for A, sym in ((spd, True), (general, False)):
        solver = SparseSolver(A)
        assert solver.symmetric is sym and solver.backend in ("cholmod", "superlu") and solver.n == n
        b = rng.normal(size=(n, 3))
        x = solver.solve(b)
        assert x.shape == (n, 3)
        assert np.abs(x - np.linalg.solve(A.toarray(), b)).max() < 1e-10
        assert np.abs(solver.solve(b[:, 1]) - x[:, 1]).max() < 1e-13
    assert np.allclose(SparseSolver(np.diag([1.0, 2.0, 4.0])).solve([1, 1, 1]), [1, 0.5, 0.25], rtol=1e-15)


def test_sparse_solver_on_the_screened_laplacian():
    mesh = perturbed_sphere(3)
    L, M = laplacian(mesh), mass_matrix(mesh)
    A = M + 0.1 * L
    solver = SparseSolver(A, symmetric=True)
    f = mesh.vertices[:, 2].copy()
    x = solver.solve(M @ f)
    assert np.abs(A @ x - M @ f).max() < 1e-13
    assert repr(solver) == f"SparseSolver(n={mesh.n_vertices}, nnz={A.nnz}, symmetric=True, backend={solver.backend!r})"


def test_sparse_solver_rejects_bad_matrices_by_name():
    with pytest.raises(ValueError, match=r"^A: expected a non-empty square matrix, got shape \(3, 4\)"):
        SparseSolver(sp.random(3, 4, density=0.5, random_state=0))
    with pytest.raises(ValueError, match="^A: expected a square matrix"):
        SparseSolver(np.ones(3))
    with pytest.raises(ValueError, match="^A: the 642 x 642 matrix is singular"):
        SparseSolver(laplacian(TriMesh.icosphere(3)))  # constants are in the kernel
    with pytest.raises(ValueError, match="^A: the matrix has 1 non-finite entries"):
        SparseSolver(sp.diags([1.0, np.nan]))
    with pytest.raises(TypeError, match="^A: expected a real"):
        SparseSolver(np.array([["a", "b"], ["c", "d"]]))
    with pytest.raises(TypeError, match="^symmetric: expected a bool"):
        SparseSolver(sp.identity(3), symmetric="yes")
    solver = SparseSolver(sp.identity(3))
    with pytest.raises(ValueError, match=r"^b: expected shape \(3,\) or \(3, k\), got \(4,\)"):
        solver.solve(np.ones(4))


def test_harmonic_extension_of_linear_boundary_values_is_linear():
    mesh = flat_grid(15)
    b = _boundary(mesh)
    L = laplacian(mesh)
    xy = mesh.vertices[:, :2]
    x = solve_dirichlet(L, b, xy[b])
    assert x.shape == (mesh.n_vertices, 2)
    assert np.abs(x - xy).max() < 1e-12
    one = solve_dirichlet(L, b, xy[b, 0])
    assert one.shape == (mesh.n_vertices,) and np.abs(one - xy[:, 0]).max() < 1e-12


def test_poisson_with_a_right_hand_side_is_exact_for_quadratics_on_a_grid():
    mesh = flat_grid(13)
    b = _boundary(mesh)
    L, M = laplacian(mesh), mass_matrix(mesh)
    x, y = mesh.vertices[:, 0], mesh.vertices[:, 1]
    u = x * x + y * y  # -Laplace u = -4; the five-point stencil is exact on quadratics
    sol = solve_dirichlet(L, b, u[b], rhs=-4 * (M @ np.ones(mesh.n_vertices)))
    assert np.abs(sol - u).max() < 1e-12


def test_dirichlet_solver_reuses_its_factorisation_for_moving_handles():
    mesh = perturbed_sphere(2)
    L = laplacian(mesh)
    handles = np.array([0, 5, 17, 40])
    solver = DirichletSolver(L, handles)
    assert len(solver.free) == mesh.n_vertices - 4 and repr(solver).startswith("DirichletSolver(n=162, fixed=4, ")
    rng = np.random.default_rng(3)
    for _ in range(3):
        vals = rng.normal(size=(4, 3))
        x = solver.solve(vals)
        assert np.array_equal(x[handles], vals)
        assert np.abs((L @ x)[solver.free]).max() < 1e-12
        assert np.abs(x - solve_dirichlet(L, handles, vals)).max() < 1e-12
    # the harmonic extension of a constant is that constant
    assert np.abs(solver.solve(np.full(4, 2.5)) - 2.5).max() < 1e-12


def test_all_fixed_returns_the_values():
    L = laplacian(TriMesh.icosphere(0))
    solver = DirichletSolver(L, np.arange(12))
    assert solver.backend == "none"
    assert np.array_equal(solver.solve(np.arange(12.0)), np.arange(12.0))


def test_dirichlet_bad_arguments_name_themselves():
    L = laplacian(TriMesh.icosphere(1))
    with pytest.raises(ValueError, match="^fixed: 1 index"):
        DirichletSolver(L, [0, 3, 3])
    with pytest.raises(ValueError, match=r"^fixed: 1 index\(es\) out of range"):
        DirichletSolver(L, [0, 42])
    with pytest.raises(TypeError, match="^fixed: expected vertex indices"):
        DirichletSolver(L, [0.5])
    with pytest.raises(ValueError, match="^L: expected a non-empty square matrix"):
        DirichletSolver(L[:5], [0])
    solver = DirichletSolver(L, [0, 1])
    with pytest.raises(ValueError, match=r"^values: expected shape \(2,\) or \(2, d\)"):
        solver.solve(np.zeros(3))
    with pytest.raises(ValueError, match=r"^rhs: expected shape \(42, 3\)"):
        solver.solve(np.zeros((2, 3)), rhs=np.zeros(42))
    # two spheres, handles on one only: the other's block is singular
    a, b = TriMesh.icosphere(1), TriMesh.icosphere(1)
    two = TriMesh(np.vstack([a.vertices, b.vertices + 3]), np.vstack([a.faces, b.faces + 42]))
    with pytest.raises(ValueError, match="^fixed: the free block L\\[free, free\\] is singular"):
        DirichletSolver(laplacian(two), [0])
