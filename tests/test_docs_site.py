"""The documentation site: the API pages list each public package's ``__all__``, every
gallery script runs and draws labelled figures, and the Sphinx build passes with warnings
as errors (the documented command, ``sphinx-build -W --keep-going -b html docs
docs/_build/html``, run on a copy of ``docs/`` and ``examples/gallery/``)."""

from __future__ import annotations

import importlib
import inspect
import json
import os
import pkgutil
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import geodesia

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
GALLERY = ROOT / "examples" / "gallery"
SCRIPTS = sorted(GALLERY.glob("plot_*.py"))


def _public_modules() -> list[str]:
    """geodesia's public submodules with an ``__all__``, less those whose every name is
    also a top-level name (``geodesia.eikonal``: ``march``), which the ``geodesia`` page lists."""
    top = set(geodesia.__all__)
    names = []
    for info in pkgutil.iter_modules(geodesia.__path__):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"geodesia.{info.name}")
        exported = getattr(module, "__all__", None)
        if exported is not None and not set(exported) <= top:
            names.append(info.name)
    return sorted(names)


def _listed(page: Path) -> set[str]:
    """The names a page documents: autosummary entries (``~geodesia.X`` counts as ``X``) and
    ``autofunction`` / ``autoclass`` targets."""
    names = set()
    text = page.read_text(encoding="utf-8")
    for block in re.findall(r"^\.\. autosummary::\n((?:[ \t]+.*\n|\n)*)", text, flags=re.MULTILINE):
        for line in block.splitlines():
            entry = line.strip()
            if entry and not entry.startswith(":"):
                names.add(entry.lstrip("~").rsplit(".", 1)[-1])
    targets = re.findall(r"^\.\. (?:auto)?(?:function|class|data):: (\S+)", text, flags=re.MULTILINE)
    return names | {target.rsplit(".", 1)[-1] for target in targets}


@pytest.mark.parametrize("module", ["geodesia", *_public_modules()])
def test_api_page_lists_exactly_all(module):
    page = DOCS / "api" / f"{module.rsplit('.', 1)[-1]}.rst"
    assert page.is_file(), f"{module} has no API page: add {page.relative_to(ROOT)} and list it in docs/api/index.rst"
    exported = set(importlib.import_module(module if module == "geodesia" else f"geodesia.{module}").__all__)
    if module == "geodesia":  # the subpackages it exports are linked, each has its own page
        subpackages = {name for name in exported if name.startswith("__") or isinstance(getattr(geodesia, name), type(geodesia))}
        text = page.read_text(encoding="utf-8")
        unlinked = [name for name in sorted(subpackages) if not name.startswith("__") and f":doc:`{name}`" not in text]
        assert not unlinked, f"{page.name} does not link the subpackages {unlinked}"
        exported -= subpackages
    listed = _listed(page)
    assert listed == exported, f"{page.name}: missing {sorted(exported - listed)}, not in __all__ {sorted(listed - exported)}"
    index = (DOCS / "api" / "index.rst").read_text(encoding="utf-8")
    assert re.search(rf"^\s+{page.stem}$", index, flags=re.MULTILINE), f"docs/api/index.rst does not list {page.stem}"


@pytest.mark.parametrize("module", ["geodesia", *_public_modules()])
def test_public_functions_have_an_examples_section(module):
    mod = importlib.import_module(module if module == "geodesia" else f"geodesia.{module}")
    functions = [name for name in mod.__all__ if inspect.isfunction(getattr(mod, name))]
    lacking = [name for name in functions if "Examples\n--------" not in (inspect.getdoc(getattr(mod, name)) or "")]
    assert not lacking, f"geodesia{'' if module == 'geodesia' else '.' + module}: no numpydoc Examples section in {lacking}"


_DRIVER = """
import json, runpy, sys
sys.path.insert(0, sys.argv[2])
import matplotlib.pyplot as plt
from gallery_checks import figure_problems
runpy.run_path(sys.argv[1], run_name="__main__")
report = {num: figure_problems(plt.figure(num)) for num in plt.get_fignums()}
print("FIGURES " + json.dumps(report))
"""


def test_gallery_has_an_example_per_capability():
    assert len(SCRIPTS) >= 6
    assert (GALLERY / "README.rst").is_file()


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.stem)
def test_gallery_example_runs_and_labels_its_figures(script, tmp_path):
    env = {**os.environ, "MPLBACKEND": "Agg"}
    r = subprocess.run(
        [sys.executable, "-c", _DRIVER, str(script), str(DOCS / "_ext")],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=180,
        check=False,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    report = json.loads(r.stdout.rsplit("FIGURES ", 1)[1])
    assert report, f"{script.name} draws no figure"
    bad = {num: problems for num, problems in report.items() if problems}
    assert not bad, f"{script.name}: figures not labelled: {bad}"
    assert script.read_text(encoding="utf-8").startswith('"""\n'), "a gallery script opens with its title docstring"


def test_figure_check_refuses_unlabelled_figures():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sys.path.insert(0, str(DOCS / "_ext"))
    try:
        from gallery_checks import figure_problems
    finally:
        sys.path.remove(str(DOCS / "_ext"))
    fig, ax = plt.subplots()
    shown = ax.imshow([[0.0, 1.0]])
    bar = fig.colorbar(shown, ax=ax, label="distance")
    problems = figure_problems(fig)
    assert any("no title" in p for p in problems) and any("axis label" in p for p in problems)
    assert any("no unit" in p for p in problems)
    ax.set_title("t")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    bar.set_label("distance (mm)")
    assert figure_problems(fig) == []
    plt.close(fig)


def test_sphinx_build_with_warnings_as_errors(tmp_path):
    import myst_parser  # noqa: F401 - the test extra installs the docs toolchain: no skip
    import numpydoc  # noqa: F401
    import sphinx  # noqa: F401
    import sphinx_gallery  # noqa: F401

    ignore = shutil.ignore_patterns("_build", "auto_examples", "generated", "sg_execution_times.rst", "__pycache__")
    shutil.copytree(DOCS, tmp_path / "docs", ignore=ignore)
    shutil.copytree(GALLERY, tmp_path / "examples" / "gallery", ignore=ignore)
    env = {**os.environ, "MPLBACKEND": "Agg"}
    r = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html", "docs", "docs/_build/html"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert r.returncode == 0, (r.stdout[-2000:], r.stderr[-4000:])
    html = tmp_path / "docs" / "_build" / "html"
    for page in ["index", "solvers", "benchmarks", "cli", "napari", "architecture", "development", "api/index"]:
        assert (html / f"{page}.html").is_file(), page
    for script in SCRIPTS:
        assert (html / "auto_examples" / f"{script.stem}.html").is_file(), script.name
        assert list((html / "_images").glob(f"sphx_glr_{script.stem}_*.png")), f"{script.name} drew no image"
    march = (html / "api" / "generated" / "geodesia.march.html").read_text(encoding="utf-8")
    assert "Parameters" in march and "Examples" in march
