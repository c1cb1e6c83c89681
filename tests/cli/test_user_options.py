"""What a new user types: negative coordinates, --version, the metric command's output,
outputs and extras checked before the work, exit codes, warnings in one line (issue 17)."""

import sys

import numpy as np
import pytest

from geodesia import cli
from geodesia.cli import tasks
from geodesia.cli._parser import join_negative_points
from geodesia.io import read_image, read_swc

from .conftest import run_cli


def _coords(p):
    return ",".join(f"{v:.6f}" for v in p)


def test_negative_coordinates_parse(tmp_path, nifti, tree):
    image = read_image(nifti)
    c = tree.centerlines[0]
    phys = image.to_physical([c[3], c[-3]])
    assert (phys < 0).any()  # the image's origin is (-20, 5, 12.5): physical z is negative here
    out = tmp_path / "trace.swc"
    code, _, err = run_cli("trace", nifti, "--points", *map(_coords, phys), "--physical", "--sigmas", "1.5,2.5", "-o", out)
    assert code == 0, err
    rows = read_swc(out)
    assert np.abs(rows[-1, 2:5] - phys[-1][::-1]).max() < 1e-3  # SWC: x, y, z; ends at the negative point
    again = tmp_path / "again.swc"
    args = ["trace", str(nifti), "--points", _coords(phys[0]), "--sigmas", "1.5,2.5", "--physical", "-o", str(again),
            f"--points={_coords(phys[1])}"]  # the option may come back: the points extend
    assert cli.main(args) == 0
    np.testing.assert_allclose(read_swc(again), rows)


def test_negative_point_tokens_are_joined_to_their_option():
    argv = ["distance", "in.nii", "--seeds", "-5,64,115", "3,-2,1", "-.5,1,2", "-o", "d.nii", "--unreached", "-1"]
    assert join_negative_points(argv) == ["distance", "in.nii", "--seeds", "--seeds=-5,64,115", "3,-2,1", "--seeds=-.5,1,2",
                                          "-o", "d.nii", "--unreached", "-1"]
    assert join_negative_points(["--", "--points", "-1,2"]) == ["--", "--points", "-1,2"]


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.startswith("geodesia ")


def test_outside_point_is_a_usage_error(tmp_path, nifti, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["trace", str(nifti), "--points", "1,1,1", "-500,5,5", "-o", str(tmp_path / "t.swc")])
    assert exc.value.code == 2
    assert "outside the image" in capsys.readouterr().err


def test_vesselness_writes_the_response_by_default_and_the_cost_on_request(tmp_path, nifti, tree):
    on = tuple(np.rint(tree.centerlines[0][len(tree.centerlines[0]) // 2]).astype(int))
    written = {}
    for name, extra in (("vesselness.nii.gz", []), ("cost.nii.gz", ["--write", "cost"])):
        assert cli.main(["-q", "metric", str(nifti), "-o", str(tmp_path / name), "--kind", "vesselness", "--sigmas", "1.5,2.5",
                         *extra]) == 0  # fmt: skip
        written[name] = read_image(tmp_path / name).array
    v, cost = written["vesselness.nii.gz"], written["cost.nii.gz"]
    assert v[on] > 0.2 and v[on] > 20 * np.median(v) and v.max() <= 1  # vessels bright (Frangi's response in [0, 1))
    assert cost[on] < 0.1 * np.median(cost)  # vessels dark in the cost
    assert cli.main(["-q", "metric", str(nifti), "-o", str(tmp_path / "g.nii.gz"), "--kind", "gradient"]) == 0
    with pytest.raises(SystemExit) as exc:
        cli.main(["metric", str(nifti), "-o", str(tmp_path / "r.nii.gz"), "--kind", "gradient", "--write", "response"])
    assert exc.value.code == 2


def test_vtp_without_pyvista_fails_before_any_work(tmp_path, nifti, monkeypatch, capsys):
    def no_metric(*args, **kwargs):
        raise AssertionError("the metric was computed")

    # pyvista as if it were not installed (a None entry makes find_spec return None and an
    # import raise ImportError), so this runs where the test extra has installed pyvista too
    monkeypatch.setitem(sys.modules, "pyvista", None)
    monkeypatch.setattr(tasks, "build_metric", no_metric)
    monkeypatch.setattr(tasks, "load_image", no_metric)
    assert cli.main(["trace", str(nifti), "--points", "1,1,1", "5,5,5", "-o", str(tmp_path / "trace.vtp")]) == 1
    err = capsys.readouterr().err
    assert "pip install pyvista" in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_an_output_format_that_cannot_hold_the_data_is_refused_before_any_work(tmp_path, capsys):
    missing = tmp_path / "missing.png"  # never read: the output is checked first
    for args in (["distance", str(missing), "--seeds", "1,1", "-o", str(tmp_path / "d.png")],
                 ["segment", str(missing), "--seeds", "1,1", "-o", str(tmp_path / "l.png"), "--distance", str(tmp_path / "d.jpg")],
                 ["metric", str(missing), "-o", str(tmp_path / "v.png")]):  # fmt: skip
        with pytest.raises(SystemExit) as exc:
            cli.main(args)
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert "float image is written as .nii.gz" in err and "missing" not in err, err


def test_the_radius_warning_is_one_line(tmp_path, nifti, tree):
    c = tree.centerlines[0]
    out = tmp_path / "trace.swc"
    # the trunk is up to 3 voxels wide; one scale smaller than that, and a second one
    code, _, err = run_cli("trace", nifti, "--points", _coords(c[3]), _coords(c[-3]), "--sigmas", "0.5,1", "-o", out)
    assert code == 0, err
    lines = [line for line in err.splitlines() if line]
    assert len(lines) == 1 and lines[0].startswith("geodesia trace: warning: radii: ") and "largest scale" in lines[0], err
