"""``geodesia flatten`` and ``geodesia canonical`` on a rolled sheet (developable: the
flattening recovers the sheet up to a rigid motion) and on a sphere, and their errors."""

import importlib.util
import re

import numpy as np
import pytest
from scipy.spatial.distance import pdist

import geodesia
from geodesia.data import swiss_roll
from geodesia.io import read_mesh, write_mesh
from geodesia.mesh.trimesh import TriMesh

from .conftest import run_cli

STRESS = re.compile(r"stress ([0-9.e+-]+)")


@pytest.fixture(scope="module")
def roll(tmp_path_factory):
    """A 30 x 6 swiss roll written as OBJ, and its exact unrolling."""
    mesh, sheet = swiss_roll(30, 6)
    f = tmp_path_factory.mktemp("roll") / "roll.obj"
    write_mesh(f, mesh)
    return f, mesh, sheet


def test_flatten_unrolls_the_sheet(tmp_path, roll):
    src, mesh, sheet = roll
    out = tmp_path / "flat.off"
    code, stdout, err = run_cli("flatten", src, "-o", out)
    assert code == 0, err
    summary, wrote = stdout.strip().splitlines()
    assert summary.startswith("geodesia flatten: 180 vertices, landmarks all, stress ") and "0 flipped faces" in summary
    assert float(STRESS.search(summary).group(1)) < 1e-6
    assert wrote == f"geodesia flatten: wrote {out}"
    flat = read_mesh(out)
    np.testing.assert_array_equal(flat.faces, mesh.faces)
    assert flat.n_vertices == mesh.n_vertices and (flat.vertices[:, 2] == 0).all()
    d, truth = pdist(flat.vertices[:, :2]), pdist(sheet)
    assert np.abs(d - truth).max() < 1e-6 * truth.max()  # the sheet up to a rigid motion
    assert float(np.sqrt(np.sum((d - truth) ** 2) / np.sum(truth**2))) < 1e-6


def test_flatten_with_landmarks_and_mds(tmp_path, roll):
    src, _, sheet = roll
    out = tmp_path / "flat.obj"
    code, stdout, err = run_cli("flatten", src, "-o", out, "--landmarks", "40", "--method", "mds")
    assert code == 0, err
    assert "landmarks 40" in stdout and float(STRESS.search(stdout).group(1)) < 1e-3
    d, truth = pdist(read_mesh(out).vertices[:, :2]), pdist(sheet)
    assert np.abs(d - truth).max() < 1e-2 * truth.max()


def test_canonical_matches_the_python_api(tmp_path):
    sphere = TriMesh.icosphere(2)
    src, out = tmp_path / "sphere.off", tmp_path / "form.obj"
    write_mesh(src, sphere)
    code, stdout, err = run_cli("canonical", src, "-o", out, "--max-iterations", "50")
    assert code == 0, err
    assert stdout.startswith("geodesia canonical: 162 vertices, landmarks all, stress ") and f"wrote {out}" in stdout
    form = geodesia.surface.canonical_form(read_mesh(src, repair=True), max_iterations=50)
    back = read_mesh(out)
    np.testing.assert_array_equal(back.faces, sphere.faces)
    np.testing.assert_allclose(back.vertices, form.points, atol=1e-6)
    assert float(STRESS.search(stdout).group(1)) == pytest.approx(form.stress, rel=1e-2)


def test_canonical_of_the_roll_keeps_its_distances(tmp_path, roll):
    src, _, sheet = roll
    out = tmp_path / "form.off"
    code, stdout, err = run_cli("canonical", src, "-o", out)
    assert code == 0, err
    d, truth = pdist(read_mesh(out).vertices), pdist(sheet)
    assert float(STRESS.search(stdout).group(1)) < 1e-6 and np.abs(d - truth).max() < 1e-6 * truth.max()


def test_bad_input_is_one_line_with_exit_codes_and_no_output(tmp_path, roll):
    src, mesh, _ = roll
    two = TriMesh(np.vstack([mesh.vertices, mesh.vertices + [100.0, 0, 0]]), np.vstack([mesh.faces, mesh.faces + mesh.n_vertices]))
    pieces = tmp_path / "two.off"
    write_mesh(pieces, two)
    bad = tmp_path / "bad.off"
    bad.write_text("OFF\n3 1 0\n0 0 0\n1 0\n")
    out = tmp_path / "flat.obj"
    cases = [
        (["flatten", tmp_path / "missing.obj", "-o", out], 1, "missing.obj: no such mesh file"),
        (["flatten", pieces, "-o", out], 1, "two.off: mesh not connected (2 separate pieces)"),
        (["canonical", pieces, "-o", out], 1, "not connected"),
        (["flatten", bad, "-o", out], 1, "bad.off"),
        (["flatten", src, "-o", out, "--landmarks", "3"], 2, "--landmarks: expected at least 4"),
        (["flatten", src, "-o", out, "--landmarks", "500"], 2, "--landmarks: 500 landmarks, but roll.obj has only 180 vertices"),
        (["canonical", src, "-o", out, "--landmarks", "many"], 2, "invalid int value"),
        (["flatten", src, "-o", out, "--max-iterations", "0"], 2, "--max-iterations"),
        (["flatten", src, "-o", out, "--method", "isomap"], 2, "invalid choice"),
        (["flatten", src, "-o", tmp_path / "flat.txt"], 2, "-o: a mesh is written as .off, .obj"),
        (["canonical", src, "-o", tmp_path / "nodir" / "form.obj"], 1, "does not exist"),
        (["flatten", src], 2, "-o/--output"),
    ]
    if importlib.util.find_spec("pyvista") is None:
        cases.append((["flatten", src, "-o", tmp_path / "flat.ply"], 1, "writing .ply needs pyvista"))
    for args, code, needle in cases:
        c, stdout, err = run_cli(*args)
        assert c == code, (args, err)
        assert needle in err, (args, err)
        assert "Traceback" not in err and err.strip().count("\n") <= (20 if code == 2 else 0), err
        assert stdout == "", (args, stdout)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.off", "two.off"]


def test_progress_reports_distances_then_smacof_as_fractions(tmp_path, roll):
    from geodesia.cli.tasks import flatten_task

    seen = []
    r = flatten_task(roll[0], tmp_path / "flat.off", {"max_iterations": 5}, lambda stage, f: seen.append((stage, f)))
    stages = [s for s, _ in seen]
    assert stages[0] == "distances" and stages[-1] == "smacof" and stages == sorted(stages)  # "distances" < "smacof"
    assert all(0 <= f <= 1 for _, f in seen) and ("distances", 1.0) in seen
    assert r["outputs"] == [str(tmp_path / "flat.off")] and r["vertices"] == 180 and r["landmarks"] is None
