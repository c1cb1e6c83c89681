"""Masks, contours and geodesic distances inside shapes against exact values."""

import numpy as np
import pytest

from geodesia import shapes


def square(n=40, lo=5, hi=35):
    m = np.zeros((n, n), bool)
    m[lo:hi, lo:hi] = True
    return m


def test_contour_of_a_square_is_its_ring_of_pixels_in_order():
    m = square()
    c = shapes.trace_boundary(m)
    assert len(c) == 4 * 29
    assert len({tuple(p) for p in c}) == len(c)
    steps = np.abs(np.diff(np.vstack([c, c[:1]]), axis=0)).max(axis=1)
    assert (steps == 1).all()  # 8-neighbours, closed
    assert c.tolist()[:3] == [[5, 5], [5, 6], [5, 7]]  # clockwise on screen from the top-left


def test_contour_ignores_holes_and_takes_the_largest_piece():
    m = square(60, 5, 45)
    m[20:30, 20:30] = False  # a hole
    m[50:55, 50:55] = True  # a smaller piece
    c = shapes.trace_boundary(m)
    assert c.min() == 5 and c.max() == 44 and len(c) == 4 * 39


def test_boundary_samples_are_at_equal_arc_length():
    pts, s = shapes.boundary_samples(square(), 8)
    assert len(pts) == 8
    np.testing.assert_allclose(np.diff(s), 1 / 8, atol=0.01)


def test_normalize_mask_reaches_the_area_and_keeps_the_aspect():
    m = np.zeros((400, 300), bool)
    m[50:350, 100:200] = True  # 300 x 100
    s = shapes.normalize_mask(m, area=3000)
    assert abs(int(s.mask.sum()) - 3000) <= 60
    rows, cols = np.flatnonzero(s.mask.any(1)), np.flatnonzero(s.mask.any(0))
    assert abs((rows[-1] - rows[0] + 1) / (cols[-1] - cols[0] + 1) - 3.0) < 0.1
    assert repr(s).startswith("NormalizedShape(shape=")


def test_inner_distances_in_a_convex_shape_are_euclidean():
    g = shapes.shape_geodesics(square(), 24, area=None)
    p = g.sources.astype(float)
    euclid = np.linalg.norm(p[:, None] - p[None], axis=-1) / g.scale
    assert g.scale == 30.0
    np.testing.assert_allclose(g.inner, euclid, rtol=0, atol=1e-7)  # source factoring: exact for constant cost (measured 7.3e-8)


def test_inner_distance_goes_around_the_corner_of_an_l_shape():
    m = np.zeros((60, 60), bool)
    m[5:55, 5:15] = True
    m[45:55, 5:55] = True  # an L: vertical bar and bottom bar
    g = shapes.shape_geodesics(m, 64, area=None)
    top = int(np.argmin(np.hypot(*(g.sources - [5, 5]).T)))  # the top of the vertical bar
    right = int(np.argmin(np.hypot(*(g.sources - [50, 54]).T)))  # the end of the bottom bar
    a, b = g.sources[top].astype(float), g.sources[right].astype(float)
    corner = np.array([44.0, 14.0])  # the reflex corner's last inside pixel
    exact = (np.linalg.norm(a - corner) + np.linalg.norm(b - corner)) / g.scale
    assert g.inner[top, right] == pytest.approx(exact, rel=0.03)
    assert g.inner[top, right] > 1.2 * np.linalg.norm(a - b) / g.scale


def test_point_statistics_order_and_eccentricity_of_a_disk():
    disk = np.hypot(*np.mgrid[-40:41, -40:41]) <= 35
    g = shapes.shape_geodesics(disk, 128, area=None)
    s = shapes.point_statistics(g)
    assert (s["min"] <= s["q10"]).all() and (s["q10"] <= s["median"]).all() and (s["median"] <= s["eccentricity"]).all()
    centre = int(np.argmin(np.hypot(*(g.pixels - 40).T)))
    r = 35 / g.scale
    assert s["eccentricity"][centre] == pytest.approx(r, rel=0.03)  # the centre sees the rim at the radius
    assert s["eccentricity"].max() == pytest.approx(2 * r, rel=0.03)  # a rim point: the diameter


def test_errors_name_the_argument():
    with pytest.raises(ValueError, match="mask: the mask is empty"):
        shapes.shape_geodesics(np.zeros((5, 5), bool))
    with pytest.raises(TypeError, match="mask: expected a boolean array"):
        shapes.as_shape_mask(np.full((4, 4), 0.5))
    with pytest.raises(ValueError, match="n_sources"):
        shapes.shape_geodesics(square(), 1)
    with pytest.raises(ValueError, match="cost: values inside the mask"):
        shapes.shape_geodesics(square(), 8, area=None, cost=np.zeros((40, 40)))
    with pytest.raises(ValueError, match="quantiles"):
        shapes.point_statistics(shapes.shape_geodesics(square(), 8, area=None), quantiles=[1.5])
