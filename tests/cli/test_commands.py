"""The real executable on volumes in every format: geometry round trips, traces that
match the Python API, segmentations, and one-line errors with the right exit codes."""

import json

import numpy as np
import pytest
from fileio.dicom import write_dicom_series

import geodesia
from geodesia.io import read_image, read_swc, write_image

from .conftest import DIRECTION, ORIGIN, SPACING, run_cli

FORMATS = [".nii.gz", ".nrrd", ".mha", ".tif", "dicom"]


def _write(folder, image, fmt):
    if fmt == "dicom":
        write_dicom_series(folder / "dcm", image.array, image.spacing, image.origin)
        return folder / "dcm"
    f = folder / f"in{fmt}"
    write_image(f, image)
    return f


@pytest.mark.parametrize("fmt", FORMATS)
def test_metric_keeps_the_geometry_of_every_format(tmp_path, volume_image, fmt):
    src = _write(tmp_path, volume_image, fmt)
    out = tmp_path / ("cost.tif" if fmt == ".tif" else "cost.nii.gz")
    code, _, err = run_cli("metric", src, "-o", out, "--kind", "intensity")
    assert code == 0, err
    a, b = read_image(src), read_image(out)
    assert b.shape == a.shape
    np.testing.assert_allclose(b.spacing, a.spacing, rtol=1e-5)
    if fmt not in (".tif",):  # TIFF stores spacing only
        np.testing.assert_allclose(b.origin, a.origin, atol=1e-3)
        np.testing.assert_allclose(b.direction, a.direction, atol=1e-5)
    if fmt in (".nii.gz", ".nrrd", ".mha"):
        np.testing.assert_allclose(a.origin, ORIGIN, atol=1e-3)
        np.testing.assert_allclose(a.direction, DIRECTION, atol=1e-5)


def test_trace_matches_the_python_api_in_physical_space(tmp_path, nifti, tree):
    c = tree.centerlines[0]
    pts = [c[3], c[len(c) // 2], c[-3]]
    image = read_image(nifti)
    phys = image.to_physical(pts)
    f = tmp_path / "points.json"
    f.write_text(json.dumps({"points": phys.tolist(), "space": "physical", "spacing": list(SPACING)}))
    out = tmp_path / "trace.swc"
    code, stdout, err = run_cli("trace", nifti, "--points-file", f, "--sigmas", "1.5,2.5", "-o", out)
    assert code == 0, err
    assert "wrote" in stdout
    rows = read_swc(out)
    # the same trace through the API, mapped with the image's direction cosines
    m = geodesia.metrics.vesselness(image.array.astype(float), (1.5, 2.5), spacing=image.spacing, origin=image.origin)
    with pytest.warns(UserWarning, match="largest scale"):  # the trunk is wider than sqrt(2) * 2.5 in places
        p = geodesia.minimal_path(m, image.to_index(phys), roi="auto")
    np.testing.assert_allclose(rows[:, 2:5], image.to_physical(p.points)[:, ::-1], atol=2e-3)
    assert np.abs(rows[0, 2:5] - phys[0][::-1]).max() < 1e-3
    # and in index coordinates on the command line, CSV out
    csv_out = tmp_path / "trace.csv"
    args = [",".join(f"{v:.6f}" for v in q) for q in image.to_index(phys)]
    assert run_cli("trace", nifti, "--points", *args, "--sigmas", "1.5,2.5", "-o", csv_out)[0] == 0
    assert csv_out.read_text().count("\n") == len(rows) + 1


def test_distance_and_segment(tmp_path, nifti, tree):
    c = tree.centerlines[0]
    seeds = tmp_path / "seeds.csv"
    seeds.write_text("x,y,z,label\n" + "\n".join(f"{q[2]},{q[1]},{q[0]},{lab}" for q, lab in ((c[2], 7), (c[-2], 9))))
    code, _, err = run_cli("segment", nifti, "--seeds-file", seeds, "-o", tmp_path / "lab.nii.gz",
                           "--distance", tmp_path / "d.nii.gz", "--max-distance", "5")
    assert code == 0, err
    lab = read_image(tmp_path / "lab.nii.gz")
    assert set(np.unique(lab.array)) == {0, 7, 9}
    assert lab.array[tuple(np.rint(c[2]).astype(int))] == 7
    d = read_image(tmp_path / "d.nii.gz").array
    assert (d[lab.array == 0] == -1).all() and d.max() <= 5 + 1e-3
    q = ",".join(str(int(v)) for v in np.rint(c[5]))
    code, _, err = run_cli("distance", nifti, "--seeds", q, "-o", tmp_path / "dist.tif", "--labels", tmp_path / "l.tif", "--metric", "intensity")
    assert code == 0, err
    assert read_image(tmp_path / "dist.tif").spacing == pytest.approx(SPACING, rel=1e-5)


def test_bad_input_is_one_line_with_exit_codes_and_no_output(tmp_path, nifti):
    out = tmp_path / "t.swc"
    cases = [
        (["trace", tmp_path / "missing.nii.gz", "--points", "1,1,1", "5,5,5", "-o", out], 1, "missing.nii.gz"),
        (["trace", nifti, "--points", "1,1,1", "500,5,5", "-o", out], 2, "outside the image"),
        (["trace", nifti, "--points", "1,1", "5,5", "-o", out], 2, "needs 3"),
        (["trace", nifti, "--points", "1,1,1", "5,5,5", "-o", tmp_path / "nodir" / "t.swc"], 1, "does not exist"),
        (["trace", nifti, "-o", out], 2, "--points"),
        (["trace", nifti, "--points", "1,1,1", "5,5,5", "-o", tmp_path / "t.txt"], 2, ".swc"),
        (["frobnicate"], 2, "invalid choice"),
    ]
    bad = tmp_path / "bad.nii.gz"
    bad.write_bytes(b"\x1f\x8b garbage")
    cases.append((["metric", bad, "-o", tmp_path / "c.nii.gz"], 1, "bad.nii.gz"))
    import SimpleITK as sitk

    sitk.WriteImage(sitk.Image([4, 4, 4, 3], sitk.sitkUInt8), str(tmp_path / "t4.nii.gz"))
    cases.append((["metric", tmp_path / "t4.nii.gz", "-o", tmp_path / "c.nii.gz"], 1, "4 dimensions"))
    pts = tmp_path / "p.json"
    pts.write_text(json.dumps({"points": [[1, 1, 1], [5, 5, 5]], "spacing": [1, 1, 1]}))
    cases.append((["trace", nifti, "--points-file", pts, "-o", out], 1, "spacing"))
    for args, code, needle in cases:
        c, _, err = run_cli(*args)
        assert c == code, (args, err)
        assert needle in err, (args, err)
        assert "Traceback" not in err and err.strip().count("\n") <= (20 if code == 2 else 0), err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.nii.gz", "p.json", "t4.nii.gz"]
    c, _, err = run_cli("--debug", "trace", tmp_path / "missing.nii.gz", "--points", "1,1,1", "5,5,5", "-o", out)
    assert c == 1 and "Traceback" in err
