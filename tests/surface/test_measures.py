"""Distortion of maps into the plane: singular values against numpy's SVD of the 3-D
Jacobians, flips, area and conformal summaries; the MIPS energy's value, gradient, Hessian
and the largest orientation-keeping step."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia import TriMesh
from geodesia.surface.measures import Distortion, distortion, face_frames, signed_areas
from geodesia.surface.mips import MIPSEnergy, collapse_step, minimize_mips
from geodesia.surface.parameterization import parameterize
from tests.surface.cases import flat_disk, hemisphere


def _harmonic(mesh: TriMesh) -> np.ndarray:
    return np.array(parameterize(mesh, "harmonic").uv)


def _jacobians_3d(mesh: TriMesh, uv: np.ndarray) -> np.ndarray:
    """Per face the 2 x 3 map J with J (v_k - v_0) = uv_k - uv_0 and J n = 0 (numpy solve)."""
    v, f = mesh.vertices, mesh.faces
    e1, e2 = v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]
    M = np.stack([e1, e2, mesh.face_normals], axis=2)  # columns
    q = uv[f]
    rhs = np.stack([q[:, 1] - q[:, 0], q[:, 2] - q[:, 0], np.zeros((len(f), 2))], axis=2)  # (m, 2, 3)
    return np.linalg.solve(M.transpose(0, 2, 1), rhs.transpose(0, 2, 1)).transpose(0, 2, 1)


def test_singular_values_match_numpy_svd_of_the_3d_jacobians():
    mesh = hemisphere()
    rng = np.random.default_rng(0)
    uv = mesh.vertices[:, :2] @ rng.normal(size=(2, 2)) + 0.02 * rng.normal(size=(mesh.n_vertices, 2))
    d = distortion(mesh, uv)
    s = np.linalg.svd(_jacobians_3d(mesh, uv), compute_uv=False)
    np.testing.assert_allclose(d.sigma, s, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(d.conformal, s[:, 0] / s[:, 1], rtol=1e-9)
    w = mesh.face_areas / mesh.face_areas.sum()
    assert np.isclose(d.mean_conformal, np.sum(w * s[:, 0] / s[:, 1]), rtol=1e-12)
    ratio = np.sum(np.abs(signed_areas(uv, mesh.faces))) / mesh.face_areas.sum()
    np.testing.assert_allclose(d.area, s[:, 0] * s[:, 1] / ratio, rtol=1e-9)
    assert np.isclose(d.mean_area, np.sum(w * np.maximum(d.area, 1 / d.area)), rtol=1e-12)


def test_face_frames_keep_lengths_and_orientation():
    mesh = hemisphere()
    p = face_frames(mesh)
    lengths = np.linalg.norm(p[:, [2, 0, 1]] - p[:, [1, 2, 0]], axis=2)
    np.testing.assert_allclose(lengths, mesh.corner_lengths, rtol=1e-12)
    np.testing.assert_allclose(signed_areas(p.reshape(-1, 2), np.arange(3 * mesh.n_faces).reshape(-1, 3)), mesh.face_areas, rtol=1e-12)


def test_similarities_stretches_mirrors_and_folds():
    mesh = flat_disk()
    xy = mesh.vertices[:, :2]
    rot = np.array([[np.cos(0.7), -np.sin(0.7)], [np.sin(0.7), np.cos(0.7)]])
    d = distortion(mesh, 2.5 * xy @ rot.T + [3.0, -1.0])
    assert d.n_flipped == 0 and np.allclose(d.sigma, 2.5) and np.isclose(d.mean_conformal, 1) and np.isclose(d.mean_area, 1)
    d = distortion(mesh, xy * [3.0, 1.0])
    np.testing.assert_allclose(d.sigma, np.broadcast_to([3.0, 1.0], d.sigma.shape))
    np.testing.assert_allclose(d.area, 1.0)  # every face keeps its share of the area
    mirror = distortion(mesh, xy * [-1.0, 1.0])
    assert mirror.n_flipped == mesh.n_faces and np.allclose(mirror.conformal, 1)
    fold = xy.copy()
    centre = int(np.argmin(np.linalg.norm(xy, axis=1)))
    fold[centre] = [2.0, 0.0]  # pulled out across its neighbours
    d = distortion(mesh, fold)
    ring = np.flatnonzero((mesh.faces == centre).any(axis=1))
    assert 0 < d.n_flipped and set(d.flipped.tolist()) <= set(ring.tolist())
    collapsed = xy.copy()
    collapsed[mesh.faces[0]] = collapsed[mesh.faces[0, 0]]
    assert np.isinf(distortion(mesh, collapsed).mean_conformal) and 0 in distortion(mesh, collapsed).flipped


def test_distortion_checks_its_arguments_and_prints_one_line():
    mesh = flat_disk()
    d = distortion(mesh, mesh.vertices[:, :2])
    assert isinstance(d, Distortion) and "\n" not in repr(d) and repr(d).startswith("Distortion(faces=")
    with pytest.raises(ValueError, match=r"^uv: expected shape"):
        distortion(mesh, np.zeros((3, 2)))
    with pytest.raises(ValueError, match="^uv: 1 point"):
        distortion(mesh, np.where(np.arange(mesh.n_vertices)[:, None] == 0, np.nan, mesh.vertices[:, :2]))
    with pytest.raises(TypeError, match="^uv"):
        distortion(mesh, np.full((mesh.n_vertices, 2), "a"))
    with pytest.raises(TypeError, match="^mesh"):
        distortion(mesh.vertices, mesh.vertices[:, :2])  # type: ignore[arg-type]


def test_mips_value_is_the_area_weighted_sum_of_its_singular_value_ratio():
    mesh = hemisphere()
    uv = _harmonic(mesh) * [1.0, 0.7]
    d = distortion(mesh, uv)
    k = d.sigma[:, 0] / d.sigma[:, 1]
    assert np.isclose(MIPSEnergy(mesh).value(uv), np.sum(mesh.face_areas * (k + 1 / k)), rtol=1e-12)
    assert MIPSEnergy(mesh).value(uv * [-1.0, 1.0]) == np.inf


def test_mips_gradient_and_hessian_match_finite_differences():
    mesh = hemisphere()
    energy = MIPSEnergy(mesh)
    rng = np.random.default_rng(1)
    uv = _harmonic(mesh) + 0.001 * rng.normal(size=(mesh.n_vertices, 2))
    _, g = energy.value_and_gradient(uv)
    d = rng.normal(size=uv.shape)
    h = 1e-6
    fd = (energy.value(uv + h * d) - energy.value(uv - h * d)) / (2 * h)
    assert np.isclose(np.sum(g * d), fd, rtol=1e-7)
    # at a conformal map (a flat mesh's identity) every face's Hessian is already PSD: no projection
    flat = flat_disk()
    energy = MIPSEnergy(flat)
    x = flat.vertices[:, :2] * 2.0
    H = energy.hessian(x)
    d = rng.normal(size=x.shape)
    fd = (energy.value_and_gradient(x + h * d)[1] - energy.value_and_gradient(x - h * d)[1]) / (2 * h)
    np.testing.assert_allclose(H @ d.T.ravel(), fd.T.ravel(), atol=1e-6 * np.abs(fd).max())
    # elsewhere the projected Hessian is positive semi-definite
    Hd = MIPSEnergy(mesh).hessian(uv).toarray()
    assert np.linalg.eigvalsh(Hd).min() > -1e-9 * np.abs(Hd).max()


def test_max_step_is_where_the_first_face_collapses():
    mesh = hemisphere()
    energy = MIPSEnergy(mesh)
    rng = np.random.default_rng(2)
    uv = _harmonic(mesh)
    direction = rng.normal(size=uv.shape)
    t = energy.max_step(uv, direction)
    assert 0 < t < np.inf
    assert (signed_areas(uv + (1 - 1e-9) * t * direction, mesh.faces) > 0).all()
    after = signed_areas(uv + (1 + 1e-9) * t * direction, mesh.faces)
    assert (after <= 0).sum() >= 1
    assert np.isinf(energy.max_step(uv, uv))  # a pure scaling never collapses a face
    assert np.isinf(energy.max_step(uv, np.ones_like(uv)))  # nor does a translation


def test_projected_hessian_only_adds_the_negative_modes_back():
    """One triangle mapped by a stretch and shear: the projected Hessian is PSD, and it differs
    from the true one (finite differences of the gradient) by a PSD matrix of rank at most 2
    (the twist mode and one scaling mode, the negative ones of sigma1/sigma2 + sigma2/sigma1)."""
    mesh = TriMesh([[0, 0, 0], [1, 0, 0.2], [0.3, 0.9, 0]], [[0, 1, 2]])
    energy = MIPSEnergy(mesh)
    uv = np.array([[0.0, 0.0], [1.7, 0.2], [0.4, 0.6]])
    n = 3
    h = 1e-6
    true = np.zeros((2 * n, 2 * n))
    for k in range(2 * n):
        e = np.zeros(2 * n)
        e[k] = h
        step = e.reshape(2, n).T
        true[:, k] = ((energy.value_and_gradient(uv + step)[1] - energy.value_and_gradient(uv - step)[1]) / (2 * h)).T.ravel()
    proj = energy.hessian(uv).toarray()
    scale = np.abs(true).max()
    assert np.linalg.eigvalsh(true).min() < -1e-3 * scale  # a non-conformal face: the true Hessian is indefinite
    assert np.linalg.eigvalsh(proj).min() > -1e-9 * scale
    added = np.linalg.eigvalsh(proj - true)
    assert added.min() > -1e-6 * scale and (added > 1e-6 * scale).sum() <= 2


def test_minimize_mips_checks_its_start():
    mesh = flat_disk()
    xy = mesh.vertices[:, :2]
    with pytest.raises(ValueError, match="^uv: 264 flipped face"):
        minimize_mips(mesh, xy * [-1.0, 1.0], [0, 1])
    with pytest.raises(ValueError, match="^uv: expected shape"):
        minimize_mips(mesh, xy[:-1], [0, 1])
    with pytest.raises(ValueError, match="^fixed"):
        minimize_mips(mesh, xy, [0, mesh.n_vertices])
    uv, iterations = minimize_mips(mesh, xy, [0, 1])  # already conformal: nothing to do
    assert iterations == 0 and np.array_equal(uv, xy)


def test_the_hessian_on_free_coordinates_is_the_full_hessians_block():
    mesh = hemisphere()
    energy = MIPSEnergy(mesh)
    uv = _harmonic(mesh)
    free = np.setdiff1d(np.arange(2 * mesh.n_vertices), [0, 5, mesh.n_vertices + 0, mesh.n_vertices + 5])
    full = energy.hessian(uv).toarray()
    np.testing.assert_allclose(energy.hessian(uv, free).toarray(), full[np.ix_(free, free)], rtol=0, atol=1e-12 * np.abs(full).max())


@pytest.mark.parametrize("preconditioner", ["laplacian", "hessian"])
def test_minimize_mips_lowers_the_energy_without_flips_whatever_its_preconditioner(preconditioner):
    mesh = hemisphere()
    start = parameterize(mesh, "tutte").uv
    energy = MIPSEnergy(mesh)
    uv, iterations = minimize_mips(mesh, start, [0, 1], preconditioner=preconditioner)
    assert iterations > 0 and (signed_areas(uv, mesh.faces) > 0).all()
    floor = 2 * mesh.face_areas.sum()  # a conformal map's energy
    assert energy.value(uv) - floor < 0.5 * (energy.value(start) - floor)
    with pytest.raises(ValueError, match="^preconditioner: expected"):
        minimize_mips(mesh, start, [0, 1], preconditioner="cholesky")


def test_collapse_step_is_the_first_root_of_the_signed_areas():
    uv, faces = np.array([[0.0, 0], [1, 0], [0, 1]]), np.array([[0, 1, 2]])
    assert collapse_step(uv, np.array([[0.0, 0], [0, 0], [0, -2]]), faces) == 0.5
    assert collapse_step(uv, np.array([[0.0, 0], [0, 0], [0, 2]]), faces) == np.inf  # the face grows
