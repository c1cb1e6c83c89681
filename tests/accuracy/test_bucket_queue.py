"""The untidy bucket queue (``march(..., bucket_width=w)``, Yatziv et al. 2006) against the
exact queue and the exact solution.

Inside a bucket, ``delta = w * min(cost) * min(spacing)`` wide, points come out first in, first
out, so a point may be accepted before a neighbour a little below it. Each such inversion adds at
most about ``delta``, and the additions can build up along the front:

- a single source of constant cost (exact solution known): error below ``delta + C * w * u``,
  ``C = 0.016`` measured (w = 0.3, orders 1 and 2, 64^2 to 256^2 grids, anisotropic spacing
  included), asserted with ``C = 0.025``;
- three seeds on a smooth variable cost, against the exact queue: within one bucket (0.996
  ``delta`` measured), asserted as ``1.5 * delta``; labels and targets as the tests say.

Also known (not the queue's): on that cost the exact queue's labels differ from the argmin of the
per-seed marches in a thin band along one Voronoi boundary, so labels are compared queue to queue.
"""

from __future__ import annotations

import numpy as np
import pytest

import geodesia

WIDTHS = (0.01, 0.03, 0.1, 0.3)
C = 0.025  # error per unit of distance travelled and of bucket width (1.5 x the measured 0.016)
SEEDS = np.array([[20.3, 30.7], [100.2, 90.1], [60.0, 110.0]])  # on a 128^2 grid, scaled with n


def smooth_cost(n: int) -> np.ndarray:
    """A cost between 0.5 and 1.5 with hills and valleys a few tens of cells wide."""
    s = n / 128
    yy, xx = np.mgrid[0:n, 0:n].astype(float)
    return 1 + 0.5 * np.sin(xx / (9 * s)) * np.cos(yy / (13 * s))


def seeds_tie(cost: np.ndarray, seeds: np.ndarray, order: int) -> np.ndarray:
    """Where the two nearest seeds' own marches tie within the multi-seed march's error
    at their Voronoi boundary (0.78 W_max h: tests/test_voronoi_labels.py)."""
    ranked = np.sort(np.stack([geodesia.march(cost, [s], order=order).distance for s in seeds]), axis=0)
    return ranked[1] - ranked[0] <= 0.78 * cost.max()


def bound(width: float, cost_min: float, h_min: float, u: np.ndarray) -> np.ndarray:
    """The asserted error bound: one bucket plus ``C * width`` per unit of distance."""
    return width * cost_min * h_min + C * width * u


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("n, spacing", [(96, (1.0, 1.0)), (192, (1.0, 1.0)), (128, (0.75, 1.0))])
def test_error_against_the_exact_solution_is_bounded_by_the_width(order, n, spacing):
    seed = np.array([n * 0.3161, n * 0.4713])
    idx = np.indices((n, n), dtype=float)
    exact = np.hypot((idx[0] - seed[0]) * spacing[0], (idx[1] - seed[1]) * spacing[1])
    cost = np.ones((n, n))
    tidy = geodesia.march(cost, [seed], spacing=spacing, order=order)
    assert np.abs(tidy.distance - exact).max() < 1e-9  # factoring: exact for a constant cost
    errors = []
    for w in WIDTHS:
        untidy = geodesia.march(cost, [seed], spacing=spacing, order=order, bucket_width=w)
        err = np.abs(untidy.distance - exact)
        assert (err <= bound(w, 1.0, min(spacing), exact)).all(), (w, err.max())
        errors.append(err.max())
    assert errors[-1] > 10 * errors[0]  # the error is the queue's: it grows with the width


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("n", [128, 256])
def test_error_against_the_exact_queue_is_bounded_by_the_width(order, n):
    cost = smooth_cost(n)
    seeds = SEEDS * n / 128
    tidy = geodesia.march(cost, seeds, order=order)
    tie = seeds_tie(cost, seeds, order)
    for w in WIDTHS:
        untidy = geodesia.march(cost, seeds, order=order, bucket_width=w)
        err = np.abs(untidy.distance - tidy.distance)
        # measured: at most 0.996 bucket (order 2, w = 0.3, 256^2); no build-up here
        assert err[~tie].max() <= 1.5 * w * cost.min(), (w, err[~tie].max())
        # where two seeds tie, a point accepted early can take the other seed's update
        # (each seed's update uses its own cell's neighbours): measured at most 0.33, at
        # 1-3 of 65536 points
        assert err[tie].max() <= 0.5, (w, err[tie].max())


@pytest.mark.parametrize("order", [1, 2])
def test_labels_differ_from_the_exact_queue_only_where_two_seeds_tie_within_the_bound(order):
    n = 256
    cost = smooth_cost(n)
    seeds = SEEDS * n / 128
    per_seed = np.stack([geodesia.march(cost, [s], order=order).distance for s in seeds])
    tidy = geodesia.march(cost, seeds, order=order, labels=True)
    for w in WIDTHS:
        untidy = geodesia.march(cost, seeds, order=order, labels=True, bucket_width=w)
        assert untidy.labels.min() == 0 and untidy.labels.max() == len(seeds) - 1
        moved = untidy.labels != tidy.labels
        assert moved.sum() <= 15, (w, moved.sum())  # of 65536 points; measured: at most 10 (order 1, w = 0.3)
        d_untidy = np.take_along_axis(per_seed, untidy.labels[None].astype(np.intp), 0)[0]
        d_tidy = np.take_along_axis(per_seed, tidy.labels[None].astype(np.intp), 0)[0]
        gap = np.abs(d_untidy - d_tidy)[moved]
        # measured: at most 1.16 x the bound (order 2, w = 0.3 on 128^2 and 256^2 grids),
        # or (order 1, w = 0.1) within the seeds' tie at their boundary (seeds_tie)
        near = gap <= 1.75 * bound(w, cost.min(), 1.0, tidy.distance[moved])
        assert (near | (gap <= 0.78 * cost.max())).all(), (w, gap.max())


@pytest.mark.parametrize("order", [1, 2])
def test_targets_stop_the_untidy_march_early_with_the_same_values(order):
    n = 128
    cost = smooth_cost(n)
    targets = [[30.5, 80.25], [110.0, 10.0]]
    tidy = geodesia.march(cost, SEEDS, order=order, labels=True)
    for w in WIDTHS:
        full = geodesia.march(cost, SEEDS, order=order, labels=True, bucket_width=w)
        early = geodesia.march(cost, SEEDS, order=order, labels=True, bucket_width=w, targets=targets)
        assert early.stop == "targets" and early.accepted < full.accepted
        acc = early.state == geodesia.State.ACCEPTED
        # the queue pops in the same order until the targets are final: the same values there
        np.testing.assert_array_equal(early.distance[acc], full.distance[acc])
        np.testing.assert_array_equal(early.labels[acc], full.labels[acc])
        np.testing.assert_array_equal(early.distance_at(targets), full.distance_at(targets))
        at = tidy.distance_at(targets)
        assert (np.abs(early.distance_at(targets) - at) <= bound(w, cost.min(), 1.0, at)).all()
