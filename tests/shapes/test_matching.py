"""The contour matchings of geodesia.shapes.matching: the DP matching's exact costs on
sequences with samples left out, its bound by the rigid alignment, and its argument checks
(in Python and at the C++ boundary)."""

import numpy as np
import pytest

from geodesia import _core, shapes
from geodesia.shapes.matching import contour_distances

from .cases import blob, figure, tripod


def descriptor(rows: np.ndarray) -> shapes.ShapeDescriptor:
    """A descriptor holding the given contour rows (mirror: the rows reversed)."""
    h = np.ascontiguousarray(rows)
    return shapes.ShapeDescriptor(h, np.ascontiguousarray(h[::-1]), {}, {})


def random_rows(rng: np.random.Generator, k: int, bins: int = 24) -> np.ndarray:
    """k normalised histograms concentrated on distinct bins (pairwise Hellinger ~ 1)."""
    h = rng.random((k, bins)) ** 8
    return h / h.sum(axis=1, keepdims=True)


@pytest.mark.parametrize("seed", range(5))
def test_dp_cost_of_a_contour_with_samples_moved_is_the_skips(seed):
    rng = np.random.default_rng(seed)
    k = 40
    a = random_rows(rng, k)
    # b: a read from another start, one sample dropped at p and one repeated at q > p + 2
    start, p, q = rng.integers(k), int(rng.integers(1, 15)), int(rng.integers(20, 38))
    b = np.roll(np.concatenate([a[:p], a[p + 1 : q], a[q - 1 : q], a[q:]]), -start, axis=0)
    assert len(b) == k
    skip = 0.2
    D = contour_distances([descriptor(a), descriptor(b)], skip_cost=skip, band=5, workers=1)
    # every sample matched to its copy except the dropped one and the repeat: two skips, and
    # two more at the ends when the cyclic start lands on the shifted side; over k
    assert 0 < D[0, 1] <= 4 * skip / k + 1e-6
    rigid = contour_distances([descriptor(a), descriptor(b)], matching="cyclic", workers=1)
    assert rigid[0, 1] > 3 * D[0, 1]  # the samples shifted by one cost the rigid one


def test_dp_is_at_most_the_rigid_alignment_and_zero_with_free_skips():
    masks = [figure(), figure(bend=30, angle=20), tripod(), tripod(angle=50, scale=0.7), blob(), blob(mirror=True, angle=80)]
    ds = [shapes.describe(m, 48, area=2000) for m in masks]
    dp = contour_distances(ds, workers=2)
    rigid = contour_distances(ds, matching="cyclic", workers=2)
    # the diagonal path after the best cyclic shift is one of the DP's matchings
    assert (dp <= rigid + 1e-6).all()
    np.testing.assert_array_equal(dp, dp.T)
    assert (np.diag(dp) == 0).all() and (dp[~np.eye(6, dtype=bool)] > 0).all()
    np.testing.assert_array_equal(contour_distances(ds, skip_cost=0.0, workers=1), 0.0)
    # a narrow band is a constrained DP: never cheaper
    assert (contour_distances(ds, band=2, workers=1) >= dp - 1e-12).all()
    # one matrix for any number of threads
    np.testing.assert_array_equal(contour_distances(ds, workers=1), dp)


def test_progress_counts_rows_up_to_n():
    ds = [descriptor(random_rows(np.random.default_rng(i), 16)) for i in range(9)]
    calls = []
    contour_distances(ds, workers=2, progress=lambda d, n: calls.append((d, n)))
    assert calls[-1] == (9, 9) and all(n == 9 for _, n in calls)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)


def test_bad_arguments_name_themselves():
    ds = [descriptor(random_rows(np.random.default_rng(i), 16)) for i in range(3)]
    with pytest.raises(ValueError, match="matching: expected one of"):
        contour_distances(ds, matching="dtw")
    with pytest.raises(ValueError, match="skip_cost"):
        contour_distances(ds, skip_cost=-0.1)
    with pytest.raises(ValueError, match="skip_cost"):
        contour_distances(ds, skip_cost=float("nan"))
    with pytest.raises(ValueError, match="band"):
        contour_distances(ds, band=0)
    with pytest.raises(TypeError, match="descriptors"):
        contour_distances([])
    with pytest.raises(ValueError, match="differ in shape"):
        contour_distances([ds[0], descriptor(random_rows(np.random.default_rng(0), 12))])
    with pytest.raises(ValueError, match="matching: expected"):
        shapes.descriptor_distances(ds, matching="x")


def test_the_core_refuses_what_would_read_out_of_bounds():
    h = np.zeros((3, 8, 4), np.float32)
    good = {"a": h, "b": h, "pairs": np.array([[0, 1]], np.int64), "start": np.array([0], np.int64), "skip": 0.1, "band": 3}
    assert _core.match_contours(**good).shape == (1,)
    for change, message in (
        ({"pairs": np.array([[0, 3]], np.int64)}, "pairs must index"),
        ({"pairs": np.array([[-1, 0]], np.int64)}, "pairs must index"),
        ({"pairs": np.zeros((1, 3), np.int64)}, r"\(p, 2\)"),
        ({"start": np.array([8], np.int64)}, "start must be in"),
        ({"start": np.zeros(2, np.int64)}, "one offset per pair"),
        ({"b": np.zeros((3, 8, 5), np.float32)}, "same shape"),
        ({"a": np.zeros((3, 0, 4), np.float32), "b": np.zeros((3, 0, 4), np.float32)}, "at least one sample"),
        ({"skip": float("inf")}, "skip"),
        ({"band": 0}, "band"),
        ({"threads": -1}, "threads"),
    ):
        with pytest.raises(ValueError, match=message):
            _core.match_contours(**{**good, **change})
    assert _core.match_contours(**{**good, "pairs": np.zeros((0, 2), np.int64), "start": np.zeros(0, np.int64)}).shape == (0,)
