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


def test_cta_volume_vesselness_and_march():
    path = DATASETS / "peyre_volumes_3d" / "vessels.bin"
    if not path.exists():
        pytest.skip("shared datasets absent")
    import geodesia
    from geodesia.metrics import vesselness

    raw = path.read_bytes()
    n = np.frombuffer(raw[:6], "<u2")
    vol = np.frombuffer(raw[6:], np.uint8).reshape(tuple(int(k) for k in n), order="F").astype(np.float32)
    crop = vol[32:96, 32:96, 32:96]
    calls = []
    m = vesselness(crop, [1.0, 2.0, 3.0], bright=True, spacing=(1.0, 1.0, 1.0), progress=calls.append)
    assert calls[-1] == 1.0 and len(calls) == 3
    assert m.shape == crop.shape and np.isfinite(m.cost).all() and m.radius.max() > 0
    # the strongest responses sit on voxels brighter than their surroundings (no ground
    # truth comes with this volume)
    from scipy import ndimage as ndi

    v = 1 / m.cost - 1e-2
    top = v > np.quantile(v, 0.999)
    contrast = crop - ndi.gaussian_filter(crop, 4.0)
    assert (contrast[top] > 0).mean() > 0.9
    seed = np.unravel_index(int(np.argmax(v)), v.shape)
    d = geodesia.march(m, [seed], max_distance=50.0).distance
    assert np.isfinite(d).sum() > 100
