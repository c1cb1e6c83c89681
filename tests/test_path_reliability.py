"""Paths and walls on rough fields (issue 15): a path reaches its seed or the call raises,
and a wall holds whatever the reach of the Riemannian stencils."""

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy import ndimage

import geodesia
from geodesia import IsotropicMetric, RiemannianMetric, minimal_path
from geodesia.grid.trace import trace_leg

# the longest step of a path: the final segment to a seed (backtrack.hpp's kEndRadius)
FINAL_APPROACH = 2.0


def rough_tensors(rng, shape, kind):
    d = len(shape)
    if kind == "gram":  # A A^T + 0.3 I: rough, anisotropy up to ~100
        a = rng.standard_normal(shape + (d, d))
        return a @ a.swapaxes(-1, -2) + 0.3 * np.eye(d)
    if kind == "needles":  # random directions, anisotropy 1 to 200: long Selling offsets
        v = rng.standard_normal(shape + (d,))
        v /= np.linalg.norm(v, axis=-1, keepdims=True)
        ratio = np.exp(rng.uniform(0, np.log(200), shape))[..., None, None]
        return np.eye(d) + (ratio - 1) * v[..., :, None] * v[..., None, :]
    return np.broadcast_to(np.array([[10.0, 3.0], [3.0, 1.0]]), shape + (2, 2)).copy()


def _metric(rng, shape, riemannian, kind, roughness):
    if riemannian:
        return RiemannianMetric(rough_tensors(rng, shape, kind), max_anisotropy=1e5)
    return IsotropicMetric(np.exp(roughness * rng.standard_normal(shape)))


def _check_path(front, p, seed):
    pts = p.points
    assert np.allclose(pts[-1], seed, atol=1e-12), (pts[0], pts[-1])
    assert np.isfinite(p.geodesic_length) and p.geodesic_length >= 0
    steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert steps.size == 0 or steps.max() <= FINAL_APPROACH + 1e-9, steps.max()
    u0 = float(front.distance_at([pts[0]])[0])
    assert p.geodesic_length == pytest.approx(u0 - float(front.seed_values[0]), rel=1e-12, abs=1e-12)


def test_rough_tensor_field_path_reaches_its_seed():
    """The issue's reproducer: the start was a local minimum of the 3^D neighbourhood (the
    scheme's value comes from a longer Selling offset); the path had one point, length 0."""
    rng = np.random.default_rng(24)
    a = rng.normal(size=(6, 6, 2, 2))
    f = geodesia.march(RiemannianMetric(a @ a.swapaxes(-1, -2) + 0.3 * np.eye(2)), [[3, 3]])
    p = f.geodesic([0, 5])
    _check_path(f, p, [3, 3])
    assert p.geodesic_length == pytest.approx(f.distance[0, 5]) and len(p) >= 3


def test_walled_isotropic_path_reaches_its_seed():
    """A descent ending in a cell with three wall corners stopped there (a geodesic length of
    -inf): it now steps to the cell's open corner and goes on."""
    rng = np.random.default_rng(3)
    c = np.exp(2 * rng.normal(size=(20, 20)))
    c[rng.random((20, 20)) < 0.25] = np.inf
    c[10, 10] = 1
    f = geodesia.march(c, [[10, 10]])
    p = f.geodesic([17.76001566, 9.70807607])
    _check_path(f, p, [10, 10])
    # 40.3179748 before the factored update's bound (1.5 W h above a neighbour) of the
    # wild-cost fix: this rough cost (e^(2 N(0,1))) moves by 7e-5 relative there
    assert p.geodesic_length == pytest.approx(40.3152344, rel=1e-6)


def test_minimal_path_ends_are_the_points_without_a_jump():
    rng = np.random.default_rng(7)
    m = RiemannianMetric(rough_tensors(rng, (20, 20), "gram"))
    a, b = [0.0, 19.0], [12.0, 3.0]
    p = minimal_path(m, [a, b])
    assert p.points[0].tolist() == a and p.points[-1].tolist() == b
    assert np.linalg.norm(np.diff(p.points, axis=0), axis=1).max() <= FINAL_APPROACH + 1e-9


def test_a_descent_without_a_seed_raises():
    f = geodesia.march(np.ones((15, 15)), [[12, 12]])
    bad = f.distance.copy()
    bad[0:3, 0:3] = 0.5  # a pit far from the seed

    with pytest.raises(ValueError, match="local minimum"):
        replace(f, distance=bad).geodesic([1.2, 1.3])


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**31 - 1),
    riemannian=st.booleans(),
    kind=st.sampled_from(["gram", "needles", "constant"]),
    roughness=st.floats(0.0, 3.0),
    walls=st.floats(0.0, 0.35),
    order=st.sampled_from([1, 2]),
)
def test_paths_reach_their_seed_on_rough_fields_with_walls(seed, riemannian, kind, roughness, walls, order):
    """Random rough isotropic and tensor fields, random walls (a mask): every path from a
    reached point ends exactly at the seed, with a finite length equal to the distance at its
    start, and no step longer than the final approach."""
    rng = np.random.default_rng(seed)
    shape = (14, 16)
    m = _metric(rng, shape, riemannian, kind, roughness)
    mask = rng.random(shape) >= walls
    s = np.array([7, 8])
    mask[tuple(s)] = True
    f = geodesia.march(m, [s], order=order, mask=mask)
    reached = np.argwhere(f.state == geodesia.State.ACCEPTED)
    starts = np.vstack([reached[rng.choice(len(reached), min(6, len(reached)), replace=False)],
                        rng.uniform(0, np.array(shape) - 1, size=(6, 2))])  # fmt: skip
    for q in starts:
        if not np.isfinite(f.distance_at([q])[0]):
            continue
        _check_path(f, f.geodesic(q), s)


def closed_wall(rng, shape, thickness):
    """A random blob and the points within `thickness` (inf-norm) of it outside it: a wall
    that face-separates the blob from the rest."""
    field = ndimage.gaussian_filter(rng.standard_normal(shape), 2.0)
    lab, n = ndimage.label(field > 0.0)
    sizes = ndimage.sum(np.ones(shape), lab, range(1, n + 1))
    blob = lab == 1 + int(np.argmax(sizes))
    grown = ndimage.binary_dilation(blob, np.ones((3,) * len(shape), bool), iterations=thickness)
    return blob, grown & ~blob


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**31 - 1),
    kind=st.sampled_from(["gram", "needles", "constant"]),
    thickness=st.sampled_from([1, 2]),
    order=st.sampled_from([1, 2]),
    method=st.sampled_from(["fast_marching", "iterative"]),
)
def test_nothing_is_reached_behind_aclosed_wall(seed, kind, thickness, order, method):
    """Tensor metrics with long stencil offsets: a march reaches only the points
    face-connected to its seed outside the walls, and a path between separated points is an
    error, not a path through the wall."""
    rng = np.random.default_rng(seed)
    shape = (24, 24)
    m = RiemannianMetric(rough_tensors(rng, shape, kind), max_anisotropy=1e5)
    blob, wall = closed_wall(rng, shape, thickness)
    inside, outside = np.argwhere(blob), np.argwhere(~blob & ~wall)
    if not len(inside) or not len(outside):
        return
    a, b = inside[rng.integers(len(inside))], outside[rng.integers(len(outside))]
    for s in (a, b):
        o = 1 if method == "iterative" else order  # the tensor iterative scheme is order 1 only
        f = geodesia.march(m, [s], order=o, mask=~wall, method=method, max_sweeps=300)
        comp, _ = ndimage.label(~wall)
        behind = comp != comp[tuple(s)]
        assert not np.any(np.isfinite(f.distance[behind]))
        assert not np.any(f.state[behind] == geodesia.State.ACCEPTED)
    with pytest.raises(ValueError, match="cannot be reached"):
        minimal_path(m, [a, b], mask=~wall)


@pytest.mark.parametrize("width", [1, 2])
def test_a_straight_wall_holds_for_a_strongly_anisotropic_tensor(width):
    """H = [[10, 3], [3, 1]]: Selling offsets of length up to ~3.6 jumped a one- or
    two-cell wall (every point behind it was reached)."""
    m = RiemannianMetric(np.broadcast_to(np.array([[10.0, 3.0], [3.0, 1.0]]), (30, 30, 2, 2)).copy())
    mask = np.ones((30, 30), bool)
    mask[:, 15 : 15 + width] = False
    f = geodesia.march(m, [[15, 5]], mask=mask)
    assert not np.any(np.isfinite(f.distance[:, 15:]))
    assert np.all(np.isfinite(f.distance[:, :15]))
    with pytest.raises(ValueError, match="cannot be reached"):
        minimal_path(m, [[15, 5], [15, 25]], mask=mask)


def test_walls_hold_in_3d():
    rng = np.random.default_rng(5)
    m = RiemannianMetric(rough_tensors(rng, (12, 12, 12), "needles"), max_anisotropy=1e5)
    mask = np.ones((12, 12, 12), bool)
    mask[:, 6, :] = False
    f = geodesia.march(m, [[6, 2, 6]], mask=mask)
    assert not np.any(np.isfinite(f.distance[:, 7:, :]))
    assert np.all(np.isfinite(f.distance[:, :6, :]))


def test_minimal_path_rejects_a_mask_of_another_shape():
    with pytest.raises(ValueError, match="mask: shape"):
        minimal_path(np.ones((10, 10)), [[1, 1], [8, 8]], mask=np.ones((12, 12), bool))
    with pytest.raises(ValueError, match="mask: shape"):
        trace_leg(np.ones((10, 10)), [1, 1], [8, 8], mask=np.ones((10, 9), bool))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**31 - 1),
    kind=st.sampled_from(["gram", "needles", "constant"]),
    order=st.sampled_from([1, 2]),
    walls=st.floats(0.0, 0.3),
)
def test_riemannian_iterative_equals_fast_marching(seed, kind, order, walls):
    """The iterative scheme (unfactored: factoring=True is refused with it) solves fast
    marching's system: equal to 1e-9, with the same reached set, at order 1 on any field.
    Order 2 is refused: on rough tensor fields its sweeps settled on another fixed point
    (a largest relative difference per field of 1e-3 to 3e-3 in the median, up to 0.1)."""
    rng = np.random.default_rng(seed)
    shape = (11, 13)
    m = RiemannianMetric(rough_tensors(rng, shape, kind), max_anisotropy=1e5)
    mask = rng.random(shape) >= walls
    mask[5, 6] = True
    if order == 2:
        with pytest.raises(ValueError, match="^order: the iterative scheme with a RiemannianMetric solves order 1"):
            geodesia.march(m, [[5, 6]], order=order, mask=mask, method="iterative")
        with pytest.raises(ValueError, match="^order:"):  # the default order is 2
            geodesia.march(m, [[5, 6]], mask=mask, method="iterative")
        return
    it = geodesia.march(m, [[5, 6]], order=order, mask=mask, method="iterative", max_sweeps=400)
    fm = geodesia.march(m, [[5, 6]], order=order, mask=mask, factoring=False)
    assert it.stop == "complete"
    np.testing.assert_array_equal(it.state, fm.state)
    fin = np.isfinite(fm.distance)
    np.testing.assert_allclose(it.distance[fin], fm.distance[fin], rtol=1e-9, atol=1e-9)
    with pytest.raises(ValueError, match="factoring"):
        geodesia.march(m, [[5, 6]], order=order, mask=mask, method="iterative", factoring=True)
