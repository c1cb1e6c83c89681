"""Bad option values are usage errors (exit code 2) naming the option, whatever checks
them: argparse, or the task once the image is read (a scale wider than the image); points
files with a byte-order mark are read, fractional labels refused (issue 15)."""

import re

import numpy as np
import pytest

from geodesia import cli
from geodesia.io import read_image, write_image


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    folder = tmp_path_factory.mktemp("small")
    f = folder / "vol.nii.gz"
    write_image(f, (np.random.default_rng(0).random((10, 12, 14)) * 100 + 1).astype(np.float32))
    pic = folder / "img.tif"
    write_image(pic, (np.random.default_rng(1).random((20, 30)) * 200 + 20).astype(np.uint8))
    return f, pic


def _usage(argv, capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["-q", *map(str, argv)])
    return info.value.code, capsys.readouterr().err


@pytest.mark.parametrize(("extra", "option"), [
    (["--roi", "abc"], "--roi"), (["--roi", "-3"], "--roi"), (["--snap", "-1"], "--snap"), (["--snap", "nan"], "--snap"),
    (["--sigmas", "abc"], "--sigmas"), (["--sigmas", "-1"], "--sigmas"), (["--sigmas", "1,0"], "--sigmas"),
    (["--sigma", "-1", "--metric", "gradient"], "--sigma"), (["--power", "0"], "--power"), (["--eps", "-1"], "--eps"),
    (["--alpha", "inf", "--metric", "structure-tensor"], "--alpha"), (["--rho", "-1", "--metric", "structure-tensor"], "--rho"),
])  # fmt: skip
def test_bad_trace_option_values_exit_2_naming_the_option(small, tmp_path, capsys, extra, option):
    code, err = _usage(["trace", small[0], "--points", "1,1,1", "5,5,5", "-o", tmp_path / "t.swc", *extra], capsys)
    assert code == 2 and f"{option}: expected" in err, err
    assert not (tmp_path / "t.swc").exists()


@pytest.mark.parametrize("argv", [
    ["distance", "VOL", "--seeds", "1,1,1", "-o", "OUT/d.nii.gz", "--max-distance", "-1"],
    ["segment", "VOL", "--seeds", "1,1,1", "-o", "OUT/s.nii.gz", "--max-distance", "nan"],
    ["batch", "VOL", "--task", "metric", "-o", "OUT", "--workers", "0"],
    ["batch", "VOL", "--task", "metric", "-o", "OUT", "--sigmas", "-2"],
], ids=["distance", "segment", "batch-workers", "batch-sigmas"])  # fmt: skip
def test_bad_values_of_other_commands_exit_2(small, tmp_path, capsys, argv):
    code, err = _usage([a.replace("VOL", str(small[0])).replace("OUT", str(tmp_path)) for a in argv], capsys)
    assert code == 2 and "argument --" in err, err


@pytest.mark.parametrize("command", ["metric", "trace"])
def test_a_scale_wider_than_the_image_is_a_usage_error_naming_sigmas(small, tmp_path, capsys, command):
    out = ["-o", tmp_path / "m.nii.gz"] if command == "metric" else ["--points", "1,1,1", "5,5,5", "-o", tmp_path / "t.swc"]
    code, err = _usage([command, small[0], *out, "--sigmas", "1e6"], capsys)
    assert code == 2 and "--sigmas: 1e+06 is" in err, err


def test_points_csv_with_a_byte_order_mark_is_read(small, tmp_path):
    seeds = tmp_path / "seeds.csv"
    seeds.write_bytes(b"\xef\xbb\xbfy,x,label\n5,5,3\n10,20,7\n")
    out = tmp_path / "s.tif"
    assert cli.main(["-q", "segment", str(small[1]), "--seeds-file", str(seeds), "-o", str(out)]) == 0
    seg = read_image(out).array
    assert seg[5, 5] == 3 and seg[10, 20] == 7 and set(np.unique(seg)) == {3, 7}


@pytest.mark.parametrize(("name", "text", "message"), [
    ("seeds.csv", "y,x,label\n5,5,1\n10,20,1.7\n", r"seeds.csv: label: 1.7 \(point 2\) is not a whole number"),
    ("seeds.json", '{"points": [[5, 5], [10, 20]], "labels": [1, 2.5]}', r"seeds.json: labels: 2.5 \(point 2\) is not a whole"),
])  # fmt: skip
def test_fractional_labels_are_refused_naming_the_file(small, tmp_path, capsys, name, text, message):
    seeds = tmp_path / name
    seeds.write_text(text)
    assert cli.main(["-q", "segment", str(small[1]), "--seeds-file", str(seeds), "-o", str(tmp_path / "s.tif")]) == 1
    assert re.search(message, capsys.readouterr().err)
    assert not (tmp_path / "s.tif").exists()
