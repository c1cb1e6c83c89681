"""Outputs of the commands: all written or none, never one path for two outputs, and batch
inputs with the same name each with their own output (issue 15)."""

import csv

import numpy as np
import pytest

from geodesia import cli
from geodesia.cli import tasks
from geodesia.io import read_image, write_image
from geodesia.io._atomic import atomic_paths

from .conftest import run_cli


@pytest.fixture
def picture(tmp_path):
    f = tmp_path / "img.tif"
    write_image(f, (np.random.default_rng(0).random((20, 30)) * 200 + 20).astype(np.uint8))
    return f


def _left(folder):
    return sorted(p.name for p in folder.iterdir() if p.name != "img.tif")


def test_one_path_for_two_outputs_is_a_usage_error(tmp_path, picture):
    code, _, err = run_cli("distance", picture, "--seeds", "5,5", "-o", tmp_path / "d.tif", "--labels", tmp_path / "." / "d.tif")
    assert code == 2 and "--labels: the same file as -o" in err
    assert _left(tmp_path) == []


def test_a_folder_in_the_way_of_the_second_output_fails_before_the_first_is_written(tmp_path, picture):
    (tmp_path / "l.tif").mkdir()
    code, _, err = run_cli("distance", picture, "--seeds", "5,5", "-o", tmp_path / "d.tif", "--labels", tmp_path / "l.tif")
    assert code == 2 and "--labels" in err and "is a folder" in err
    assert _left(tmp_path) == ["l.tif"]


def test_a_failing_second_write_leaves_neither_output(tmp_path, picture, monkeypatch, capsys):
    real, calls = tasks.write_image, []

    def second_fails(path, image):
        calls.append(path)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        real(path, image)

    monkeypatch.setattr(tasks, "write_image", second_fails)
    argv = ["distance", str(picture), "--seeds", "5,5", "-o", str(tmp_path / "d.tif"), "--labels", str(tmp_path / "l.tif")]
    assert cli.main(argv) == 1
    assert "No space left on device" in capsys.readouterr().err
    assert len(calls) == 2 and _left(tmp_path) == []  # no output, no temporary file


def test_atomic_paths_commit_all_or_none(tmp_path):
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    a.write_text("old")
    with pytest.raises(RuntimeError), atomic_paths([a, b], [".txt", ".txt"]) as (ta, tb):
        ta.write_text("new")
        raise RuntimeError("the second write failed")
    assert a.read_text() == "old" and not b.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]
    with atomic_paths([a, b], [".txt", ".txt"]) as (ta, tb):
        ta.write_text("new")
        tb.write_text("b")
    assert a.read_text() == "new" and b.read_text() == "b"


def test_labels_a_png_cannot_hold_are_refused_before_the_work(tmp_path, picture):
    seeds = tmp_path / "seeds.csv"
    seeds.write_text("y,x,label\n5,5,1\n10,20,70000\n")
    code, _, err = run_cli("segment", picture, "--seeds-file", seeds, "-o", tmp_path / "s.png", "--distance", tmp_path / "d.tif")
    assert code == 2 and "-o: s.png is a PNG, which holds labels up to 65535; the largest label is 70000" in err
    assert _left(tmp_path) == ["seeds.csv"]


def test_batch_inputs_with_one_name_in_two_folders_get_one_output_each(tmp_path):
    pytest.importorskip("distributed")
    rng = np.random.default_rng(1)
    for k, seed in ((1, (2, 2, 2)), (2, (5, 5, 5))):
        (tmp_path / f"p{k}").mkdir()
        write_image(tmp_path / f"p{k}" / "scan.nii.gz", (rng.random((8, 9, 10)) + 1).astype(np.float32))
        (tmp_path / "seeds" / f"p{k}").mkdir(parents=True)
        (tmp_path / "seeds" / f"p{k}" / "scan.csv").write_text("z,y,x\n" + ",".join(map(str, seed)) + "\n")
    out = tmp_path / "out"
    code, _, err = run_cli("batch", tmp_path / "p*" / "scan.nii.gz", "--task", "distance", "--points-from", tmp_path / "seeds",
                           "-o", out, "--workers", "1")  # fmt: skip
    assert code == 0, err
    rows = list(csv.DictReader((out / "manifest.csv").read_text().splitlines()))
    assert [(r["status"], r["output"]) for r in rows] == [
        ("ok", str(out / "p1" / "scan.nii.gz")),
        ("ok", str(out / "p2" / "scan.nii.gz")),
    ]
    for k, seed in ((1, (2, 2, 2)), (2, (5, 5, 5))):
        d = read_image(out / f"p{k}" / "scan.nii.gz").array
        assert np.unravel_index(d.argmin(), d.shape) == seed  # each input with its own seeds


def test_batch_inputs_that_would_write_one_file_are_refused_naming_both(tmp_path):
    for suffix in (".nii.gz", ".nrrd"):
        write_image(tmp_path / f"scan{suffix}", np.ones((6, 7, 8), np.float32))
    (tmp_path / "seeds.csv").write_text("z,y,x\n1,1,1\n3,3,3\n")
    code, _, err = run_cli(
        "batch", tmp_path / "scan.*", "--task", "trace", "--points-from", tmp_path / "seeds.csv", "-o", tmp_path / "out"
    )
    assert code == 2
    assert "scan.nii.gz and " in err and "scan.nrrd would both write" in err and "scan.swc" in err
    assert not (tmp_path / "out" / "scan.swc").exists()
