"""Farthest-point sampling of a 2-D Riemannian metric in the core (geodesia.grid.riemann_fps):
the same samples, map and labels as one march per sample, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia
from geodesia import _core
from geodesia.grid.riemann_fps import riemann_fps
from geodesia.grid.riemannian import RiemannianMetric
from geodesia.meshing import image_metric, image_samples


def _field(shape: tuple[int, int], seed: int, anisotropic: bool = True) -> RiemannianMetric:
    if not anisotropic:
        return RiemannianMetric(np.broadcast_to(np.diag([1.0, 2.0]), (*shape, 2, 2)))
    rng = np.random.default_rng(seed)
    a, c = rng.uniform(0.2, 4.0, shape), rng.uniform(0.2, 4.0, shape)
    b = rng.uniform(-0.9, 0.9, shape) * np.sqrt(a * c)
    return RiemannianMetric(np.stack([np.stack([a, b], -1), np.stack([b, c], -1)], -2))


def _loop(m: RiemannianMetric, first: np.ndarray, n: int, **kw: object) -> tuple:
    """The reference: one march per sample to the current largest distance."""
    f = geodesia.march(m, first.astype(float), labels=True, **kw)
    distance, labels = np.array(f.distance), np.array(f.labels, dtype=np.int32)
    points, radii = list(first), [np.nan] * (len(first) - 1)
    for k in range(len(first), n + 1):
        idx = int(np.argmax(np.where(np.isfinite(distance), distance, -1.0)))
        radii.append(float(distance.flat[idx]))
        if k == n:
            break
        p = np.array(np.unravel_index(idx, m.shape))
        g = geodesia.march(m, p[None].astype(float), max_distance=radii[-1], **kw)
        closer = g.distance < distance
        distance[closer], labels[closer] = g.distance[closer], k
        points.append(p)
    return np.asarray(points), distance, labels, np.asarray(radii)


@pytest.mark.parametrize("anisotropic", [False, True])
@pytest.mark.parametrize("kw", [{}, {"order": 1}, {"factoring": False}])
def test_core_loop_equals_one_march_per_sample(anisotropic, kw):
    m = _field((23, 31), 3, anisotropic)
    first = np.array([[0, 0], [22, 30]])
    ref = _loop(m, first, 40, **kw)
    f = geodesia.march(m, first.astype(float), labels=True, **kw)
    got = riemann_fps(m, f.distance, f.labels, first, 40, order=kw.get("order", 2), factoring=kw.get("factoring", True))
    for a, b in zip(got, ref, strict=True):
        np.testing.assert_array_equal(a, b)


def test_walls_and_the_sampling_api_match_the_loop():
    m = _field((25, 27), 5)
    mask = np.ones((25, 27), dtype=bool)
    mask[3:22, 13] = False
    s = geodesia.farthest_point_sampling(m, 30, start=(12, 3), mask=mask)
    first = np.array([[12, 3]])
    points, distance, _, radii = _loop(m, first, 30, mask=mask)
    np.testing.assert_array_equal(s.points, points)
    np.testing.assert_array_equal(s.distance, distance)
    np.testing.assert_array_equal(s.radii, radii[~np.isnan(radii)])
    assert mask[tuple(s.points.T)].all()  # no sample in a wall


def test_image_samples_match_the_loop_and_prefixes_are_samplings():
    img = geodesia.meshing.cartoon_image(40, seed=2)
    m = RiemannianMetric(image_metric(img, 60), max_anisotropy=1e3)
    s = image_samples(m, 60)
    corners = np.array([[0, 0], [0, 39], [39, 0], [39, 39]])
    points, distance, labels, radii = _loop(m, corners, 60)
    np.testing.assert_array_equal(s.points, points)
    np.testing.assert_array_equal(s.distance, distance)
    np.testing.assert_array_equal(s.labels, labels)
    np.testing.assert_array_equal(s.radii[3:], radii[3:])
    short = image_samples(m, 25)
    np.testing.assert_array_equal(short.points, s.points[:25])
    np.testing.assert_array_equal(short.radii, s.radii[:25])
    assert np.all(np.diff(s.radii[3:]) <= 0)


def test_unreachable_points_stop_the_sampling():
    m = _field((12, 14), 1)
    mask = np.ones((12, 14), dtype=bool)
    mask[:, 6] = False  # two halves: 6 x 12 points reachable from the start
    with pytest.raises(ValueError, match="only 72 grid points are reachable"):
        geodesia.farthest_point_sampling(m, 80, start=(0, 0), mask=mask)


def test_bad_inputs_are_refused():
    m = _field((10, 12), 2)
    f = geodesia.march(m, [[0.0, 0.0]], labels=True)
    d, lab, p = f.distance, f.labels, [[0, 0]]
    with pytest.raises(ValueError, match="distance: expected the grid shape"):
        riemann_fps(m, d[:-1], lab, p, 5)
    with pytest.raises(ValueError, match="NaN or negative"):
        riemann_fps(m, np.where(d > 3, np.nan, d), lab, p, 5)
    with pytest.raises(ValueError, match="NaN or negative"):
        riemann_fps(m, -d, lab, p, 5)
    with pytest.raises(ValueError, match="labels: expected the grid shape"):
        riemann_fps(m, d, lab.T, p, 5)
    with pytest.raises(ValueError, match="points: expected integer grid indices"):
        riemann_fps(m, d, lab, [[0.5, 0.0]], 5)
    with pytest.raises(ValueError, match="points: grid indices outside"):
        riemann_fps(m, d, lab, [[0, 12]], 5)
    with pytest.raises(ValueError, match="n:"):
        riemann_fps(m, d, lab, [[0, 0], [9, 9]], 1)
    with pytest.raises(ValueError, match="n:"):
        riemann_fps(m, d, lab, p, 10 * 12 + 1)
    with pytest.raises(TypeError, match="2-D RiemannianMetric"):
        riemann_fps(RiemannianMetric(np.broadcast_to(np.eye(3), (4, 4, 4, 3, 3))), d, lab, p, 5)


def _core_args(m: RiemannianMetric, n: int = 5) -> dict:
    f = geodesia.march(m, [[0.0, 0.0]], labels=True)
    return {"stencils": m.stencil_set, "tensors": m.tensors, "mask": None, "distance": np.array(f.distance),
            "labels": np.array(f.labels), "points": np.zeros((n, 2), dtype=np.int64), "radii": np.zeros(n), "first": 1,
            "order": 2, "factoring": True, "stop_unreachable": False}  # fmt: skip


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"first": 0}, "first must be in"),
        ({"first": 6}, "first must be in"),
        ({"order": 3}, "order must be 1 or 2"),
        ({"radii": np.zeros(4)}, "radii must have one value per point"),
        ({"points": np.zeros((5, 3), dtype=np.int64)}, "points must have shape"),
        ({"distance": np.full((10, 12), -1.0)}, "distance must be >= 0"),
        ({"distance": np.full((10, 12), np.nan)}, "distance must be >= 0"),
        ({"labels": np.zeros((10, 11), dtype=np.int32)}, "labels must have the grid shape"),
        ({"mask": np.ones((10, 12), dtype=np.uint8)}, "mask"),
    ],
)
def test_the_core_checks_its_arguments(change, message):
    m = _field((10, 12), 2)
    args = _core_args(m) | change
    with pytest.raises(ValueError, match=message):
        _core.fps_riemann(**args)


def test_a_cancelled_sampling_stops():
    m = _field((30, 30), 4)
    handle = _core.Progress()
    handle.cancel()
    with pytest.raises(_core.Cancelled):
        _core.fps_riemann(**_core_args(m, 50), progress=handle)


def test_pruned_marches_give_a_close_sampling():
    img = geodesia.meshing.cartoon_image(64, seed=1)
    m = RiemannianMetric(image_metric(img, 150), max_anisotropy=1e3)
    corners = np.array([[0, 0], [0, 63], [63, 0], [63, 63]])
    f = geodesia.march(m, corners.astype(float), labels=True)
    exact = riemann_fps(m, f.distance, f.labels, corners, 150)
    points, distance, labels, radii = riemann_fps(m, f.distance, f.labels, corners, 150, prune=True)
    np.testing.assert_array_equal(points[:20], exact[0][:20])  # the first ones agree (measured: 41)
    assert len({tuple(p) for p in points.tolist()}) == 150
    assert np.all(np.diff(radii[3:]) <= 0) and radii[-1] == distance.max()
    assert abs(radii[-1] / exact[3][-1] - 1) < 0.05  # the covering radius (measured: the same here, +0.2 % at 512^2)
    assert labels.min() == 0 and labels.max() == 149
    again = riemann_fps(m, f.distance, f.labels, corners, 90, prune=True)
    np.testing.assert_array_equal(again[0], points[:90])  # prefixes still are samplings
