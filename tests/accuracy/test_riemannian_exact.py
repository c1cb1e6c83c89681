"""First Riemannian solver (Selling stencils, orders 1 and 2) against closed forms.

u(x) = sqrt((x - s)^T M (x - s)) for a constant step metric M (ANCHORS.md, case 1).
"""

from __future__ import annotations

import numpy as np
import pytest

import geodesia
from geodesia import RiemannianMetric


def constant_metric(theta: float, kappa: float, d: int = 2) -> np.ndarray:
    if d == 2:
        q = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    else:
        q, _ = np.linalg.qr(np.random.default_rng(int(1000 * theta)).normal(size=(3, 3)))
    lam = np.array([kappa**2] + [1.0] * (d - 1))
    return q @ np.diag(lam) @ q.T / kappa


def errors(n, M, factoring=True, spacing=None, order=1):
    d = M.shape[0]
    h = np.full(d, 1.0 / (n - 1)) if spacing is None else np.asarray(spacing)
    seed = np.full(d, (n - 1) / 2)
    metric = RiemannianMetric(np.broadcast_to(M, (n,) * d + (d, d)), spacing=tuple(h))
    front = geodesia.march(metric, [seed], factoring=factoring, order=order)
    idx = np.indices((n,) * d, dtype=float)
    dx = np.stack([(idx[k] - seed[k]) * h[k] for k in range(d)], -1)
    exact = np.sqrt(np.einsum("...i,ij,...j->...", dx, M, dx))
    reached = np.isfinite(front.distance)
    err = np.abs(front.distance - exact)[reached]
    return err.max(), err.mean(), int((~reached).sum()), front


@pytest.mark.parametrize("d", [2, 3])
def test_axis_aligned_metric_is_exact_with_factoring(d):
    M = np.diag([9.0, 1.0] if d == 2 else [9.0, 1.0, 4.0])
    linf, _, unreached, _ = errors(21 if d == 3 else 41, M)
    assert linf < 1e-12 and unreached == 0


@pytest.mark.parametrize("theta, kappa", [(0.3, 5.0), (1.1, 20.0), (0.5, 50.0)])
def test_rotated_metric_converges_at_order_one(theta, kappa):
    """L-inf rates at 101 -> 201 -> 401: 0.93 / 0.96, 0.96 / 0.98, 0.87 / 0.93 (kappa 5,
    20, 50); at kappa = 50 the offsets reach 9 cells, and 51 points are pre-asymptotic."""
    M = constant_metric(theta, kappa)
    res = [errors(n, M) for n in (101, 201, 401)]
    linf = np.array([r[0] for r in res])
    l1 = np.array([r[1] for r in res])
    assert np.all(np.log2(linf[:-1] / linf[1:]) > 0.85)
    assert np.all(np.log2(l1[:-1] / l1[1:]) > 0.9)
    plain = errors(101, M, factoring=False)
    assert res[0][1] < plain[1]  # factoring lowers the mean error
    assert errors(101, M, order=2)[0] < res[0][0]  # and order 2 the largest one
    # ghost cells give every edge point its upwind neighbours: the corners are reached
    assert all(r[2] == 0 for r in res)


@pytest.mark.parametrize("theta, kappa", [(1.1, 20.0), (0.5, 50.0)])
def test_ghost_cells_remove_the_edge_layer(theta, kappa):
    """With edges="wall", oblique terms whose upwind side is outside the grid drop out:
    a first-order error layer along the edges, and unreached corners. At 101 points:
    kappa 20: L-inf 8.7e-2 (walls) -> 2.7e-3 (ghost cells); kappa 50: 1.7e-1 with 32
    corner points unreached -> 6.8e-2, all reached."""
    M = constant_metric(theta, kappa)
    n = 101
    h = 1.0 / (n - 1)
    seed = np.full(2, (n - 1) / 2)
    idx = np.indices((n, n), dtype=float)
    dx = np.stack([(idx[k] - seed[k]) * h for k in range(2)], -1)
    exact = np.sqrt(np.einsum("...i,ij,...j->...", dx, M, dx))
    out = {}
    for edges in ("wall", "extend"):
        metric = RiemannianMetric(np.broadcast_to(M, (n, n, 2, 2)), spacing=h, edges=edges)
        d = geodesia.march(metric, [seed], order=1).distance
        out[edges] = (np.abs(d - exact)[np.isfinite(d)].max(), int((~np.isfinite(d)).sum()))
    assert out["extend"][0] < 0.45 * out["wall"][0] and out["extend"][1] == 0
    assert out["wall"][1] <= 40


def test_3d_rotated_metric_is_accurate():
    M = constant_metric(0.7, 5.0, d=3)
    res = [errors(n, M) for n in (17, 33)]
    assert res[1][1] < 0.6 * res[0][1] and res[1][1] < 2e-2


def test_labels_voronoi_and_unsupported_options():
    M = np.diag([1.0, 1.0])
    metric = RiemannianMetric(np.broadcast_to(M, (30, 40, 2, 2)))
    front = geodesia.march(metric, [[5, 5], [25, 35]], labels=True)
    assert front.labels[0, 0] == 0 and front.labels[29, 39] == 1
    with pytest.raises(ValueError, match="order"):
        geodesia.march(metric, [[5, 5]], order=3)
    with pytest.raises(ValueError, match="method"):
        geodesia.march(metric, [[5, 5]], method="sweeps")
    with pytest.raises(ValueError, match="bucket_width"):
        geodesia.march(metric, [[5, 5]], bucket_width=0.1)


def test_targets_and_seed_values():
    metric = RiemannianMetric(np.broadcast_to(np.diag([4.0, 1.0]), (40, 40, 2, 2)))
    full = geodesia.march(metric, [[5, 5]])
    early = geodesia.march(metric, [[5, 5]], targets=[[12.5, 9]])
    assert early.stop == "targets" and early.accepted < full.accepted
    np.testing.assert_array_equal(early.distance_at([[12.5, 9]]), full.distance_at([[12.5, 9]]))
    acc = early.state == geodesia.State.ACCEPTED
    np.testing.assert_array_equal(early.distance[acc], full.distance[acc])
    shifted = geodesia.march(metric, [[5, 5]], seed_values=3.0, factoring=True)
    np.testing.assert_allclose(shifted.distance, full.distance + 3.0, atol=1e-12)


def test_mask_and_max_distance():
    metric = RiemannianMetric(np.broadcast_to(np.eye(2), (30, 30, 2, 2)))
    mask = np.ones((30, 30), bool)
    mask[:, 15] = False
    front = geodesia.march(metric, [[5, 5]], mask=mask)
    assert np.all(np.isinf(front.distance[:, 16:])) and front.state[0, 15] == geodesia.State.WALL
    front = geodesia.march(metric, [[15, 15]], max_distance=5.0)
    assert np.nanmax(np.where(np.isfinite(front.distance), front.distance, np.nan)) <= 5.0
    assert front.stop == "max_distance"


def diffeomorphism_case(nx=200, ny=100):
    """ANCHORS case 3: f(x, y) = (x, y + sin(pi x) / 2), M = Jf^T diag(1/4, 1) Jf.

    Cell-centred grid on [-1, 1] x [-0.5, 0.5] (axis 0 is y), seed at the origin (between
    grid points). Exact u(p) = |f(p) - f(0)|_M0, valid where |x - y| < 1.
    """
    h = 2.0 / nx
    x = -1 + (np.arange(nx) + 0.5) * h
    y = -0.5 + (np.arange(ny) + 0.5) * h
    Y, X = np.meshgrid(y, x, indexing="ij")
    J = np.zeros(Y.shape + (2, 2))
    J[..., 0, 0] = J[..., 1, 1] = 1
    J[..., 0, 1] = 0.5 * np.pi * np.cos(np.pi * X)
    M0 = np.diag([1.0, 0.25])
    M = np.einsum("...ki,kl,...lj->...ij", J, M0, J)
    d = np.stack([Y + 0.5 * np.sin(np.pi * X), X], -1)
    exact = np.sqrt(np.einsum("...i,ij,...j->...", d, M0, d))
    seed = np.array([-y[0] / h, -x[0] / h])
    return M, seed, h, exact, np.abs(X - Y) < 1


def diffeomorphism_errors(nx, order, edges="extend"):
    M, seed, h, exact, valid = diffeomorphism_case(nx, nx // 2)
    metric = RiemannianMetric(M, spacing=h, edges=edges)
    e = np.abs(geodesia.march(metric, [seed], order=order).distance - exact)[valid]
    return e.max(), e.mean()


def test_diffeomorphism_metric_200x100():
    """Published (HFM): order 1 L-inf 2.9e-2 / L1 9.8e-3; order 2 + factoring 1.6e-3 / 1.2e-4.

    Measured: order 1 2.16e-2 / 7.33e-3; order 2 2.70e-4 / 1.186e-4. With edges="wall",
    order 2 gives 1.66e-3 / 1.25e-4: the largest error then sits on the first and last
    rows, where the upwind side of oblique Selling offsets is outside the grid (a
    first-order layer), which the ghost cells remove. Without the seed disc of
    kSeedRadius = 4 grid points, L1 would be 4.9e-4.
    """
    l_inf1, l1_1 = diffeomorphism_errors(200, 1)
    l_inf2, l1_2 = diffeomorphism_errors(200, 2)
    assert l_inf1 < 2.2e-2 and l1_1 < 7.4e-3
    assert l_inf2 < 2.8e-4 and l1_2 < 1.19e-4
    l_inf_wall, l1_wall = diffeomorphism_errors(200, 2, edges="wall")
    assert l_inf_wall > 5 * l_inf2 and l1_wall > l1_2
    assert l_inf_wall < 2.2e-3 and l1_wall < 1.7e-4  # measured 1.664e-3 / 1.252e-4


def test_diffeomorphism_metric_converges_at_order_two():
    """100 x 50, 200 x 100, 400 x 200: L1 4.56e-4, 1.186e-4, 3.07e-5 (orders 1.94, 1.95;
    800 x 400: 8.3e-6); L-inf 1.02e-3, 2.70e-4, 1.37e-4 (1.92, 0.98; 800 x 400: 7.0e-5).
    From 400 x 200 on, the largest error sits in two symmetric interior spots (at 400 x 200:
    (y, x) = +-(0.2075, -0.1025), 0.23 from the seed), and converges at order 1 there."""
    err = np.array([diffeomorphism_errors(nx, 2) for nx in (100, 200, 400)])
    rates = np.log2(err[:-1] / err[1:])
    assert np.all(rates[:, 1] > 1.9), rates
    assert rates[0, 0] > 1.8 and rates[1, 0] > 0.9, rates


@pytest.mark.parametrize("order", [1, 2])
def test_iterative_agrees_with_fast_marching_unfactored(order):
    n = 31
    g = np.indices((n, n), dtype=float) / (n - 1)
    th = 2 * g[0] + g[1]
    v = np.stack([np.cos(th), np.sin(th)], -1)
    metric = RiemannianMetric(24 * v[..., :, None] * v[..., None, :] + np.eye(2), spacing=1 / (n - 1))
    fm = geodesia.march(metric, [[15, 15]], order=order, factoring=False)
    if order == 2:  # refused: on rough tensor fields the sweeps settled elsewhere (issue 15)
        with pytest.raises(ValueError, match="^order: the iterative scheme with a RiemannianMetric"):
            geodesia.march(metric, [[15, 15]], order=order, factoring=False, method="iterative")
        return
    it = geodesia.march(metric, [[15, 15]], order=order, factoring=False, method="iterative")
    assert it.stop == "complete" and 0 < it.sweeps < 100
    np.testing.assert_allclose(it.distance, fm.distance, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("order, tol", [(1, 1e-12), (2, None)])
def test_iterative_agrees_with_the_two_layer_march_in_3d(order, tol):
    """In 3D the queue is ordered by the incremental unfactored scheme and each value is the
    full update at acceptance: at order 1 that is fast marching exactly. (At order 2 it was
    the iterative fixed point within 8e-9 here, but not on rough fields: the tensor iterative
    scheme at order 2 is refused.)"""
    n = 21
    g = np.indices((n, n, n), dtype=float) / (n - 1)
    th, ph = 2 * g[0] + g[1], g[2] + 0.4
    v = np.stack([np.cos(th) * np.sin(ph), np.sin(th) * np.sin(ph), np.cos(ph)], -1)
    metric = RiemannianMetric(24 * v[..., :, None] * v[..., None, :] + np.eye(3), spacing=1 / (n - 1))
    if tol is None:
        with pytest.raises(ValueError, match="^order: the iterative scheme with a RiemannianMetric"):
            geodesia.march(metric, [[10, 10, 10]], order=order, factoring=False, method="iterative")
        return
    fm = geodesia.march(metric, [[10, 10, 10]], order=order, factoring=False)
    it = geodesia.march(metric, [[10, 10, 10]], order=order, factoring=False, method="iterative")
    assert it.stop == "complete" and np.isfinite(fm.distance).all()
    np.testing.assert_allclose(it.distance, fm.distance, rtol=0, atol=tol)


def test_two_seeds_in_3d_match_the_nearer_seed():
    """Two factored seeds in 3D (labels decide the factoring centre and the full-update ball
    around each seed): the distance is the smaller of the two exact distances, the labels
    name the nearer seed away from the bisector. (Measured: 5.5e-3 / 3.9e-3 at order 2; one
    seed alone 1.2e-3 / 1.3e-4: these seeds are too close, by the eigenvalue bounds, for the
    seed discs of order 2, so the O(h) source error stays.)"""
    n = 33
    M = constant_metric(0.6, 4.0, d=3)
    H = np.broadcast_to(M, (n, n, n, 3, 3))
    seeds = np.array([[8.0, 9.0, 10.0], [24.0, 22.0, 20.0]])
    front = geodesia.march(RiemannianMetric(H, spacing=1 / (n - 1)), seeds, order=2, labels=True)
    x = np.indices((n, n, n), dtype=float).reshape(3, -1).T
    d = np.stack([np.sqrt(np.einsum("pi,ij,pj->p", (x - s) / (n - 1), M, (x - s) / (n - 1))) for s in seeds])
    exact = d.min(0).reshape((n,) * 3)
    assert np.abs(front.distance - exact).max() < 7e-3
    clear = (np.abs(d[0] - d[1]) > 0.05).reshape((n,) * 3)
    np.testing.assert_array_equal(front.labels[clear], d.argmin(0).reshape((n,) * 3)[clear])


def conformal_case(n):
    """ANCHORS case 3 in 3D: phi(x) = (x - |x|^2 b) / (1 - 2 <x, b> + |x|^2 |b|^2), b = (.1, .2, .3),
    M = Jphi^T M0 Jphi with M0 = diag(1/4, 1, 1), on [-0.5, 0.5]^3 (vertex grid, seed at 0)."""
    b = np.array([0.1, 0.2, 0.3])
    x = np.linspace(-0.5, 0.5, n)
    X = np.stack(np.meshgrid(x, x, x, indexing="ij"), -1)

    def phi(p):
        r2 = np.sum(p * p, -1, keepdims=True)
        return (p - r2 * b) / (1 - 2 * (p @ b)[..., None] + r2 * (b @ b))

    eps = 1e-6
    J = np.stack([(phi(X + eps * e) - phi(X - eps * e)) / (2 * eps) for e in np.eye(3)], -1)
    M0 = np.diag([0.25, 1.0, 1.0])
    M = np.einsum("...ki,kl,...lj->...ij", J, M0, J)
    d = phi(X) - phi(np.zeros(3))
    exact = np.sqrt(np.einsum("...i,ij,...j->...", d, M0, d))
    return M, np.full(3, (n - 1) / 2), 1.0 / (n - 1), exact


@pytest.mark.parametrize(
    "order, sizes, l1_order, l1_max, linf_max, walls_max",
    [(1, (33, 65), 0.9, 1.5e-3, 7.5e-3, None), (2, (33, 65), 1.6, 6e-5, 5e-4, (1.4e-3, 6.8e-5))],
)
def test_conformal_map_metric_3d_converges(order, sizes, l1_order, l1_max, linf_max, walls_max):
    """Measured L-inf / L1 (ghost cells, 1 cell here): order 1 1.1e-2 / 2.4e-3 at n = 33,
    5.6e-3 / 1.2e-3 at n = 65 (L1 order 0.99; from n = 17 it is 0.86, pre-asymptotic: the
    full-update ball of 12 grid units around the seed covers most of that grid); order 2
    1.15e-3 / 1.45e-4 at n = 33, 3.7e-4 / 4.6e-5 at n = 65 (L1 order 1.65: the seed disc of 4
    grid points is a large part of the coarse grids). With edges="wall": order 2 2.0e-3 /
    1.6e-4 and 1.05e-3 / 5.0e-5 (asserted at n = 65)."""
    errs = []
    for n in sizes:
        M, seed, h, exact = conformal_case(n)
        front = geodesia.march(RiemannianMetric(M, spacing=h), [seed], order=order)
        e = np.abs(front.distance - exact)
        errs.append((e.max(), e.mean()))
    assert np.log2(errs[0][1] / errs[1][1]) > l1_order and errs[1][0] < errs[0][0]
    assert errs[1][1] < l1_max and errs[1][0] < linf_max
    if walls_max is not None:
        M, seed, h, exact = conformal_case(sizes[-1])
        front = geodesia.march(RiemannianMetric(M, spacing=h, edges="wall"), [seed], order=order)
        e = np.abs(front.distance - exact)
        assert e.max() < walls_max[0] and e.mean() < walls_max[1]


def test_max_distance_in_3d_bounds_the_values():
    """The 3D queue orders by the cheap scheme, the values are the full scheme's: a point past
    max_distance by its value is not reported, one well inside is."""
    n = 25
    M = constant_metric(0.3, 3.0, d=3)
    metric = RiemannianMetric(np.broadcast_to(M, (n, n, n, 3, 3)), spacing=1 / (n - 1))
    for order in (1, 2):
        front = geodesia.march(metric, [[12, 12, 12]], order=order, max_distance=0.3)
        full = geodesia.march(metric, [[12, 12, 12]], order=order)
        reached = np.isfinite(front.distance)
        assert front.stop == "max_distance" and (front.distance[reached] <= 0.3).all()
        assert reached[full.distance < 0.28].all()
        np.testing.assert_array_equal(front.distance[reached], full.distance[reached])
        assert front.accepted == reached.sum()
