"""Descriptors of rotated, scaled, mirrored and bent copies of a silhouette stay close; a
different shape is far. The shapes are drawn from skeletons (tests/shapes/cases.py)."""

import numpy as np
import pytest

from geodesia import shapes

from .cases import blob, figure, tripod

VARIANTS = {
    "rotated 37 deg": {"angle": 37},
    "scaled 0.6": {"scale": 0.6},
    "mirrored": {"mirror": True},
    "bent 40 deg at 3 joints": {"bend": 40},
    "all at once": {"bend": 40, "angle": -60, "scale": 0.8, "mirror": True},
}


@pytest.fixture(scope="module")
def distances():
    masks = [figure(), *(figure(**kw) for kw in VARIANTS.values()), tripod(), blob()]
    ds = [shapes.describe(m, 64, area=3000) for m in masks]
    return shapes.descriptor_distances(ds, workers=2)


def test_variants_stay_within_a_tolerance_that_other_shapes_exceed(distances):
    same = distances[0, 1 : 1 + len(VARIANTS)]
    other = distances[0, 1 + len(VARIANTS) :]
    # measured (64 sources, area 3000, DP matching): variants 0.052-0.138, other shapes 0.234 and
    # 0.358 (the inner angles' histograms, noisier on pixel contours, widen the variants' spread:
    # 0.024-0.046 without them, angle_weight=0)
    assert same.max() < 0.20, dict(zip(VARIANTS, same.round(4), strict=True))
    assert other[0] > 0.185 and other[1] > 0.32
    assert other.min() > 1.5 * same.max()  # measured 1.70


def test_with_the_default_settings_variants_come_closer():
    masks = [figure(), *(figure(**kw) for kw in VARIANTS.values()), tripod(), blob()]
    d = shapes.descriptor_distances([shapes.describe(m) for m in masks], workers=2)[0, 1:]
    same, other = d[: len(VARIANTS)], d[len(VARIANTS) :]
    # measured (DP matching): variants 0.035-0.107, other shapes 0.222 and 0.360
    assert same.max() < 0.155, dict(zip(VARIANTS, same.round(4), strict=True))
    assert other[0] > 0.18 and other[1] > 0.31


def test_without_inner_angles_the_variants_stay_closer():
    """angle_weight=0 (the former descriptor): variants 0.024-0.046 (measured), others 0.155 / 0.311."""
    masks = [figure(), *(figure(**kw) for kw in VARIANTS.values()), tripod(), blob()]
    ds = [shapes.describe(m, 64, area=3000, angle_weight=0.0, pixel_weight=0.6) for m in masks]
    d = shapes.descriptor_distances(ds, workers=2)[0, 1:]
    same, other = d[: len(VARIANTS)], d[len(VARIANTS) :]
    assert same.max() < 0.064 and other[0] > 0.12 and other[1] > 0.23 and other.min() > 2.5 * same.max()


def test_each_variant_is_nearer_the_figure_than_any_other_shape(distances):
    n = 1 + len(VARIANTS)
    for i in range(1, n):
        assert distances[i, :n].max() < distances[i, n:].min()


def test_the_distance_matrix_is_symmetric_with_a_zero_diagonal(distances):
    np.testing.assert_allclose(distances, distances.T, atol=1e-12)
    np.testing.assert_array_equal(np.diag(distances), 0.0)
    assert (distances >= 0).all()


def test_statistics_of_a_bent_shape_match_the_straight_one():
    """Geodesic eccentricity and distances to the contour are bending invariant: their
    quantiles (W1) move little when the joints turn, much more for another shape."""
    a, b, c = (shapes.describe(m, 64, area=3000) for m in (figure(), figure(bend=40), tripod()))
    for name in ("eccentricity", "median", "min"):
        near = shapes.wasserstein_1d(a.quantiles[name], b.quantiles[name])
        far = shapes.wasserstein_1d(a.quantiles[name], c.quantiles[name])
        assert near < 0.5 * far, name
