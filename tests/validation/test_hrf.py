"""Minimal paths on the HRF fundus photographs against their manual vessel masks
(protocol and full figures: benchmarks/validate_hrf.py). Skips without ../shared."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
HRF = ROOT.parent / "shared" / "datasets" / "hrf_subset"
pytestmark = pytest.mark.skipif(not HRF.is_dir(), reason="needs ../shared/datasets/hrf_subset")


@pytest.fixture(scope="module")
def protocol():
    pytest.importorskip("skimage")
    spec = importlib.util.spec_from_file_location("validate_hrf", ROOT / "benchmarks" / "validate_hrf.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize(
    ("name", "inside_min", "near_min"),
    [("01_h", 0.90, 0.97), ("01_dr", 0.55, 0.75)],  # measured on 40 pairs (the library defaults): 93.5/99.8 %, 63.4/82.6 %
)
def test_traces_stay_on_the_manual_vessels(protocol, name, inside_min, near_min):
    res = protocol.evaluate_image(name, n_pairs=20, seed=0)
    inside, near, _, smooth = res.T
    assert inside.mean() >= inside_min
    assert near.mean() >= near_min
    assert abs(smooth.mean() - 1) < 0.05  # measured 0.990 / 0.993
    assert np.mean(np.abs(smooth - 1) <= 0.1) >= 0.9  # 38/40 and 37/40 pairs
