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
    """Every module but ``_core`` and ``__main__``; a package only where its own docstrings
    hold examples (the names it exports are documented in their modules)."""
    import doctest
    import importlib
    import pkgutil

    def has_examples(name: str) -> bool:
        return any(t.examples for t in doctest.DocTestFinder().find(importlib.import_module(name)))

    found = pkgutil.walk_packages(geodesia.__path__, "geodesia.")
    names = [m.name for m in found if not m.name.endswith(("_core", "__main__")) and (not m.ispkg or has_examples(m.name))]
    return sorted(names + ["geodesia"] * has_examples("geodesia"))


def _api_functions() -> dict[str, list[str]]:
    """The public functions (the ``__all__`` of geodesia and of its public packages), keyed by
    the module that defines them."""
    import importlib
    import inspect
    import pkgutil

    packages = ["geodesia"] + [m.name for m in pkgutil.walk_packages(geodesia.__path__, "geodesia.") if m.ispkg]
    out: dict[str, set[str]] = {}
    for name in packages:
        if any(part.startswith("_") for part in name.split(".")):
            continue
        package = importlib.import_module(name)
        for attr in getattr(package, "__all__", ()):
            obj = getattr(package, attr)
            if inspect.isfunction(obj):
                out.setdefault(obj.__module__, set()).add(obj.__qualname__)
    return {k: sorted(v) for k, v in out.items()}


@pytest.mark.parametrize("module", _modules())
def test_docstring_examples_run(module):
    """Each module's examples pass; a module with none fails (an item that runs nothing is not
    a test), and so does a public function without an Examples section that runs."""
    import doctest
    import importlib

    mod = importlib.import_module(module)
    private = any(part.startswith("_") for part in module.split("."))
    found = doctest.DocTestFinder().find(mod)
    if not private:
        assert sum(len(t.examples) for t in found) > 0, f"{module}: no docstring example"
    examples = {t.name.removeprefix(f"{module}."): len(t.examples) for t in found}
    missing = [f for f in _api_functions().get(module, []) if not examples.get(f)]
    assert not missing, f"{module}: public functions without an example: {missing}"
    result = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0
