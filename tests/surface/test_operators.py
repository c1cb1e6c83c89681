"""Laplacians, vertex areas and mass matrices against closed forms.

The cotangent Laplacian with the mixed mass matrix on the unit icosphere has the
generalized eigenvalues l (l + 1) of the sphere to second order; on a flat mesh it
annihilates linear functions at interior vertices (any triangulation, obtuse included).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from geodesia import TriMesh
from geodesia.surface.operators import (
    adjacency_weights,
    averaging_operator,
    cotan_weights_from_lengths,
    dirichlet_energy,
    laplacian,
    mass_matrix,
    triangle_areas_from_lengths,
    vertex_areas,
    vertex_areas_from_lengths,
)
from tests.mesh.cases import flat_grid, needle_lattice, perturbed_sphere

KINDS = ("combinatorial", "distance", "cotan")


def _jittered_flat(n: int = 15, amount: float = 0.3, seed: int = 1) -> TriMesh:
    """A flat grid whose interior vertices moved at random (obtuse and skinny faces)."""
    base = flat_grid(n, 2.0)
    rng = np.random.default_rng(seed)
    v = base.vertices.copy()
    interior = np.ones(len(v), dtype=bool)
    interior[base.boundary_loops[0]] = False
    h = 2.0 / (n - 1)
    v[interior, :2] += amount * h * rng.uniform(-1, 1, size=(int(interior.sum()), 2))
    return TriMesh(v, base.faces)


def _interior(mesh: TriMesh) -> np.ndarray:
    mask = np.ones(mesh.n_vertices, dtype=bool)
    for loop in mesh.boundary_loops:
        mask[loop] = False
    return mask


# ---- the sphere's spectrum -----------------------------------------------------------------
EXACT = np.array([l * (l + 1) for l in range(4) for _ in range(2 * l + 1)], dtype=float)  # 16 values
# Largest error over l = 1..3 measured at subdivisions 2, 3, 4: 0.766, 0.197, 0.0496 (ratios 3.89, 3.97).
BOUNDS = {2: 1.0, 3: 0.26, 4: 0.066}


def _sphere_spectrum(k: int) -> np.ndarray:
    mesh = TriMesh.icosphere(k)
    w = spla.eigsh(laplacian(mesh), k=len(EXACT), M=mass_matrix(mesh), sigma=-0.5, which="LM", return_eigenvectors=False)
    return np.sort(w)


def test_sphere_eigenvalues_converge_at_second_order():
    errors = {}
    for k in BOUNDS:
        w = _sphere_spectrum(k)
        assert abs(w[0]) < 1e-12  # constants
        errors[k] = np.abs(w - EXACT)
        assert errors[k].max() <= BOUNDS[k], (k, errors[k].max())
    worst = [errors[k][4:].max() for k in sorted(BOUNDS)]
    assert worst[0] / worst[1] > 3.5 and worst[1] / worst[2] > 3.7  # about 4x per subdivision (h halves)
    for k in BOUNDS:  # and for each degree l separately
        assert errors[k][4:9].max() < errors[k][9:16].max()


# ---- flat meshes: linear precision ---------------------------------------------------------
@pytest.mark.parametrize("mesh", [flat_grid(11), _jittered_flat(), needle_lattice(9, 21)], ids=["grid", "jittered", "needles"])
def test_cotan_laplacian_annihilates_linear_functions_on_flat_meshes(mesh):
    L = laplacian(mesh)
    inner = _interior(mesh)
    rng = np.random.default_rng(0)
    for f in [mesh.vertices[:, 0], mesh.vertices[:, 1], mesh.vertices[:, :2] @ rng.normal(size=2) + 3.0]:
        assert np.abs((L @ f)[inner]).max() < 1e-12


def test_flat_grid_is_the_five_point_stencil_and_quadratics_are_exact():
    n = 9
    mesh = flat_grid(n, 2.0)
    h = 2.0 / (n - 1)
    L, M = laplacian(mesh), mass_matrix(mesh)
    inner = _interior(mesh)
    assert np.allclose(L.diagonal()[inner], 4.0, rtol=1e-14)  # axis edges weigh 1, diagonals 0
    x, y = mesh.vertices[:, 0], mesh.vertices[:, 1]
    # -Laplace(x^2 + y^2) = -4, exactly for the five-point stencil; M is h^2 inside
    assert np.allclose(M.diagonal()[inner], h * h, rtol=0, atol=1e-14)
    assert np.abs((L @ (x * x + y * y) + 4 * (M @ np.ones(mesh.n_vertices)))[inner]).max() < 1e-12


def test_dirichlet_energy_of_linear_functions_is_half_the_gradient_squared_times_area():
    mesh = _jittered_flat()
    g = np.array([0.7, -1.3])
    f = mesh.vertices[:, :2] @ g + 2.0
    area = mesh.face_areas.sum()
    assert dirichlet_energy(mesh, f) == pytest.approx(0.5 * (g @ g) * area, rel=1e-12)
    two = np.stack([f, mesh.vertices[:, 0]], axis=1)
    assert dirichlet_energy(mesh, two) == pytest.approx(0.5 * (g @ g + 1.0) * area, rel=1e-12)


def test_dirichlet_energy_of_z_on_the_sphere_tends_to_4pi_over_3():
    # 0.5 * integral over S^2 of |grad z|^2 = 0.5 * integral (1 - z^2) = 4 pi / 3
    errs = [abs(dirichlet_energy(m, m.vertices[:, 2]) - 4 * np.pi / 3) for m in (TriMesh.icosphere(k) for k in (2, 3, 4))]
    assert errs[0] / errs[1] > 3.5 and errs[1] / errs[2] > 3.5


# ---- structure ------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("mesh", [perturbed_sphere(2), _jittered_flat(7)], ids=["sphere", "flat"])
def test_laplacians_are_symmetric_with_zero_row_sums_and_psd(mesh, kind):
    W = adjacency_weights(mesh, kind)
    assert abs(W - W.T).max() == 0 and np.all(W.diagonal() == 0)
    assert W.nnz == 2 * len(mesh.edges)
    L = laplacian(mesh, kind)
    assert abs(L - L.T).max() == 0
    assert np.abs(L @ np.ones(mesh.n_vertices)).max() < 1e-12 * abs(L).max()
    eig = np.linalg.eigvalsh(L.toarray())
    assert eig[0] > -1e-12 * eig[-1] and eig[1] > 1e-8  # PSD, one connected component
    S = laplacian(mesh, kind, "symmetric")
    es = np.linalg.eigvalsh(S.toarray())
    assert es[0] > -1e-12
    assert es[-1] < 2 + 1e-12 or W.data.min() < 0  # the bound 2 needs non-negative weights
    assert np.abs(S @ np.sqrt(np.asarray(W.sum(axis=1)).ravel())).max() < 1e-12
    R = laplacian(mesh, kind, "random_walk")
    assert np.abs(R @ np.ones(mesh.n_vertices)).max() < 1e-12
    A = averaging_operator(mesh, kind)
    assert abs(R - (sp.identity(mesh.n_vertices) - A)).max() < 1e-14


def test_perturbed_sphere_has_negative_cotan_weights_yet_a_psd_laplacian():
    mesh = perturbed_sphere(3, 0.35)
    W = adjacency_weights(mesh)
    assert W.data.min() < 0  # non-Delaunay edges
    eig = spla.eigsh(laplacian(mesh), k=1, sigma=-1.0, which="LM", return_eigenvectors=False)
    assert eig[0] > -1e-10


def test_combinatorial_and_distance_weights():
    mesh = perturbed_sphere(1)
    e = mesh.edges
    W = adjacency_weights(mesh, "distance")
    assert np.allclose(np.asarray(W[e[:, 0], e[:, 1]]).ravel(), 1 / mesh.edge_lengths, rtol=1e-15)
    C = adjacency_weights(mesh, "combinatorial")
    deg = np.bincount(e.ravel(), minlength=mesh.n_vertices)
    assert np.array_equal(np.asarray(C.sum(axis=1)).ravel(), deg)
    A = averaging_operator(mesh)
    assert np.allclose(A @ mesh.vertices, (C @ mesh.vertices) / deg[:, None], rtol=0, atol=1e-15)


def test_cotan_weights_closed_forms():
    # equilateral triangle: every angle 60 degrees, one cotangent per (boundary) edge
    W = cotan_weights_from_lengths(np.array([[0, 1, 2]]), np.ones((1, 3)), 3)
    assert np.allclose(W.toarray(), (1 - np.eye(3)) / (2 * np.sqrt(3)), rtol=1e-15)
    # a regular hexagon fan (six equilateral triangles): interior spokes get 2 * cot(60) / 2
    t = np.arange(6) * np.pi / 3
    fan = TriMesh(np.vstack([[0, 0, 0], np.stack([np.cos(t), np.sin(t), 0 * t], 1)]),
                  [[0, 1 + i, 1 + (i + 1) % 6] for i in range(6)])  # fmt: skip
    W = adjacency_weights(fan)
    assert np.allclose(W[0, 1:].toarray(), 1 / np.sqrt(3), rtol=1e-14)
    assert np.allclose([W[1 + i, 1 + (i + 1) % 6] for i in range(6)], 1 / (2 * np.sqrt(3)), rtol=1e-14)
    # a 30-60-90 triangle, by angles
    W = cotan_weights_from_lengths(np.array([[0, 1, 2]]), np.array([[1.0, np.sqrt(3), 2.0]]), 3)
    assert W[1, 2] == pytest.approx(0.5 / np.tan(np.pi / 6)) and W[2, 0] == pytest.approx(0.5 / np.tan(np.pi / 3))
    assert abs(W[0, 1]) < 1e-15


# ---- vertex areas -------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["barycentric", "mixed"])
@pytest.mark.parametrize("mesh", [perturbed_sphere(3), needle_lattice(9, 21), _jittered_flat()], ids=["sphere", "needles", "jittered"])
def test_vertex_areas_sum_to_the_surface_area(mesh, kind):
    a = vertex_areas(mesh, kind)
    assert np.all(a > 0)
    assert a.sum() == pytest.approx(mesh.face_areas.sum(), rel=1e-12)
    M = mass_matrix(mesh, kind)
    assert sp.issparse(M) and M.shape == (mesh.n_vertices,) * 2 and M.nnz == mesh.n_vertices
    assert np.array_equal(M.diagonal(), a)


def test_mixed_areas_are_the_voronoi_cells_of_an_acute_triangle():
    p = np.array([[0.0, 0.0], [4.0, 0.0], [1.5, 3.0]])
    a, b, c = p
    d = 2 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
    ux = ((a @ a) * (b[1] - c[1]) + (b @ b) * (c[1] - a[1]) + (c @ c) * (a[1] - b[1])) / d
    uy = ((a @ a) * (c[0] - b[0]) + (b @ b) * (a[0] - c[0]) + (c @ c) * (b[0] - a[0])) / d
    o = np.array([ux, uy])

    def quad(q0, q1, q2, q3):  # shoelace area of a convex quadrilateral
        x = np.array([q0, q1, q2, q3])
        return 0.5 * abs(np.dot(x[:, 0], np.roll(x[:, 1], -1)) - np.dot(x[:, 1], np.roll(x[:, 0], -1)))

    expected = [quad(p[i], (p[i] + p[(i + 1) % 3]) / 2, o, (p[i] + p[(i + 2) % 3]) / 2) for i in range(3)]
    mesh = TriMesh(np.hstack([p, np.zeros((3, 1))]), [[0, 1, 2]])
    assert np.allclose(vertex_areas(mesh), expected, rtol=1e-14)


def test_mixed_areas_of_an_obtuse_triangle_are_half_and_quarters():
    mesh = TriMesh([[0, 0, 0], [4, 0, 0], [1, 0.5, 0]], [[0, 1, 2]])  # obtuse at vertex 2
    area = mesh.face_areas[0]
    assert np.allclose(vertex_areas(mesh), [area / 4, area / 4, area / 2], rtol=1e-15)
    assert np.allclose(vertex_areas(mesh, "barycentric"), area / 3, rtol=1e-15)


def test_areas_from_lengths_match_the_embedded_mesh():
    mesh = perturbed_sphere(2)
    assert np.allclose(triangle_areas_from_lengths(mesh.corner_lengths), mesh.face_areas, rtol=1e-12)
    assert np.array_equal(vertex_areas_from_lengths(mesh.faces, mesh.corner_lengths, mesh.n_vertices), vertex_areas(mesh))
    # Kahan's formula keeps needles accurate: sides 1, 1, 2 - 1e-9 (height ~ 3.2e-5)
    eps = 1e-9
    exact = 0.5 * (2 - eps) * np.sqrt(1 - (1 - eps / 2) ** 2)
    assert triangle_areas_from_lengths(np.array([[1.0, 1.0, 2 - eps]]))[0] == pytest.approx(exact, rel=1e-6)


# ---- odd meshes and bad input -------------------------------------------------------------
def test_unreferenced_vertices_get_zero_rows_and_keep_their_values_when_averaged():
    mesh = TriMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]], [[0, 1, 2]])
    for kind in KINDS:
        for norm in ("none", "random_walk", "symmetric"):
            L = laplacian(mesh, kind, norm)
            assert L[3].nnz == 0 or abs(L[3]).max() == 0
    assert vertex_areas(mesh)[3] == 0
    A = averaging_operator(mesh)
    assert (A @ np.arange(4.0))[3] == 3.0


def test_bad_arguments_name_themselves():
    mesh = TriMesh.icosphere(0)
    with pytest.raises(TypeError, match="^mesh: expected a geodesia.TriMesh"):
        laplacian(mesh.vertices)
    with pytest.raises(ValueError, match="^kind: expected one of 'combinatorial', 'distance', 'cotan'"):
        laplacian(mesh, "uniform")
    with pytest.raises(ValueError, match="^normalization: expected one of"):
        laplacian(mesh, "cotan", "sym")
    with pytest.raises(ValueError, match="^kind: expected one of 'barycentric', 'mixed'"):
        vertex_areas(mesh, "voronoi")
    with pytest.raises(ValueError, match=r"^f: expected shape \(12,\) or \(12, k\)"):
        dirichlet_energy(mesh, np.ones(11))
    with pytest.raises(ValueError, match="^corner_lengths: expected shape"):
        cotan_weights_from_lengths(mesh.faces, np.ones((3, 3)), 12)


def test_cotan_degrees_are_positive_even_with_negative_weights():
    # two needles on a shared edge: its weight is very negative, every degree is positive
    mesh = TriMesh([[0, 0, 0], [1, 0, 0], [0.5, 0.01, 0], [0.5, -0.01, 0]], [[0, 2, 1], [0, 1, 3]])
    W = adjacency_weights(mesh)
    assert W[0, 1] < -20
    assert np.asarray(W.sum(axis=1)).min() > 0
    S = laplacian(mesh, "cotan", "symmetric")
    assert np.linalg.eigvalsh(S.toarray())[0] > -1e-12
