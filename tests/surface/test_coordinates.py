"""Mean value and harmonic coordinates: partition of unity, linear precision, interpolation
of the cage, exact cases (triangles), an independent formula, and convergence."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia import TriMesh
from geodesia.surface.coordinates import (
    HarmonicCoordinates,
    as_cage,
    cage_contains,
    harmonic_coordinates,
    mean_value_coordinates,
    mean_value_coordinates_3d,
)


def star(n: int = 5, inner: float = 0.4) -> np.ndarray:
    """A non-convex star polygon with ``2 n`` vertices, counter-clockwise."""
    t = np.linspace(0, 2 * np.pi, 2 * n, endpoint=False)
    r = np.where(np.arange(2 * n) % 2 == 0, 1.0, inner)
    return np.stack([r * np.cos(t), r * np.sin(t)], axis=1)


C_SHAPE = np.array([[0, 0], [3, 0], [3, 1], [1, 1], [1, 2], [3, 2], [3, 3], [0, 3]], dtype=float)


def even_odd(cage: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Ray casting to +x (an independent point-in-polygon test)."""
    a, b = cage, np.roll(cage, -1, axis=0)
    inside = np.zeros(len(x), dtype=bool)
    for (ax, ay), (bx, by) in zip(a, b, strict=True):
        straddle = (ay > x[:, 1]) != (by > x[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            cross_x = ax + (x[:, 1] - ay) * (bx - ax) / (by - ay)
        inside ^= straddle & (x[:, 0] < cross_x)
    return inside


# ---- mean value coordinates --------------------------------------------------------------
@pytest.mark.parametrize("cage", [star(), C_SHAPE, star()[::-1], C_SHAPE[::-1]], ids=["star", "C", "star-cw", "C-cw"])
def test_mvc_partition_of_unity_and_linear_precision_inside_and_outside(cage: np.ndarray) -> None:
    rng = np.random.default_rng(1)
    lo, hi = cage.min(axis=0), cage.max(axis=0)
    x = np.vstack([rng.uniform(lo, hi, size=(2000, 2)), rng.uniform(lo - 3 * (hi - lo), hi + 3 * (hi - lo), size=(2000, 2))])
    inside = cage_contains(cage, x)
    assert 500 < inside.sum() < 3000  # both sides are exercised
    w = mean_value_coordinates(cage, x)
    assert np.abs(w.sum(axis=1) - 1).max() < 1e-12
    assert np.abs(w @ cage - x).max() < 1e-12
    # a linear function is reproduced: sum w_i f(c_i) = f(x)
    f = lambda p: 2.0 * p[:, 0] - 3.0 * p[:, 1] + 0.5
    assert np.abs(w @ f(cage) - f(x)).max() < 1e-11
    # negative weights exist inside a non-convex cage and outside: signed angles at work
    assert w[~inside].min() < 0


def test_mvc_matches_floaters_angle_formula_inside_a_convex_cage() -> None:
    cage = np.array([[0, 0], [2, 0], [3, 1.5], [1.5, 3], [-0.5, 1.5]])
    rng = np.random.default_rng(2)
    x = rng.uniform(0, 2, size=(500, 2))
    x = x[cage_contains(cage, x)]
    s = cage[None] - x[:, None]
    r = np.linalg.norm(s, axis=2)
    ang = np.arctan2(s[..., 1], s[..., 0])
    alpha = np.mod(np.roll(ang, -1, axis=1) - ang, 2 * np.pi)  # in (0, pi) inside a convex ccw polygon
    t = np.tan(alpha / 2)
    w = (np.roll(t, 1, axis=1) + t) / r
    w /= w.sum(axis=1, keepdims=True)
    got = mean_value_coordinates(cage, x)
    assert got.min() > 0  # positive inside a convex polygon
    np.testing.assert_allclose(got, w, rtol=0, atol=1e-13)


def test_mvc_interpolate_the_cage_vertices_and_edges() -> None:
    for cage in (star(), C_SHAPE, star()[::-1]):
        k = len(cage)
        assert np.array_equal(mean_value_coordinates(cage, cage), np.eye(k))
        rng = np.random.default_rng(3)
        e = rng.integers(0, k, 400)
        t = rng.uniform(0, 1, 400)
        t[:3] = [0.5, 1e-9, 1 - 1e-9]
        p = (1 - t)[:, None] * cage[e] + t[:, None] * cage[(e + 1) % k]
        w = mean_value_coordinates(cage, p)
        expected = np.zeros((400, k))
        expected[np.arange(400), e] = 1 - t
        expected[np.arange(400), (e + 1) % k] += t
        assert not np.isnan(w).any()
        assert np.abs(w - expected).max() < 1e-12


def test_mvc_of_a_triangle_are_the_barycentric_coordinates() -> None:
    tri = np.array([[0.0, 0.0], [4.0, 1.0], [1.0, 3.0]])
    rng = np.random.default_rng(4)
    x = rng.uniform(-3, 6, size=(300, 2))
    bary = np.linalg.solve(np.vstack([tri.T, np.ones(3)]), np.vstack([x.T, np.ones(len(x))])).T
    assert np.abs(mean_value_coordinates(tri, x) - bary).max() < 1e-12


def test_cage_contains_agrees_with_ray_casting_and_counts_the_boundary_as_inside() -> None:
    rng = np.random.default_rng(5)
    for cage in (star(), C_SHAPE, star()[::-1]):
        x = rng.uniform(cage.min(axis=0) - 0.5, cage.max(axis=0) + 0.5, size=(3000, 2))
        assert np.array_equal(cage_contains(cage, x), even_odd(cage, x))
        # points on the edges, some close to a vertex (rounding there is absolute, not
        # relative to the distance to the vertex), and far from the origin
        k = len(cage)
        e = rng.integers(0, k, 2000)
        t = np.concatenate([rng.uniform(0, 1, 1000), 10.0 ** rng.uniform(-9, -1, 500), 1 - 10.0 ** rng.uniform(-9, -1, 500)])
        for shift in (0.0, 500.0):
            c = cage + shift
            p = (1 - t)[:, None] * c[e] + t[:, None] * c[(e + 1) % k]
            assert cage_contains(c, np.vstack([c, p])).all()
            w = mean_value_coordinates(c, p)
            assert np.abs(w @ c - p).max() < 1e-12 * (1 + shift)


@pytest.mark.parametrize(
    ("cage", "message"),
    [
        ([[0, 0], [1, 0]], "cage: expected shape (k, 2) with k >= 3"),
        ([[0, 0], [1, 0], [np.nan, 1]], "cage: 1 vertex(es) are not finite"),
        ([[0, 0], [1, 0], [1, 0], [0, 1]], "cage: 1 zero-length edge(s), the first joins vertices 1 and 2"),
        ([[0, 0], [2, 0], [0, 2], [2, 2]], "cage: the polygon intersects itself (edges 1 and 3 cross)"),
        ([[0, 0], [2, 0], [1, 0], [1, 1]], "cage: the polygon intersects itself"),  # folds back along an edge
        ([[0, 0], [2, 0], [2, 2], [1, 0], [0, 2]], "cage: the polygon intersects itself"),  # a vertex on an edge
    ],
)
def test_bad_cages_raise_naming_cage(cage: object, message: str) -> None:
    with pytest.raises(ValueError, match=f"^{message}".replace("(", r"\(").replace(")", r"\)")):
        as_cage("cage", cage)
    with pytest.raises(ValueError, match="^cage: "):
        mean_value_coordinates(cage, [[0.1, 0.1]])


def test_bad_points_raise_naming_points() -> None:
    with pytest.raises(ValueError, match=r"^points: expected shape \(p, 2\)"):
        mean_value_coordinates(star(), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="^points: 1 point"):
        mean_value_coordinates(star(), [[0, 0], [np.inf, 0]])
    with pytest.raises(TypeError, match="^points: "):
        mean_value_coordinates(star(), [["a", "b"]])


# ---- harmonic coordinates ----------------------------------------------------------------
def inside_points(cage: np.ndarray, n: int = 2000, seed: int = 6) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = rng.uniform(cage.min(axis=0), cage.max(axis=0), size=(n, 2))
    return x[cage_contains(cage, x)]


@pytest.mark.parametrize("cage", [star(), C_SHAPE[::-1]], ids=["star", "C-cw"])
def test_harmonic_coordinates_are_non_negative_sum_to_one_and_reproduce_linear_functions(cage: np.ndarray) -> None:
    h = HarmonicCoordinates(cage, max_area=1e-3 * np.ptp(cage, axis=0).prod())
    x = np.vstack([inside_points(cage), cage, 0.5 * (cage + np.roll(cage, -1, axis=0))])
    w = h(x)
    # the discrete maximum principle: the constrained Delaunay triangulation makes the
    # cotangent weights of interior edges non-negative
    assert w.min() >= -1e-14
    assert np.abs(w.sum(axis=1) - 1).max() < 1e-12
    # linear precision is exact for P1 elements (a linear function is discrete-harmonic
    # for the cotangent Laplacian of a flat mesh): only rounding remains (measured 1.4e-15)
    assert np.abs(w @ cage - x).max() < 1e-12
    k = len(cage)
    assert np.abs(h(cage) - np.eye(k)).max() < 1e-12  # a delta at the vertices
    mid = h(0.5 * (cage + np.roll(cage, -1, axis=0)))
    assert np.abs(mid - 0.5 * (np.eye(k) + np.roll(np.eye(k), 1, axis=1))).max() < 1e-12  # linear on the edges


def test_harmonic_coordinates_of_a_triangle_are_the_barycentric_coordinates() -> None:
    tri = np.array([[0.0, 0.0], [4.0, 1.0], [1.0, 3.0]])
    x = inside_points(tri, 500)
    bary = np.linalg.solve(np.vstack([tri.T, np.ones(3)]), np.vstack([x.T, np.ones(len(x))])).T
    assert np.abs(harmonic_coordinates(tri, x, max_area=0.05) - bary).max() < 1e-12


def test_harmonic_coordinates_converge_as_max_area_shrinks() -> None:
    cage = star()
    x = inside_points(cage, 2000)
    reference = HarmonicCoordinates(cage, max_area=2.5e-5)(x)  # 37,746 vertices
    rms = [float(np.sqrt(np.mean((HarmonicCoordinates(cage, max_area=a)(x) - reference) ** 2))) for a in (6.4e-3, 1.6e-3, 4e-4)]
    # measured: 5.0e-3, 2.1e-3, 7.2e-4 (a ratio of 2.3 then 2.9 per halving of the mesh
    # size, tending to second order; the re-entrant corners slow the coarse levels)
    assert rms[0] < 1.5 * 5.0e-3
    assert rms[1] < rms[0] / 2 and rms[2] < rms[1] / 2.5


def test_harmonic_coordinates_check_their_arguments() -> None:
    h = HarmonicCoordinates(C_SHAPE, max_area=0.05)
    assert repr(h).startswith("HarmonicCoordinates(k=8, n_vertices=")
    assert np.array_equal(h.mesh.vertices[:8, :2], C_SHAPE)
    with pytest.raises(ValueError, match=r"^points: 2 point\(s\) lie outside the cage .* points\[1\] = \[2.0, 1.5\]"):
        h([[0.5, 0.5], [2.0, 1.5], [4.0, 0.0]])
    with pytest.raises(ValueError, match="^max_area: expected a number > 0"):
        HarmonicCoordinates(C_SHAPE, max_area=0)
    with pytest.raises(ValueError, match="^max_area: .* over 10\\*\\*7 triangles"):
        HarmonicCoordinates(C_SHAPE, max_area=1e-9)
    with pytest.raises(ValueError, match="^min_angle: "):
        HarmonicCoordinates(C_SHAPE, min_angle=40)
    with pytest.raises(ValueError, match="^cage: the polygon intersects itself"):
        HarmonicCoordinates([[0, 0], [2, 0], [0, 2], [2, 2]])


# ---- 3-D mean value coordinates ----------------------------------------------------------
def dented_ball() -> TriMesh:
    """An icosphere with a third of its vertices pulled in to radius 0.55 (non-convex)."""
    base = TriMesh.icosphere(1)
    v = base.vertices.copy()
    v[::3] *= 0.55
    return TriMesh(v, base.faces)


def test_mvc3d_partition_of_unity_and_linear_precision() -> None:
    cage = dented_ball()
    rng = np.random.default_rng(7)
    d = rng.normal(size=(3000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    inside = 0.5 * d * rng.uniform(0, 1, (3000, 1)) ** (1 / 3)  # inside the smallest radius (0.55 at the dents)
    w = mean_value_coordinates_3d(cage, inside)
    assert np.abs(w.sum(axis=1) - 1).max() < 1e-13
    assert np.abs(w @ cage.vertices - inside).max() < 1e-12  # measured 6.2e-13
    # outside, the closed form loses digits with the distance (faces seen at small solid
    # angles, or edge-on, cancel): measured 1.3e-11 at 1.5 radii
    outside = 1.5 * d[:1000]
    w = mean_value_coordinates_3d(cage, outside)
    assert np.abs(w.sum(axis=1) - 1).max() < 1e-13
    assert np.abs(w @ cage.vertices - outside).max() < 1.5 * 1.3e-11


def test_mvc3d_interpolate_the_cage() -> None:
    cage = dented_ball()
    v, f = cage.vertices, cage.faces
    assert np.array_equal(mean_value_coordinates_3d(cage, v), np.eye(len(v)))
    rng = np.random.default_rng(8)
    bary, face = rng.dirichlet([1, 1, 1], 300), rng.integers(0, len(f), 300)
    w = mean_value_coordinates_3d(cage, np.einsum("pi,pid->pd", bary, v[f[face]]))
    expected = np.zeros_like(w)
    np.add.at(expected, (np.arange(300)[:, None], f[face]), bary)
    assert np.abs(w - expected).max() < 1e-12  # the face's barycentric coordinates
    e, t = cage.edges[rng.integers(0, len(cage.edges), 300)], rng.uniform(0, 1, 300)
    w = mean_value_coordinates_3d(cage, (1 - t)[:, None] * v[e[:, 0]] + t[:, None] * v[e[:, 1]])
    expected = np.zeros_like(w)
    expected[np.arange(300), e[:, 0]], expected[np.arange(300), e[:, 1]] = 1 - t, t
    assert np.abs(w - expected).max() < 1e-12  # linear on the edges


def test_mvc3d_checks_its_cage() -> None:
    disk = TriMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    with pytest.raises(ValueError, match="^cage: a 3-D cage must be a closed, consistently oriented triangle mesh"):
        mean_value_coordinates_3d(disk, [[0.1, 0.1, 0.1]])
    with pytest.raises(TypeError, match="^cage: expected a geodesia.TriMesh"):
        mean_value_coordinates_3d(np.zeros((4, 3)), [[0.1, 0.1, 0.1]])
    with pytest.raises(ValueError, match=r"^points: expected shape \(p, 3\)"):
        mean_value_coordinates_3d(dented_ball(), [[0.1, 0.1]])
