"""Fast marching's Voronoi labels agree with the distances (several seeds on a grid;
isotropic and Riemannian solvers).

Every labelled point's label is the seed whose own (single-seed) march reaches it first,
except where two seeds' distances tie within the discretisation error of the multi-seed
march near a boundary; and each seed's cell is connected where the cost is smooth. An
update that mixed two seeds' neighbours across their boundary put the labels up to 4.7
off (in distance) inside the wrong cell.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

import geodesia as geo

# Measured on CASES (max over factoring and order): a label differs from the nearest
# single-seed march only where the two nearest single-seed distances are within 0.52
# W_max h; the multi-seed distance is within 0.57 W_max h of the smallest single-seed one
# (above it: each seed's update uses its own cell's neighbours only). The tolerances are
# 1.5 x those.
TIE = 0.78
GAP = 0.85


def smooth_case(k: int, n: int = 48) -> tuple[np.ndarray, list[tuple[float, float]]]:
    """A smooth random cost on an n x n grid and 2-4 random seeds at least 4 cells apart."""
    rng = np.random.default_rng(k)
    y, x = np.indices((n, n)).astype(float)
    a, b = rng.uniform(5, 15, 2)
    p, q = rng.uniform(0, 6, 2)
    cost = 1 + rng.uniform(0.2, 0.6) * np.sin(x / a + p) * np.cos(y / b + q)
    seeds: list[np.ndarray] = []
    while len(seeds) < rng.integers(2, 5):
        s = rng.uniform(2, n - 3, 2)
        if all(np.linalg.norm(s - t) >= 4 for t in seeds):
            seeds.append(s)
    return cost, [(float(s[0]), float(s[1])) for s in seeds]


def single_seed_distances(cost: np.ndarray, seeds: list, **kw: object) -> np.ndarray:
    return np.stack([geo.march(cost, [s], **kw).distance for s in seeds])


CASES = range(8)


@pytest.mark.parametrize("factoring", [False, True])
@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("k", CASES)
def test_labels_are_the_nearest_seed_up_to_ties(k: int, order: int, factoring: bool) -> None:
    cost, seeds = smooth_case(k)
    kw = {"factoring": factoring, "order": order}
    front = geo.march(cost, seeds, labels=True, **kw)
    single = single_seed_distances(cost, seeds, **kw)
    wmax_h = cost.max() * 1.0
    ranked = np.sort(single, axis=0)
    gap = ranked[1] - ranked[0]
    wrong = single.argmin(axis=0) != front.labels
    assert (gap[wrong] <= TIE * wmax_h).all(), gap[wrong].max()
    assert np.abs(front.distance - ranked[0]).max() <= GAP * wmax_h
    # each cell is one 4-connected region containing its seed's cell
    for lbl in range(len(seeds)):
        assert ndimage.label(front.labels == lbl)[1] == 1


def isotropic_tensors(cost: np.ndarray) -> geo.RiemannianMetric:
    tensors = np.zeros(cost.shape + (2, 2))
    tensors[..., 0, 0] = tensors[..., 1, 1] = cost**2
    return geo.RiemannianMetric(tensors)


@pytest.mark.parametrize("riemannian", [False, True])
@pytest.mark.parametrize("factoring", [False, True])
@pytest.mark.parametrize("order", [1, 2])
def test_issue_reproducer(order: int, factoring: bool, riemannian: bool) -> None:
    # three seeds on a 128^2 smooth cost: 125-171 points mislabelled before, up to 4.7
    # inside the wrong cell; now 24-44, all within 0.77 of a tie (the same with the
    # Riemannian solver and the tensors cost^2 I)
    n = 128
    y, x = np.indices((n, n)).astype(float)
    cost = 1 + 0.5 * np.sin(x / 9) * np.cos(y / 13)
    seeds = [(20.3, 30.7), (100.2, 90.1), (60, 110)]
    if riemannian:
        cost = isotropic_tensors(cost)
    kw = {"factoring": factoring, "order": order}
    front = geo.march(cost, seeds, labels=True, **kw)
    single = single_seed_distances(cost, seeds, **kw)
    ranked = np.sort(single, axis=0)
    wrong = single.argmin(axis=0) != front.labels
    assert wrong.sum() <= 65
    assert (ranked[1] - ranked[0])[wrong].max() <= 1.15
    assert np.abs(front.distance - ranked[0]).max() <= 1.2


@pytest.mark.parametrize("order", [1, 2])
def test_a_seeded_region_is_one_front(order: int) -> None:
    # the pixels of a ring are seeds of their own labels, but neighbouring ones form one
    # group: the labels change nothing in the distances
    n = 96
    y, x = np.indices((n, n)).astype(float)
    r = np.hypot(x - 48.3, y - 45.2)
    ring = np.abs(r - 15) < 0.5
    cost = 1 + 0.3 * np.sin(x / 7)
    for metric in (cost, isotropic_tensors(cost)):
        plain = geo.march(metric, ring, order=order)
        labelled = geo.march(metric, ring, labels=True, order=order)
        np.testing.assert_array_equal(plain.distance, labelled.distance)


@pytest.mark.parametrize("method", ["fast_marching", "iterative"])
@pytest.mark.parametrize("riemannian", [False, True])
def test_distances_do_not_depend_on_labels(method: str, riemannian: bool) -> None:
    """Several seeds: the solver keeps labels internally when they are not asked for, so
    ``labels=False`` runs the same per-group update (the old mixed update differed from
    ``labels=True`` by up to ~0.8 W h)."""
    for k in CASES:
        cost, seeds = smooth_case(k)
        metric: object = cost
        if riemannian:
            metric = geo.RiemannianMetric(cost[..., None, None] ** 2 * np.eye(2))
        kw: dict = {"order": 1} if method == "iterative" else {}
        a = geo.march(metric, seeds, method=method, labels=True, **kw)
        b = geo.march(metric, seeds, method=method, **kw)
        assert b.labels is None
        np.testing.assert_array_equal(a.distance, b.distance)
