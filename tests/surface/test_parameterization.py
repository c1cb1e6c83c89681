"""Parameterization of disks: boundary maps, flips, exactness on flat and developable meshes,
conformality against LSCM on the data sets, and the errors for meshes that are not disks."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia import TriMesh
from geodesia.surface.boundary import (
    boundary_parameter,
    disk_boundary,
    farthest_boundary_pair,
    map_to_circle,
    map_to_square,
)
from geodesia.surface.measures import signed_areas
from geodesia.surface.operators import laplacian
from geodesia.surface.parameterization import (
    Parameterization,
    lscm_matrix,
    lscm_residual,
    minimize_mips,
    parameterize,
)
from tests.mesh.cases import DATASETS, dataset_mesh
from tests.surface.cases import cut_cylinder, flat_disk, hemisphere

DATASET_DISKS = ["nefertiti", "mannequin", "venus", "camelhead", "lion"]


# ---- meshes -----------------------------------------------------------------------------
def _data(name: str) -> TriMesh:
    mesh = dataset_mesh(name)
    if mesh is None:
        pytest.skip(f"{name}.off is absent from {DATASETS}")
    return mesh


GENERATED = {"hemisphere": hemisphere, "cut_cylinder": cut_cylinder, "flat_disk": flat_disk}


def _mesh(name: str) -> TriMesh:
    return GENERATED[name]() if name in GENERATED else _data(name)


def similarity_error(uv: np.ndarray, target: np.ndarray) -> float:
    """Largest distance from ``uv`` to the best similarity image of ``target`` (complex least
    squares ``uv ~ a target + b``), relative to the target's size."""
    z, w = uv[:, 0] + 1j * uv[:, 1], target[:, 0] + 1j * target[:, 1]
    A = np.stack([w, np.ones_like(w)], axis=1)
    coef = np.linalg.lstsq(A, z, rcond=None)[0]
    size = np.abs(w - w.mean()).max()
    return float(np.abs(A @ coef - z).max() / (abs(coef[0]) * size))


# ---- the boundary -------------------------------------------------------------------------
def test_boundary_loop_keeps_the_mesh_on_its_left_and_maps_counter_clockwise():
    for mesh in (hemisphere(), flat_disk(), cut_cylinder()):
        loop = disk_boundary(mesh)
        assert sorted(loop.tolist()) == sorted(np.unique(mesh.boundary_loops[0]).tolist())
        for pos in (map_to_circle(mesh, loop), map_to_square(mesh, loop)):
            x, y = pos[:, 0], pos[:, 1]
            assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0  # counter-clockwise polygon
    mesh = flat_disk(k=40)
    pos = map_to_circle(mesh, disk_boundary(mesh), radius=2.0)
    np.testing.assert_allclose(np.linalg.norm(pos, axis=1), 2.0, rtol=1e-14)


def test_boundary_speeds_and_the_square_corners():
    mesh = cut_cylinder()
    loop = disk_boundary(mesh)
    t = boundary_parameter(mesh, loop, "chord")
    seg = np.linalg.norm(mesh.vertices[np.roll(loop, -1)] - mesh.vertices[loop], axis=1)
    np.testing.assert_allclose(np.diff(t), seg[:-1] / seg.sum(), rtol=1e-12)
    np.testing.assert_allclose(boundary_parameter(mesh, loop, "uniform"), np.arange(len(loop)) / len(loop))
    sq = map_to_square(mesh, loop, side=3.0)
    assert sq.min() == 0.0 and sq.max() == 3.0
    on_side = np.isclose(sq, 0.0) | np.isclose(sq, 3.0)
    assert on_side.any(axis=1).all()  # every vertex on a side
    corners = on_side.all(axis=1)
    assert corners.sum() == 4 and (sq[0] == 0).all()
    with pytest.raises(ValueError, match="speed"):
        boundary_parameter(mesh, loop, "arc")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="radius"):
        map_to_circle(mesh, loop, radius=-1.0)


def test_farthest_boundary_pair_is_the_exact_diameter():
    mesh = hemisphere()
    loop = disk_boundary(mesh)
    v = mesh.vertices[loop]
    d = np.linalg.norm(v[:, None] - v[None], axis=2)
    i, j = farthest_boundary_pair(mesh, loop)
    assert np.isclose(np.linalg.norm(mesh.vertices[i] - mesh.vertices[j]), d.max(), rtol=1e-15)


# ---- flips --------------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(GENERATED) + DATASET_DISKS)
def test_tutte_and_conformal_flip_no_face(name):
    mesh = _mesh(name)
    for method in ("tutte", "conformal"):
        p = parameterize(mesh, method)
        assert p.distortion.n_flipped == 0, (method, p)
        assert (signed_areas(p.uv, mesh.faces) > 0).all()


def test_the_mannequin_folds_lscm_and_harmonic_but_not_conformal():
    """The data set exercises the guarantee: LSCM and the harmonic map fold 4 faces each (as
    libigl's do), so "conformal" starts elsewhere and still ends with LSCM's conformality."""
    mesh = _data("mannequin")
    assert parameterize(mesh, "lscm").distortion.n_flipped > 0
    assert parameterize(mesh, "harmonic").distortion.n_flipped > 0
    p = parameterize(mesh, "conformal")
    assert p.start == "tutte" and p.iterations > 0 and p.distortion.n_flipped == 0
    assert p.distortion.mean_conformal <= parameterize(mesh, "lscm").distortion.mean_conformal


@pytest.mark.parametrize("boundary", ["circle", "square"])
def test_conformal_with_a_pinned_boundary_keeps_it_and_improves_on_harmonic(boundary):
    mesh = hemisphere()
    harmonic = parameterize(mesh, "harmonic", boundary=boundary)
    p = parameterize(mesh, "conformal", boundary=boundary)
    loop = disk_boundary(mesh)
    np.testing.assert_array_equal(p.uv[loop], harmonic.uv[loop])
    assert p.distortion.n_flipped == 0 and p.start == "harmonic"
    assert p.distortion.mean_conformal < harmonic.distortion.mean_conformal


def test_a_square_collapses_ears_away_from_its_corners():
    """A 2 x 1 grid: its two one-face corners fall on sides of the square (the corners go to
    the quarter points of the boundary length), so those faces collapse; the circle is fine."""
    pts, faces = _grid(9, 5, width=2.0)
    mesh = TriMesh(pts, faces)
    assert parameterize(mesh, "tutte", boundary="square").distortion.n_flipped == 2
    assert parameterize(mesh, "tutte").distortion.n_flipped == 0
    with pytest.raises(ValueError, match=r"^mesh: 2 face\(s\) with their three vertices on one side of the square"):
        parameterize(mesh, "conformal", boundary="square")


# ---- exactness on flat and developable meshes --------------------------------------------
@pytest.mark.parametrize("method", ["harmonic", "lscm", "conformal", "spectral"])
def test_a_flat_disk_is_reproduced_up_to_a_similarity(method):
    mesh = flat_disk()
    p = parameterize(mesh, method)
    tol = 1e-8 if method == "spectral" else 1e-10  # an eigensolver's accuracy
    assert similarity_error(p.uv, mesh.vertices[:, :2]) < tol
    assert abs(p.distortion.mean_conformal - 1) < tol


def test_lscm_is_exact_on_planar_and_developable_meshes():
    for mesh in (flat_disk(seed=3), cut_cylinder()):
        p = parameterize(mesh, "lscm")
        assert np.abs(p.distortion.conformal - 1).max() < 1e-10
        assert np.abs(p.distortion.area - 1).max() < 1e-10  # an isometry, up to the scale
    mesh = cut_cylinder()
    p = parameterize(mesh, "lscm")
    loop = disk_boundary(mesh)
    i, j = farthest_boundary_pair(mesh, loop)
    assert np.allclose(p.uv[[i, j]], [[0, 0], [np.linalg.norm(mesh.vertices[i] - mesh.vertices[j]), 0]], atol=1e-12)
    s = p.distortion.sigma
    np.testing.assert_allclose(s, s[0, 0], rtol=1e-10)  # one scale: the pins' chord over their unrolled distance


def test_the_mips_descent_recovers_the_identity_from_a_perturbed_start():
    mesh = flat_disk()
    rng = np.random.default_rng(1)
    loop = disk_boundary(mesh)
    start = mesh.vertices[:, :2] + rng.uniform(-0.01, 0.01, (mesh.n_vertices, 2))
    start[loop] = mesh.vertices[loop, :2]
    assert (signed_areas(start, mesh.faces) > 0).all()
    for newton in (True, False):
        uv, iterations = minimize_mips(mesh, start, loop, newton=newton, tolerance=0.0, max_iterations=500)
        assert 0 < iterations < 500
        assert np.abs(uv - mesh.vertices[:, :2]).max() < (1e-10 if newton else 1e-7)


def test_lscm_matrix_is_the_dirichlet_energy_minus_the_area():
    mesh = hemisphere()
    rng = np.random.default_rng(2)
    uv = rng.normal(size=(mesh.n_vertices, 2))
    x = np.concatenate([uv[:, 0], uv[:, 1]])
    Q = lscm_matrix(mesh)
    L = laplacian(mesh)
    dirichlet = 0.5 * (uv[:, 0] @ L @ uv[:, 0] + uv[:, 1] @ L @ uv[:, 1])
    np.testing.assert_allclose(0.5 * x @ Q @ x, dirichlet - signed_areas(uv, mesh.faces).sum(), rtol=1e-12)
    assert abs(Q - Q.T).max() < 1e-12
    C = lscm_residual(mesh)  # Levy's least squares: the same energy, face by face
    assert abs(2 * (C.T @ C) - Q).max() < 1e-12 * abs(Q).max()
    assert np.isclose(np.sum((C @ x) ** 2), 0.5 * x @ Q @ x, rtol=1e-12)


# ---- conformality on the data sets ----------------------------------------------------------
@pytest.mark.parametrize("name", DATASET_DISKS)
def test_conformal_is_at_least_as_conformal_as_lscm(name):
    mesh = _data(name)
    lscm = parameterize(mesh, "lscm").distortion
    conformal = parameterize(mesh, "conformal").distortion
    assert conformal.n_flipped == 0
    assert conformal.mean_conformal <= lscm.mean_conformal + 1e-4, (conformal, lscm)


def test_harmonic_and_lscm_match_libigl_figures_on_camelhead():
    """The area-weighted mean sigma1/sigma2 that libigl's harmonic (unit circle) and LSCM
    give on camelhead (1.084 and 1.074, measured with igl 2.6.3): the same maps."""
    mesh = _data("camelhead")
    assert round(parameterize(mesh, "harmonic").distortion.mean_conformal, 3) == 1.084
    assert round(parameterize(mesh, "lscm").distortion.mean_conformal, 3) == 1.074


def test_spectral_is_conformal_on_a_curved_disk():
    mesh = hemisphere()
    p = parameterize(mesh, "spectral")
    lscm = parameterize(mesh, "lscm")
    assert p.distortion.n_flipped == 0
    assert p.distortion.mean_conformal < lscm.distortion.mean_conformal + 1e-3
    np.testing.assert_allclose(signed_areas(p.uv, mesh.faces).sum(), mesh.face_areas.sum(), rtol=1e-12)
    np.testing.assert_allclose(p.uv.mean(axis=0), 0.0, atol=1e-12)


# ---- the result and the errors ----------------------------------------------------------------
def test_the_result_is_frozen_with_a_one_line_repr():
    mesh = hemisphere()
    p = parameterize(mesh, "harmonic")
    assert isinstance(p, Parameterization) and "\n" not in repr(p)
    assert repr(p).startswith("Parameterization(method='harmonic', boundary='circle'")
    assert not p.uv.flags.writeable
    with pytest.raises(AttributeError):
        p.method = "tutte"  # type: ignore[misc]
    np.testing.assert_allclose(np.linalg.norm(p.uv[disk_boundary(mesh)], axis=1), 1.0)


def _grid(n: int = 7, ny: int | None = None, width: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A flat n x ny grid of vertices (spacing 1, or ``width`` across x), two triangles per cell."""
    ny = n if ny is None else ny
    x, y = np.meshgrid(np.linspace(0, n - 1 if width is None else width, n), np.linspace(0, ny - 1 if width is None else width * (ny - 1) / (n - 1), ny), indexing="ij")
    pts = np.stack([x.ravel(), y.ravel(), np.zeros(n * ny)], axis=1)
    idx = np.arange(n * ny).reshape(n, ny)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel()
    return pts, np.stack([np.stack([a, b, d], 1), np.stack([a, d, c], 1)], 1).reshape(-1, 3)


def _torus_with_a_hole() -> TriMesh:
    n = 8
    u, v = np.meshgrid(2 * np.pi * np.arange(n) / n, 2 * np.pi * np.arange(n) / n, indexing="ij")
    pts = np.stack([(2 + np.cos(v)) * np.cos(u), (2 + np.cos(v)) * np.sin(u), np.sin(v)], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a, b = i * n + j, ((i + 1) % n) * n + j
    c, d = i * n + (j + 1) % n, ((i + 1) % n) * n + (j + 1) % n
    faces = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    return TriMesh(pts, faces[1:])


def test_meshes_that_are_not_disks_are_refused_with_what_they_are():
    with pytest.raises(ValueError, match=r"^mesh: a closed surface \(no boundary, Euler characteristic 2\); cut it to a disk first"):
        parameterize(TriMesh.icosphere(2))
    pts, faces = _grid()
    holes = np.delete(faces, [2 * (1 * 6 + 1), 2 * (1 * 6 + 1) + 1, 2 * (4 * 6 + 4), 2 * (4 * 6 + 4) + 1], axis=0)
    with pytest.raises(ValueError, match=r"^mesh: 3 boundary loops \(Euler characteristic -1\); parameterize needs a disk"):
        parameterize(TriMesh(pts, holes))
    with pytest.raises(ValueError, match=r"^mesh: one boundary loop but Euler characteristic -1 \(genus 1\)"):
        parameterize(_torus_with_a_hole())
    two = TriMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 0, 0], [6, 0, 0], [5, 1, 0]], [[0, 1, 2], [3, 4, 5]])
    with pytest.raises(ValueError, match=r"^mesh: 2 connected components"):
        parameterize(two, "tutte")
    lonely = TriMesh(np.concatenate([pts, [[9.0, 9.0, 0.0]]]), faces)
    with pytest.raises(ValueError, match=r"^mesh: 1 vertex\(es\) in no face, the first is vertex 49"):
        parameterize(lonely)
    mixed = faces.copy()
    mixed[0] = mixed[0, [0, 2, 1]]
    with pytest.raises(ValueError, match=r"^mesh: the faces are not consistently oriented"):
        parameterize(TriMesh(pts, mixed))
    with pytest.raises(TypeError, match="^mesh"):
        parameterize(pts)  # type: ignore[arg-type]


def test_bad_arguments_name_themselves():
    mesh = flat_disk()
    with pytest.raises(ValueError, match="^method"):
        parameterize(mesh, "arap")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="^boundary: expected one of 'free', got 'circle'"):
        parameterize(mesh, "lscm", boundary="circle")
    with pytest.raises(ValueError, match="^boundary: expected one of 'circle', 'square', got 'free'"):
        parameterize(mesh, "tutte", boundary="free")
    with pytest.raises(ValueError, match="^speed"):
        parameterize(mesh, "tutte", speed="fast")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="^max_iterations"):
        parameterize(mesh, max_iterations=-1)
    with pytest.raises(ValueError, match="^tolerance"):
        parameterize(mesh, tolerance=2.0)
