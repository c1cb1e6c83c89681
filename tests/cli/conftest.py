"""Shared inputs of the CLI tests: small synthetic vessel volumes on disk."""

import subprocess
import sys

import numpy as np
import pytest

from geodesia.data import synthetic_vessel_tree
from geodesia.io import Image, write_image

SPACING = (1.5, 1.0, 0.8)
ORIGIN = (-20.0, 5.0, 12.5)
TH = 0.25
DIRECTION = np.array([[np.cos(TH), -np.sin(TH), 0], [np.sin(TH), np.cos(TH), 0], [0, 0, 1]])


def run_cli(*args, cwd=None):
    """Run the real ``geodesia`` executable; (returncode, stdout, stderr)."""
    r = subprocess.run([sys.executable, "-m", "geodesia.cli", "-q", *map(str, args)], capture_output=True, text=True, cwd=cwd, check=False, timeout=600)
    return r.returncode, r.stdout, r.stderr


@pytest.fixture(scope="session")
def tree():
    return synthetic_vessel_tree((32, 48, 48), SPACING, n_branches=2, radius=(1.8, 3.0), seed=5)


@pytest.fixture(scope="session")
def volume_image(tree):
    return Image((tree.image * 1000).astype(np.int16), SPACING, ORIGIN, DIRECTION)


@pytest.fixture(scope="session")
def nifti(tmp_path_factory, volume_image):
    f = tmp_path_factory.mktemp("vol") / "vessels.nii.gz"
    write_image(f, volume_image)
    return f
