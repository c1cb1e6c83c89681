"""Isotropic fast marching against closed-form solutions (ANCHORS.md, section 2).

Errors are in physical units. Convergence orders are fitted over three resolutions
(h halved each time). "Vertex" grids put the seed on a grid point; "cell-centred" grids
(the convention of the published HFM figures) put it between grid points.
"""

from __future__ import annotations

import numpy as np
import pytest

import geodesia

from .exact import constant, linear_velocity, poincare


def errors(case, order=2, **kw):
    cost, seed, h, exact = case
    front = geodesia.march(cost, [seed], spacing=h, order=order, **kw)
    assert front.stop == "complete"
    err = np.abs(front.distance - exact)
    return err.max(), err.mean()


def orders(errs):
    """Observed orders between successive halvings of h (L-inf, L1)."""
    e = np.asarray(errs)
    return np.log2(e[:-1] / e[1:]).T


# ---- constant cost, stretched grids, sub-voxel seeds -------------------------------------


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize(
    "shape, seed, spacing",
    [
        ((65, 80), (20.3, 31.7), (0.5, 1.3)),
        ((40, 41, 42), (10.5, 20.2, 30.7), (1.0, 2.0, 0.7)),
        ((33, 47), (0.0, 46.0), (3.0, 0.25)),  # seed on the boundary
        ((101,), (37.25,), (0.1,)),
    ],
)
def test_constant_cost_is_exact_with_factoring(shape, seed, spacing, order):
    cost, seed, spacing, exact = constant(shape, seed, spacing)
    front = geodesia.march(cost, [seed], spacing=spacing, order=order)
    # exact up to rounding: measured at most 3.4e-13 (5.2e-15 of the largest distance)
    assert np.abs(front.distance - exact).max() < 1e-12


def test_constant_cost_without_factoring_is_close():
    cost, seed, spacing, exact = constant((129, 129), (64, 64), (1.0, 1.0))
    o1 = geodesia.march(cost, [seed], order=1, factoring=False).distance
    o2 = geodesia.march(cost, [seed], order=2, factoring=False).distance
    # the known point-source errors of plain upwind schemes (scikit-fmm: 0.33 at order 2)
    assert np.abs(o2 - exact).max() < 0.35
    assert np.abs(o1 - exact).max() < 2.0
    assert np.abs(o2 - exact).max() < np.abs(o1 - exact).max() / 4


def test_cost_scales_distance():
    cost, seed, spacing, exact = constant((50, 60), (10.5, 20.5), (1.0, 1.0))
    front = geodesia.march(3.5 * cost, [seed])
    np.testing.assert_allclose(front.distance, 3.5 * exact, rtol=1e-12, atol=1e-12)


# ---- Poincare half-plane / half-space -----------------------------------------------------


def test_poincare_beats_published_order2_at_n100():
    """HFM, order 2 with source factoring: L-inf 3.1e-4, L1 7.4e-5 at n = 100."""
    for cell_centered, n in [(True, 100), (False, 101)]:
        linf, l1 = errors(poincare(n, 2, cell_centered))
        assert linf < 3.1e-4 / 2, (cell_centered, linf)
        assert l1 < 7.4e-5 / 2, (cell_centered, l1)


def test_poincare_2d_vertex_convergence():
    errs = [errors(poincare(n, 2, False), order) for order in (1, 2) for n in (51, 101, 201)]
    o1_inf, o1_l1 = orders(errs[:3])
    o2_inf, o2_l1 = orders(errs[3:])
    assert np.all(o1_inf > 0.9) and np.all(o1_l1 > 0.9)
    assert np.all(o2_inf > 1.85) and np.all(o2_l1 > 1.85)
    assert errs[4][0] < 1e-4  # n = 101


def test_poincare_2d_cell_centred_convergence():
    errs = [errors(poincare(n, 2, True)) for n in (50, 100, 200)]
    o_inf, o_l1 = orders(errs)
    assert np.all(o_l1 > 1.6)
    assert np.all(o_inf > 1.3)


def test_poincare_3d_convergence():
    errs = [errors(poincare(n, 3, False)) for n in (17, 33, 65)]
    o_inf, o_l1 = orders(errs)
    assert np.all(o_inf > 1.8) and np.all(o_l1 > 1.8)
    assert errs[-1][0] < 2.8e-4 and errs[-1][1] < 1.2e-4  # n = 65, measured 1.98e-4 / 8.86e-5
    errs = [errors(poincare(n, 3, True)) for n in (16, 32, 64)]
    o_inf, o_l1 = orders(errs)
    assert np.all(o_l1 > 1.6) and np.all(o_inf > 1.3)


def test_poincare_first_order_matches_published_magnitude():
    """HFM first order: L-inf 1.5e-2, L1 5.6e-3 at n = 100 (without factoring)."""
    linf, l1 = errors(poincare(100, 2, True), order=1)
    assert linf < 1.5e-2 and l1 < 5.6e-3


# ---- linear velocity c(z) = 1 + 2z ------------------------------------------------------------


def test_linear_velocity_2d_convergence():
    errs = [errors(linear_velocity(n, 2)) for n in (51, 101, 201)]
    o_inf, o_l1 = orders(errs)
    assert np.all(o_inf > 1.9) and np.all(o_l1 > 1.9)
    assert errs[1][0] < 1.5e-4 and errs[1][1] < 6e-5  # n = 101, measured 1.04e-4 / 4.35e-5
    errs = [errors(linear_velocity(n, 2, True)) for n in (50, 100, 200)]
    o_inf, o_l1 = orders(errs)
    assert np.all(o_l1 > 1.8) and np.all(o_inf > 1.35)


def test_linear_velocity_3d_convergence():
    errs = [errors(linear_velocity(n, 3)) for n in (17, 33, 65)]
    o_inf, o_l1 = orders(errs)
    assert np.all(o_inf > 1.8) and np.all(o_l1 > 1.85)
    assert errs[-1][0] < 4e-4 and errs[-1][1] < 1.45e-4  # n = 65, measured 2.90e-4 / 1.07e-4
    errs = [errors(linear_velocity(n, 3, True)) for n in (16, 32, 64)]
    o_inf, o_l1 = orders(errs)
    assert np.all(o_l1 > 1.7) and np.all(o_inf > 1.6)


def test_first_order_converges_at_order_one():
    errs = [errors(linear_velocity(n, 2), order=1) for n in (51, 101, 201)]
    o_inf, o_l1 = orders(errs)
    assert np.all(o_inf > 0.95) and np.all(o_l1 > 0.95)


# ---- the iterative scheme solves the same discrete problem -----------------------------------


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("ndim", [2, 3])
def test_iterative_agrees_with_fast_marching(order, ndim):
    """Both solvers reach the same discrete solution (seed on a grid point); the iterative
    scheme is the unfactored one (factoring=True is refused with it)."""
    n = 41 if ndim == 2 else 17
    cost, seed, h, _ = poincare(n, ndim, cell_centered=False)
    fm = geodesia.march(cost, [seed], spacing=h, order=order, factoring=False)
    it = geodesia.march(cost, [seed], spacing=h, order=order, method="iterative")
    assert it.stop == "complete" and it.sweeps < 100
    np.testing.assert_allclose(it.distance, fm.distance, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("cell_centered, n", [(True, 50)])
def test_iterative_at_a_sub_voxel_seed_is_the_unfactored_fast_march(cell_centered, n):
    """A sub-voxel seed: the factored sweeps settled on another fixed point than fast
    marching (issue 15: 2.0708 for 1.8628 at [1, 0, 0] from [1.3, 1.3, 1.3] on a constant
    cost); the iterative scheme is now the unfactored one, equal to its fast march."""
    cost, seed, h, _ = poincare(n, 2, cell_centered=cell_centered)
    fm = geodesia.march(cost, [seed], spacing=h, factoring=False)
    it = geodesia.march(cost, [seed], spacing=h, method="iterative")
    np.testing.assert_allclose(it.distance, fm.distance, rtol=1e-12, atol=1e-14)
    c = np.ones((8, 9, 10))
    it = geodesia.march(c, [[1.3, 1.3, 1.3]], method="iterative")
    np.testing.assert_allclose(it.distance, geodesia.march(c, [[1.3, 1.3, 1.3]], factoring=False).distance, atol=1e-12)
