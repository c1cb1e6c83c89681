"""The docstring examples of the mesh modules run (as tests/test_cli.py does for the others)."""

from __future__ import annotations

import doctest
import importlib

import pytest


@pytest.mark.parametrize("module", ["geodesia.mesh.trimesh", "geodesia.mesh.march", "geodesia.mesh.trace", "geodesia.sampling.fps"])
def test_docstring_examples_run(module):
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0 and result.attempted > 0
