"""Sphinx configuration of the geodesia documentation.

Build (warnings are errors; the gallery examples run):

    sphinx-build -W --keep-going -b html docs docs/_build/html

The API pages (``api/*.rst``) list each public package's ``__all__``
(``tests/test_docs_site.py`` checks that they agree); autosummary writes one page per name
into ``api/generated/``, sphinx-gallery runs ``examples/gallery/plot_*.py`` into
``auto_examples/``, and the command-line help is written to ``generated/cli_help.txt``.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import geodesia

project = "geodesia"
author = "geodesia developers"
copyright = "geodesia developers, BSD-3-Clause"
version = release = geodesia.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "myst_parser",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
templates_path = ["_templates"]
exclude_patterns = ["_build", "_ext", "_templates", "auto_examples/*.ipynb", "auto_examples/*.py"]
html_theme = "alabaster"
html_title = f"geodesia {release}"
html_theme_options = {"description": "Geodesic image, volume and surface segmentation", "page_width": "1100px"}

autosummary_generate = True
autosummary_imported_members = True
autodoc_typehints = "none"  # the numpydoc sections carry the types
autodoc_member_order = "bysource"
numpydoc_show_class_members = False  # the class template lists the members
numpydoc_class_members_toctree = False
numpydoc_validation_checks = {"GL08", "PR02"}  # a docstring for every documented object, no parameter it lacks (-W: errors)

myst_heading_anchors = 3

sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples" / "gallery"),
    "gallery_dirs": str(HERE / "auto_examples"),
    "filename_pattern": r"/plot_",
    "within_subsection_order": "FileNameSortKey",
    "image_scrapers": ("gallery_checks.labelled_matplotlib_scraper",),
    "download_all_examples": False,
    "remove_config_comments": True,
    "write_computation_times": False,
    "show_memory": False,
    "backreferences_dir": None,
}


def _write_cli_help(app: object) -> None:
    """``geodesia --help`` and each command's ``--help``, as the shell prints them."""
    os.environ["COLUMNS"] = "100"  # argparse wraps to the terminal's width: fix it
    commands = ["", "demo", "metric", "distance", "trace", "segment", "batch", "flatten", "canonical"]
    parts = []
    for command in commands:
        buffer = io.StringIO()
        with contextlib.redirect_stdout(buffer), contextlib.suppress(SystemExit):
            geodesia.cli.main([command, "--help"] if command else ["--help"])
        parts.append(f"$ geodesia {command + ' ' if command else ''}--help\n{buffer.getvalue()}")
    out = HERE / "generated" / "cli_help.txt"
    out.parent.mkdir(exist_ok=True)
    text = "\n".join(parts)
    if not out.is_file() or out.read_text(encoding="utf-8") != text:
        out.write_text(text, encoding="utf-8")


def setup(app: object) -> None:
    app.connect("builder-inited", _write_cli_help)
