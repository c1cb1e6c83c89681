"""The intrinsic Delaunay triangulation and its Laplacian: non-negative weights on obtuse,
perturbed, sliver and non-orientable meshes, the same surface (areas, linear precision on
flat meshes), minimal Dirichlet energy, and the sphere's spectrum."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from geodesia import TriMesh
from geodesia.surface.intrinsic import IntrinsicTriangulation, intrinsic_delaunay, intrinsic_delaunay_laplacian
from geodesia.surface.operators import adjacency_weights, laplacian, mass_matrix
from tests.mesh.cases import flat_grid, needle_lattice, perturbed_sphere


def _squeezed_sphere(k: int, shift: float = 0.8) -> TriMesh:
    """Icosphere projected from a point off its centre: smooth, with obtuse faces near one pole."""
    s = TriMesh.icosphere(k)
    v = s.vertices + [0.0, 0.0, shift]
    return TriMesh(v / np.linalg.norm(v, axis=1, keepdims=True), s.faces)


def _needle_ellipsoid() -> TriMesh:
    s = TriMesh.icosphere(3)
    return TriMesh(s.vertices * [20.0, 1.0, 1.0], s.faces)  # slivers with 170-degree angles


def _jittered_flat(n: int = 15, amount: float = 0.35, seed: int = 2) -> TriMesh:
    """A flat grid with its interior vertices moved at random (no face turns over)."""
    base = flat_grid(n, 2.0)
    rng = np.random.default_rng(seed)
    v = base.vertices.copy()
    inner = np.ones(len(v), dtype=bool)
    inner[base.boundary_loops[0]] = False
    v[inner, :2] += amount * (2.0 / (n - 1)) * rng.uniform(-1, 1, size=(int(inner.sum()), 2))
    return TriMesh(v, base.faces)


def _mobius(n: int = 40, w: int = 4) -> TriMesh:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    s = np.linspace(-0.3, 0.3, w)
    T, S = np.meshgrid(t, s, indexing="ij")
    pts = np.stack([(1 + S * np.cos(T / 2)) * np.cos(T), (1 + S * np.cos(T / 2)) * np.sin(T), S * np.sin(T / 2)], -1)
    idx = np.arange(n * w).reshape(n, w)
    nxt = np.roll(idx, -1, axis=0)
    nxt[-1] = idx[0, ::-1]  # the half twist
    a, b, c, d = idx[:, :-1].ravel(), idx[:, 1:].ravel(), nxt[:, :-1].ravel(), nxt[:, 1:].ravel()
    return TriMesh(pts.reshape(-1, 3), np.concatenate([np.stack([a, c, d], 1), np.stack([a, d, b], 1)]))


def _off_diagonal_min(L) -> float:
    W = -L.tocoo()
    return float(W.data[W.row != W.col].min())


def _interior(mesh: TriMesh) -> np.ndarray:
    mask = np.ones(mesh.n_vertices, dtype=bool)
    for loop in mesh.boundary_loops:
        mask[loop] = False
    return mask


def test_a_delaunay_mesh_is_left_as_it_is():
    mesh = TriMesh.icosphere(3)
    tri = intrinsic_delaunay(mesh)
    assert tri.n_flips == 0 and tri.delaunay and tri.sheets == 1
    assert np.array_equal(tri.faces, mesh.faces)
    L, M = intrinsic_delaunay_laplacian(mesh)
    assert abs(L - laplacian(mesh)).max() < 1e-13
    assert abs(M - mass_matrix(mesh)).max() == 0


@pytest.mark.parametrize(
    "mesh",
    [perturbed_sphere(3, 0.35), perturbed_sphere(4, 0.45), _needle_ellipsoid(), _squeezed_sphere(3), needle_lattice(21, 41)],
    ids=["perturbed", "perturbed-degree-2", "sliver-ellipsoid", "squeezed", "needles"],
)  # fmt: skip
def test_weights_become_non_negative_on_the_same_surface(mesh):
    assert adjacency_weights(mesh).min() < -1e-3  # the mesh's own cotangent weights are not
    tri = intrinsic_delaunay(mesh)
    assert tri.delaunay and tri.n_flips > 0
    assert tri.sheets == (1 if mesh.is_closed and mesh.is_oriented else 2)
    assert tri.adjacency_weights().min() >= -1e-12
    # flips keep the surface, and its area
    assert tri.face_areas.sum() == pytest.approx(tri.sheets * mesh.face_areas.sum(), rel=1e-12)
    L, M = intrinsic_delaunay_laplacian(mesh)
    assert abs(L - L.T).max() < 1e-12 * abs(L).max()
    assert np.abs(L @ np.ones(mesh.n_vertices)).max() < 1e-12 * abs(L).max()
    assert _off_diagonal_min(L) >= -1e-12
    assert M.sum() == pytest.approx(mesh.face_areas.sum(), rel=1e-12)
    assert mass_matrix(mesh, "barycentric").sum() == pytest.approx(intrinsic_delaunay_laplacian(mesh, mass="barycentric")[1].sum(), rel=1e-12)
    lowest = spla.eigsh(L, k=1, M=M, sigma=-1.0, return_eigenvectors=False)[0]
    assert abs(lowest) < 1e-9  # PSD, constants in the kernel


def test_intrinsic_dirichlet_energy_is_at_most_the_meshs():
    # Rippa's theorem, intrinsically: the Delaunay triangulation minimises f^T L f for every f
    mesh = perturbed_sphere(3, 0.4)
    L, Li = laplacian(mesh), intrinsic_delaunay_laplacian(mesh)[0]
    rng = np.random.default_rng(5)
    for f in [rng.normal(size=mesh.n_vertices), mesh.vertices[:, 0], np.sin(3 * mesh.vertices[:, 1])]:
        assert f @ (Li @ f) <= f @ (L @ f) * (1 + 1e-12)
    f = rng.normal(size=mesh.n_vertices)
    assert f @ (Li @ f) < 0.999 * (f @ (L @ f))  # strictly, for rough f


@pytest.mark.parametrize("mesh", [_jittered_flat(), needle_lattice(15, 31)], ids=["jittered", "needles"])
def test_flat_meshes_keep_linear_precision(mesh):
    tri = intrinsic_delaunay(mesh, tufted=False)
    assert tri.n_flips > 0 and tri.sheets == 1
    L = tri.laplacian()
    inner = _interior(mesh)
    for f in (mesh.vertices[:, 0], mesh.vertices[:, 1], 2 * mesh.vertices[:, 0] - mesh.vertices[:, 1] + 1):
        assert np.abs((L @ f)[inner]).max() < 1e-11
    # the flipped triangulation is a planar triangulation of the same domain: interior edges >= 0
    W = tri.adjacency_weights().tocoo()
    boundary = ~inner
    interior_edges = ~(boundary[W.row] & boundary[W.col])
    assert W.data[interior_edges].min() >= -1e-12


def test_smooth_obtuse_sphere_spectrum_converges():
    exact = np.array([l * (l + 1) for l in range(4) for _ in range(2 * l + 1)], dtype=float)
    errors = []
    for k, bound in ((3, 2.0), (4, 0.35)):  # measured 1.674 and 0.266
        mesh = _squeezed_sphere(k)
        assert adjacency_weights(mesh).min() < 0
        L, M = intrinsic_delaunay_laplacian(mesh)
        w = np.sort(spla.eigsh(L, k=len(exact), M=M, sigma=-0.5, return_eigenvectors=False))
        errors.append(np.abs(w - exact).max())
        assert errors[-1] < bound
    assert errors[0] / errors[1] > 3.5


def test_edges_and_result_fields():
    mesh = perturbed_sphere(2, 0.4)
    tri = intrinsic_delaunay(mesh)
    assert isinstance(tri, IntrinsicTriangulation)
    assert repr(tri) == f"IntrinsicTriangulation(n_vertices=162, n_faces=320, sheets=1, n_flips={tri.n_flips}, delaunay=True)"
    assert tri.edges.shape == (len(mesh.edges), 2) and tri.edge_lengths.shape == (len(mesh.edges),)
    assert tri.n_faces == mesh.n_faces
    opp = tri.opposite.reshape(-1)
    assert np.array_equal(opp[opp], np.arange(len(opp)))  # an involution: every edge has two sides
    # the edge opposite a corner has the same length seen from both sides
    assert np.allclose(tri.corner_lengths.reshape(-1)[opp], tri.corner_lengths.reshape(-1), rtol=1e-14)
    # an intrinsic edge is a path on the surface: no shorter than the chord between its ends
    ends = tri.edges
    assert np.all(tri.edge_lengths >= np.linalg.norm(mesh.vertices[ends[:, 0]] - mesh.vertices[ends[:, 1]], axis=1) - 1e-12)


def test_non_oriented_meshes_use_the_tufted_cover():
    mesh = perturbed_sphere(2, 0.4)
    flipped = mesh.faces.copy()
    flipped[::7] = flipped[::7, ::-1]
    odd = TriMesh(mesh.vertices, flipped)
    assert not odd.is_oriented
    tri = intrinsic_delaunay(odd)
    assert tri.sheets == 2 and tri.delaunay
    L, M = intrinsic_delaunay_laplacian(odd)
    assert abs(L - intrinsic_delaunay_laplacian(mesh)[0]).max() < 1e-10  # orientation does not matter
    with pytest.raises(ValueError, match="^tufted: False needs a consistently oriented mesh"):
        intrinsic_delaunay(odd, tufted=False)


def test_a_mobius_strip_gets_a_psd_laplacian():
    mesh = _mobius()
    assert not mesh.is_oriented
    tri = intrinsic_delaunay(mesh)
    assert tri.sheets == 2 and tri.delaunay and tri.adjacency_weights().min() >= -1e-12
    L, M = intrinsic_delaunay_laplacian(mesh)
    assert M.sum() == pytest.approx(mesh.face_areas.sum(), rel=1e-12)
    eig = np.linalg.eigvalsh(L.toarray())
    assert abs(eig[0]) < 1e-10 and eig[1] > 1e-6


def test_the_tufted_cover_of_a_closed_mesh_is_two_copies():
    mesh = perturbed_sphere(2, 0.4)
    one, two = intrinsic_delaunay(mesh), intrinsic_delaunay(mesh, tufted=True)
    assert two.sheets == 2 and two.delaunay
    assert abs(one.laplacian() - two.laplacian()).max() < 1e-12


def test_max_flips_and_bad_arguments():
    mesh = perturbed_sphere(2, 0.4)
    tri = intrinsic_delaunay(mesh, max_flips=0)
    assert tri.n_flips == 0 and not tri.delaunay
    with pytest.raises(ValueError, match="^max_flips: expected an integer >= 0"):
        intrinsic_delaunay(mesh, max_flips=-1)
    with pytest.raises(TypeError, match="^tufted: expected a bool or None"):
        intrinsic_delaunay(mesh, tufted="yes")
    with pytest.raises(TypeError, match="^mesh: expected a geodesia.TriMesh"):
        intrinsic_delaunay_laplacian(mesh.faces)
    with pytest.raises(ValueError, match="^kind: expected one of 'barycentric', 'mixed'"):
        intrinsic_delaunay_laplacian(mesh, mass="voronoi")
