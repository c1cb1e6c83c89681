"""Geodesic flattening and bending-invariant canonical forms."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import geodesia
from geodesia.data import swiss_roll
from geodesia.surface import CanonicalForm, Flattening, canonical_form, flatten, form_distance, form_distances

POSES = Path(__file__).resolve().parents[2] / ".." / "shared" / "datasets" / "sumner_deformation_transfer_poses"
MESHES = Path(__file__).resolve().parents[2] / ".." / "shared" / "datasets" / "peyre_meshes"


def _rigid_residual(x: np.ndarray, y: np.ndarray) -> float:
    a, b = x - x.mean(axis=0), y - y.mean(axis=0)
    U, _, Vt = np.linalg.svd(a.T @ b)
    return float(np.sqrt(np.mean(np.sum((a @ U @ Vt - b) ** 2, axis=1))))


# all pairs: rounding (measured 3e-15); landmarks: the placement's Gram-matrix distances round
# at about 1e-11 (measured 5.3e-11)
@pytest.mark.parametrize(("n_landmarks", "bound"), [(None, 1e-13), (40, 1e-10)])
def test_a_rolled_sheet_unrolls_to_the_sheet_up_to_a_rigid_motion(n_landmarks, bound):
    mesh, sheet = swiss_roll(50, 12)
    f = flatten(mesh, n_landmarks=n_landmarks)
    assert isinstance(f, Flattening) and f.uv.shape == (mesh.n_vertices, 2)
    assert f.stress < bound  # the mesh march is exact on a developable mesh
    assert _rigid_residual(f.uv, sheet) < bound * np.ptp(sheet)
    assert f.distortion.n_flipped == 0 and abs(f.distortion.mean_conformal - 1) < 100 * bound
    assert np.allclose(f.uv.mean(axis=0), 0, atol=1e-12 * np.ptp(sheet))  # centred
    assert (f.landmarks is None) == (n_landmarks is None)
    assert "\n" not in repr(f) and repr(f).startswith("Flattening(smacof, 600 vertices")
    if n_landmarks is None:  # the README's example (measured 1.8e-15, no flipped face)
        small = flatten(swiss_roll(40, 10)[0])
        assert small.stress < bound and small.distortion.n_flipped == 0


def _cap() -> geodesia.TriMesh:
    sphere = geodesia.TriMesh.icosphere(3)
    keep = sphere.vertices[:, 2] > 0.2
    faces = sphere.faces[keep[sphere.faces].all(axis=1)]
    used = np.unique(faces)
    remap = np.full(sphere.n_vertices, -1)
    remap[used] = np.arange(len(used))
    return geodesia.TriMesh(sphere.vertices[used], remap[faces])


def test_a_curved_cap_flattens_with_lower_stress_by_smacof_than_by_mds():
    cap = _cap()
    stages = []
    s = flatten(cap, progress=lambda stage, done, total: stages.append(stage))
    m = flatten(cap, "mds")
    assert s.stress < m.stress and s.embedding.iterations > 0
    assert stages[0] == "distances" and stages[-1] == "smacof"
    assert s.distortion.n_flipped == 0


def test_landmarks_on_a_curved_cap_come_close_to_every_pair():
    """The landmark path (landmark MDS, SMACOF on the landmarks, each vertex placed against
    them) on a surface that is not developable, against the all-pairs flattening."""
    cap = _cap()
    full = flatten(cap)
    few = flatten(cap, n_landmarks=40)
    assert len(few.landmarks) == 40 and few.distortion.n_flipped == 0
    assert np.allclose(few.uv.mean(axis=0), 0, atol=1e-12)
    # the stress of all pairs, for both maps: landmarks cost little (measured 0.0510 against 0.0499)
    from geodesia.embedding import distance_matrix, normalized_stress

    D = distance_matrix(cap, np.arange(cap.n_vertices))
    assert normalized_stress(few.uv, D) < 1.05 * normalized_stress(full.uv, D)


def test_flatten_refuses_what_it_cannot_do():
    mesh, _ = swiss_roll(10, 4)
    two = geodesia.TriMesh(np.r_[mesh.vertices, mesh.vertices + 100], np.r_[mesh.faces, mesh.faces + mesh.n_vertices])
    with pytest.raises(ValueError, match="^mesh: not connected"):
        flatten(two)
    with pytest.raises(ValueError, match="^method"):
        flatten(mesh, "isomap")
    with pytest.raises(ValueError, match="^n_landmarks"):
        flatten(mesh, n_landmarks=2)
    with pytest.raises(TypeError, match="^n_landmarks"):
        flatten(mesh, n_landmarks=4.0)


def test_the_canonical_form_of_a_sphere_is_a_round_shape_and_forms_compare():
    sphere = geodesia.TriMesh.icosphere(3)
    f = canonical_form(sphere)
    assert isinstance(f, CanonicalForm) and f.points.shape == (sphere.n_vertices, 3)
    r = np.linalg.norm(f.points, axis=1)
    assert r.std() / r.mean() < 0.05 and f.stress < 0.2
    assert f.as_mesh().n_faces == sphere.n_faces
    assert form_distance(f, f) < 1e-9
    moved = canonical_form(geodesia.TriMesh(sphere.vertices * [1.0, 1.0, 1.0] @ np.linalg.qr(np.arange(9.0).reshape(3, 3) + np.eye(3))[0],
                                            sphere.faces))  # fmt: skip
    assert form_distance(f, moved) < 0.01  # a rotated copy: the same form


def _load(path: Path) -> geodesia.TriMesh:
    if not path.exists():
        pytest.skip(f"{path.name} is absent from {path.parent}")
    return geodesia.io.read_mesh(path, repair=True)


def test_two_cat_poses_are_closer_than_a_cat_and_another_class():
    """Sumner's cat poses share their connectivity, their geodesic distances differ by a
    median 8 % (the poses stretch); camel and horse are other quadrupeds."""
    cats = [_load(POSES / f"cat-{name}.obj") for name in ("reference", "01")]
    others = [_load(MESHES / f"{name}.off") for name in ("camel", "horse")]
    forms = [canonical_form(m, n_landmarks=300) for m in cats + others]
    D = form_distances(forms)
    # geodesic distances from 50 of the reference pose's landmarks to all 300, in both poses
    # (measured median 7.97 %; 8.03 % over all pairs)
    marks = forms[0].landmarks
    d0, d1 = (np.array([geodesia.march(c, int(s)).distance[marks] for s in marks[:50]]) for c in cats)
    apart = d0 > 0
    stretch = np.median(np.abs(d1[apart] / d0[apart] - 1))
    assert 0.055 < stretch < 0.11
    assert D[0, 1] < min(D[0, 2], D[0, 3], D[1, 2], D[1, 3])  # measured 0.079 against at least 0.118 (RESULTS_embedding)
    assert D[0, 1] < 0.11  # 1.4x the measured 0.079
