"""Classical MDS, landmark MDS and SMACOF against exact cases and scikit-learn."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia.embedding import Embedding, landmark_mds, mds, normalized_stress, smacof
from geodesia.embedding.stress import pairwise


def _procrustes_residual(x: np.ndarray, y: np.ndarray) -> float:
    """RMS of x - y after the best rigid motion (reflections allowed) of x onto y."""
    a, b = x - x.mean(axis=0), y - y.mean(axis=0)
    U, _, Vt = np.linalg.svd(a.T @ b)
    return float(np.sqrt(np.mean(np.sum((a @ U @ Vt - b) ** 2, axis=1))))


def _circle(n: int = 60) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    gap = np.abs(t[:, None] - t[None])
    return np.minimum(gap, 2 * np.pi - gap)


@pytest.mark.parametrize("n", [30, 700])  # LAPACK below 600 points, Lanczos above
def test_classical_mds_recovers_euclidean_points_up_to_a_rigid_motion(n):
    X = np.random.default_rng(n).normal(size=(n, 3)) * [5, 2, 1]
    e = mds(pairwise(X), 3)
    assert isinstance(e, Embedding) and e.coords.shape == (n, 3)
    assert e.stress < 1e-12 and _procrustes_residual(e.coords, X) < 1e-10
    assert np.all(np.diff(e.eigenvalues) <= 0)  # largest first


def test_landmark_mds_places_every_point_from_a_few_landmarks():
    X = np.random.default_rng(3).normal(size=(400, 2))
    lm = np.array([0, 50, 100, 150, 200, 250])
    e = landmark_mds(pairwise(X)[lm], lm, 2)
    assert e.method == "landmark_mds" and e.stress < 1e-12
    assert _procrustes_residual(e.coords, X) < 1e-10
    with pytest.raises(ValueError, match="^landmarks: they span fewer"):
        landmark_mds(pairwise(np.c_[np.arange(10.0), np.zeros(10)])[[0, 3, 6]], [0, 3, 6], 2)  # collinear
    with pytest.raises(ValueError, match="^landmarks: expected 2 distinct"):
        landmark_mds(pairwise(X)[[0, 1]], [0, 0], 1)
    with pytest.raises(ValueError, match=r"^landmarks: D\[i, landmarks\[i\]\] must be 0"):
        landmark_mds(pairwise(X)[lm], lm[::-1], 2)  # rows and landmarks out of step
    skew = pairwise(X)[lm]
    skew[0, 50] *= 1.5
    with pytest.raises(ValueError, match="^D: the landmarks' own distances"):
        landmark_mds(skew, lm, 2)


def test_smacof_lowers_the_stress_of_classical_mds_monotonically():
    D = _circle()
    start = mds(D, 2)
    e = smacof(D, 2)
    assert e.converged and e.iterations > 0
    assert e.stress < 0.8 * start.stress  # measured 0.121 against 0.164
    assert np.all(np.diff(e.history) <= 1e-15)  # majorisation never raises the stress
    assert np.isclose(e.stress, normalized_stress(e.coords, D), rtol=1e-12)
    assert "\n" not in repr(e) and repr(e).startswith("Embedding(smacof, n=60, dim=2, stress=")


def test_smacof_with_weights_and_missing_pairs():
    X = np.random.default_rng(4).normal(size=(50, 2))
    D = pairwise(X)
    far = D > np.percentile(D, 60)  # only the nearer 60 % of the pairs are known
    e = smacof(np.where(far, np.inf, D), 2, tolerance=1e-12, max_iterations=3000)
    assert _procrustes_residual(e.coords, X) < 1e-4
    W = np.where(far, 0.0, 1.0)
    w = smacof(D, 2, weights=W, tolerance=1e-12, max_iterations=3000)
    assert _procrustes_residual(w.coords, X) < 1e-4
    W2 = np.zeros_like(D)
    W2[:25, :25] = W2[25:, 25:] = 1 / 3
    for init in (None, X):  # with or without a start, two unconnected pieces are refused
        with pytest.raises(ValueError, match="^weights: the pairs with weight > 0 do not connect"):
            smacof(D, 2, weights=W2, init=init)


def test_smacof_checks_its_arguments_and_honours_init_and_progress():
    D = _circle(20)
    calls = []
    e = smacof(D, 2, init=mds(D, 2).coords * 1.5, progress=lambda it, s: calls.append((it, s)))
    assert len(calls) == e.iterations and calls[-1][1] == e.stress
    for kwargs, match in [
        ({"dim": 0}, "^dim: expected 1 <= dim"),
        ({"dim": 2, "init": np.zeros((3, 2))}, "^init: expected finite coordinates"),
        ({"dim": 2, "max_iterations": -1}, "^max_iterations"),
        ({"dim": 2, "tolerance": 2.0}, "^tolerance"),
        ({"dim": 2, "weights": -np.ones((20, 20))}, "^weights: expected finite, non-negative"),
    ]:
        with pytest.raises(ValueError, match=match):
            smacof(D, **kwargs)
    with pytest.raises(ValueError, match="^D: not symmetric"):
        smacof(D + np.triu(np.ones_like(D), 1), 2)
    with pytest.raises(ValueError, match="^D: the diagonal must be zero"):
        mds(D + 1, 2)
    with pytest.raises(ValueError, match="^D: classical MDS needs every distance"):
        mds(np.where(D > 2, np.inf, D), 2)
    with pytest.raises(TypeError, match="^progress"):
        smacof(D, 2, progress=3)


def test_smacof_reaches_a_lower_stress_than_scikit_learn_on_the_same_distances():
    pytest.importorskip("sklearn", minversion="1.8")  # MDS(metric="precomputed")
    from sklearn import manifold
    D = _circle(80)
    ours = smacof(D, 2)
    theirs = manifold.MDS(n_components=2, metric="precomputed", init="random", random_state=0, n_init=4,
                          max_iter=300).fit(D).embedding_  # fmt: skip
    assert ours.stress <= normalized_stress(theirs, D) * 1.0001


def test_an_embedding_hands_out_copies():
    e = mds(_circle(10), 2)
    a = np.asarray(e)
    a[:] = 0
    assert np.abs(e.coords).max() > 0
    with pytest.raises(ValueError, match="^copy=False"):
        np.array(e, copy=False)
