"""``geodesia batch`` on a real dask LocalCluster with 2 workers."""

import csv
import json

import numpy as np
import pytest
from PIL import Image as PILImage

from geodesia.io import Image, read_image, read_swc, write_image

from .conftest import SPACING, run_cli

pytest.importorskip("distributed")


def test_batch_six_files_one_corrupt_then_resume(tmp_path, tree):
    src = tmp_path / "in"
    src.mkdir()
    pts = tmp_path / "pts"
    pts.mkdir()
    c = tree.centerlines[0]
    for k in range(6):
        name = f"scan{k}"
        if k == 3:
            (src / f"{name}.nii.gz").write_bytes(b"corrupt")
        else:
            shifted = np.roll(tree.image, k, axis=2)
            write_image(src / f"{name}.nii.gz", Image(shifted.astype(np.float32), SPACING))
        q = c + [0, 0, k]
        (pts / f"{name}.csv").write_text("z,y,x\n" + "\n".join(",".join(map(str, p)) for p in (q[3], q[-3])))
    out = tmp_path / "out"
    code, stdout, err = run_cli("batch", str(src / "*.nii.gz"), "--task", "trace", "--points-from", pts, "-o", out,
                                "--workers", "2", "--sigmas", "1.5,2.5")
    assert code == 1, err  # one failure
    rows = list(csv.DictReader((out / "manifest.csv").read_text().splitlines()))
    first = {r["input"]: r["seconds"] for r in rows}
    assert [r["status"] for r in rows] == ["ok", "ok", "ok", "error", "ok", "ok"]
    assert "scan3.nii.gz" in rows[3]["error"] or "cannot read" in rows[3]["error"]
    assert sorted(p.name for p in out.glob("*.swc")) == [f"scan{k}.swc" for k in (0, 1, 2, 4, 5)]
    assert len(read_swc(out / "scan0.swc")) > 10
    meta = json.loads((out / "manifest.json").read_text())
    assert meta["task"] == "trace" and len(meta["files"]) == 6
    # rerun: completed outputs are skipped, the corrupt file fails again
    code, stdout, _ = run_cli("batch", str(src / "*.nii.gz"), "--task", "trace", "--points-from", pts, "-o", out,
                              "--workers", "2", "--sigmas", "1.5,2.5")
    assert code == 1
    rows = list(csv.DictReader((out / "manifest.csv").read_text().splitlines()))
    assert [r["status"] for r in rows] == ["skipped", "skipped", "skipped", "error", "skipped", "skipped"]
    assert "5 skipped" in stdout
    assert all(r["seconds"] == first[r["input"]] and float(r["seconds"]) > 0 for r in rows if r["status"] == "skipped")


def test_batch_distance_on_pngs_writes_float_tiffs_as_the_distance_command_does(tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    yy = np.mgrid[:24, :32][0]
    for k in range(2):
        PILImage.fromarray((255 * np.exp(-((yy - 8 - 4 * k) ** 2) / 10.0)).astype(np.uint8)).save(src / f"pic{k}.png")
    seeds = tmp_path / "seeds.csv"
    seeds.write_text("y,x\n10,3\n")
    out = tmp_path / "out"
    code, _, err = run_cli("batch", str(src / "*.png"), "--task", "distance", "--points-from", seeds, "-o", out, "--workers", "1")
    assert code == 0, err
    assert sorted(p.name for p in out.glob("pic*")) == ["pic0.tif", "pic1.tif"]
    single = tmp_path / "single.tif"
    assert run_cli("distance", src / "pic1.png", "--seeds-file", seeds, "-o", single)[0] == 0
    d = read_image(out / "pic1.tif").array
    assert d.dtype == np.float32 and d.shape == (24, 32) and d.max() > 1
    np.testing.assert_array_equal(d, read_image(single).array)  # the same defaults: the same numbers
    code, _, err = run_cli("batch", str(src / "*.png"), "--task", "distance", "--points-from", seeds, "-o", tmp_path / "o2",
                           "--suffix", ".png")
    assert code == 2 and "--suffix" in err and not list((tmp_path / "o2").glob("*.png"))
