"""Metric builders on real data from ../shared/datasets (skipped when it is absent)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import rankdata

from geodesia.metrics import background_removal_cost, vesselness_filter

from .synth import DATASETS

HRF = DATASETS / "hrf_subset"


def auc(score: np.ndarray, truth: np.ndarray) -> float:
    """Area under the ROC curve (Mann-Whitney U), ties counted half."""
    r = rankdata(score)
    n1 = int(truth.sum())
    n0 = truth.size - n1
    return float((r[truth].sum() - n1 * (n1 + 1) / 2) / (n1 * n0))


@pytest.fixture(scope="module")
def fundus():
    if not HRF.exists():
        pytest.skip("shared datasets absent")
    from PIL import Image

    def load(p, mode):
        im = Image.open(p)
        if mode:
            im = im.convert(mode)
        return im.resize((im.width // 4, im.height // 4), Image.Resampling.BOX)

    green = np.asarray(load(HRF / "images" / "01_h.jpg", "RGB"), dtype=np.float64)[..., 1]
    vessels = np.asarray(load(HRF / "manual1" / "01_h.tif", "L")) > 127
    fov = np.asarray(load(HRF / "mask" / "01_h_mask.tif", "L")) > 127
    return green, vessels, fov


def test_fundus_vesselness_ranks_the_manual_vessels(fundus):
    green, vessels, fov = fundus
    v = vesselness_filter(green, [1.0, 1.5, 2.25, 3.4], bright=False)
    a = auc(v.response[fov], vessels[fov])
    assert a > 0.92, a  # measured 0.947 (01_h at 1/4 resolution)
    # at 1/4 resolution the vessels are 1 to 6 pixels wide
    assert 1.0 < np.median(v.radius[vessels & fov]) < 4.0


def test_fundus_background_removal_ranks_the_manual_vessels(fundus):
    green, vessels, fov = fundus
    m = background_removal_cost(green, 4.0, bright=False)
    a = auc(-m.cost[fov], vessels[fov])
    assert a > 0.88, a  # measured 0.908
