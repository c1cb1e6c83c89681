"""The command line and the sample data."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import geodesia
from geodesia import cli, data


def test_demo_writes_results(tmp_path, capsys):
    assert cli.main(["demo", "-o", str(tmp_path / "out")]) == 0
    rows = geodesia.io.read_swc(tmp_path / "out" / "trace.swc")
    assert (rows[:, 6] == -1).sum() == 1 and len(rows) > 200  # one tree: the trunk and its branches
    d = np.load(tmp_path / "out" / "distance.npy")
    labels = np.load(tmp_path / "out" / "labels.npy")
    assert d.shape == (256, 256) and np.isfinite(d).all()
    assert set(np.unique(labels)) == {0, 1}
    assert (tmp_path / "out" / "distance.png").stat().st_size > 1000
    assert "wrote" in capsys.readouterr().out
    from PIL import Image

    # the labelled figures: the map (zoomed x4 / x2), its title above, a colour bar or legend below
    for name, side in (("trace.png", 96 * 4), ("distance.png", 256 * 2), ("labels.png", 256 * 2)):
        with Image.open(tmp_path / "out" / name) as im:
            assert im.mode == "RGB" and im.width >= side + 16 and side + 26 + 40 < im.height < side + 140, name


def test_console_script_usage_error_exit_code():
    r = subprocess.run([sys.executable, "-m", "geodesia.cli"], check=False, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "usage" in r.stderr


def test_processing_error_is_one_line(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert cli.main(["demo", "-o", str(blocker / "sub")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("geodesia demo: error:") and err.count("\n") == 1


def test_sample_and_synthetic_data():
    img = data.load_sample("vessels2d")
    assert img.shape == (256, 256) and 0 <= img.min() < img.max() <= 1
    np.testing.assert_array_equal(data.synthetic_vessels_2d((32, 48), seed=1), data.synthetic_vessels_2d((32, 48), seed=1))
    with pytest.raises(ValueError, match="name"):
        data.sample_path("nope")


def test_distance_picture_marks_unreached_black():
    from geodesia.viz import distance_picture

    d = np.add.outer(np.arange(8.0), np.arange(8.0))
    d[0, 0] = np.inf
    rgb = distance_picture(d)
    assert rgb.shape == (8, 8, 3) and (rgb[0, 0] == 0).all()
    with pytest.raises(ValueError, match="distance"):
        distance_picture(np.zeros(4))


def _modules() -> list[str]:
    import pkgutil

    return sorted(m.name for m in pkgutil.walk_packages(geodesia.__path__, "geodesia.") if not m.name.endswith(("_core", "__main__")))


@pytest.mark.parametrize("module", _modules())
def test_docstring_examples_run(module):
    import doctest
    import importlib

    mod = importlib.import_module(module)
    result = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0
    assert geodesia.__version__
