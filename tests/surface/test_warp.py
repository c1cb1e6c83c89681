"""Cage warps: the identity, affine moves (reproduced exactly), interpolation of the cage,
and images with known answers (integer shifts, a linear ramp, a scaled disc)."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia import TriMesh
from geodesia.surface.coordinates import cage_contains
from geodesia.surface.warp import warp_image, warp_mesh, warp_points

STAR = np.array(
    [[np.cos(t) * (1.0 if i % 2 == 0 else 0.45), np.sin(t) * (1.0 if i % 2 == 0 else 0.45)]
     for i, t in enumerate(np.linspace(0, 2 * np.pi, 10, endpoint=False))]
)  # fmt: skip
AFFINE = np.array([[1.3, -0.4], [0.25, 0.8]]), np.array([2.0, -1.0])
METHODS = ["mean_value", "harmonic"]


def pixels(shape: tuple[int, int]) -> np.ndarray:
    r, c = np.mgrid[: shape[0], : shape[1]]
    return np.stack([r.ravel(), c.ravel()], axis=1).astype(float)


@pytest.mark.parametrize("method", METHODS)
def test_identity_cage_is_the_identity_warp(method: str) -> None:
    rng = np.random.default_rng(0)
    x = rng.uniform(-0.9, 0.9, size=(3000, 2))
    if method == "harmonic":
        x = x[cage_contains(STAR, x)]
    assert np.abs(warp_points(x, STAR, STAR, method=method, max_area=2e-3) - x).max() < 1e-12


@pytest.mark.parametrize("method", METHODS)
def test_affine_cage_move_is_the_affine_map(method: str) -> None:
    A, t = AFFINE
    rng = np.random.default_rng(1)
    x = rng.uniform(-3, 3, size=(3000, 2)) if method == "mean_value" else rng.uniform(-1, 1, size=(3000, 2))
    if method == "harmonic":
        x = x[cage_contains(STAR, x)]  # harmonic coordinates live inside the cage
    got = warp_points(x, STAR, STAR @ A.T + t, method=method, max_area=2e-3)
    assert np.abs(got - (x @ A.T + t)).max() < 1e-12


def test_cage_vertices_and_edges_follow_the_new_cage() -> None:
    rng = np.random.default_rng(2)
    new = STAR + rng.normal(scale=0.2, size=STAR.shape)  # a non-affine move
    k = len(STAR)
    t = rng.uniform(0, 1, 200)
    e = rng.integers(0, k, 200)
    on_edges = (1 - t)[:, None] * STAR[e] + t[:, None] * STAR[(e + 1) % k]
    for method in METHODS:
        assert np.abs(warp_points(STAR, STAR, new, method=method, max_area=2e-3) - new).max() < 1e-12
        expected = (1 - t)[:, None] * new[e] + t[:, None] * new[(e + 1) % k]
        assert np.abs(warp_points(on_edges, STAR, new, method=method, max_area=2e-3) - expected).max() < 1e-12


def test_warp_mesh_moves_the_first_two_coordinates_and_keeps_the_faces() -> None:
    g = np.linspace(-0.3, 0.3, 7)
    yy, xx = np.meshgrid(g, g, indexing="ij")
    v = np.stack([xx.ravel(), yy.ravel(), 0.1 * xx.ravel() ** 2], axis=1)  # a height field over the plane
    idx = np.arange(49).reshape(7, 7)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    mesh = TriMesh(v, np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)]))
    A, t = AFFINE
    for method in METHODS:
        moved = warp_mesh(mesh, STAR, STAR @ A.T + t, method=method, max_area=2e-3)
        assert isinstance(moved, TriMesh) and np.array_equal(moved.faces, mesh.faces)
        assert np.abs(moved.vertices[:, :2] - (v[:, :2] @ A.T + t)).max() < 1e-12
        assert np.array_equal(moved.vertices[:, 2], v[:, 2])
    flat = warp_mesh(v[:, :2], STAR, STAR + [1.0, 2.0])
    assert isinstance(flat, np.ndarray) and flat.shape == (49, 2)
    assert np.abs(flat - (v[:, :2] + [1.0, 2.0])).max() < 1e-12
    with pytest.raises(ValueError, match=r"^mesh: expected a TriMesh or vertices of shape \(n, 2\) or \(n, 3\)"):
        warp_mesh(np.zeros((4, 4)), STAR, STAR)


def test_warp_mesh_with_a_3d_cage_follows_an_affine_move_of_the_cage() -> None:
    ball = TriMesh.icosphere(2)
    cage = TriMesh.icosphere(1, radius=1.6)  # a coarse closed cage around the ball
    A, t = np.array([[1.2, 0.3, 0.0], [-0.2, 0.9, 0.4], [0.1, 0.0, 1.5]]), np.array([1.0, -2.0, 0.5])
    moved = warp_mesh(ball, cage, cage.vertices @ A.T + t)
    assert isinstance(moved, TriMesh) and np.array_equal(moved.faces, ball.faces)
    assert np.abs(moved.vertices - (ball.vertices @ A.T + t)).max() < 1e-12
    with pytest.raises(ValueError, match="^method: a 3-D cage .* 'mean_value' coordinates only"):
        warp_mesh(ball, cage, cage.vertices, method="harmonic")
    with pytest.raises(ValueError, match=r"^new_cage: expected finite positions of shape \(42, 3\)"):
        warp_mesh(ball, cage, cage.vertices[:, :2])
    with pytest.raises(ValueError, match="^mesh: a 3-D cage needs 3-D vertices"):
        warp_mesh(np.zeros((5, 2)), cage, cage.vertices)


# ---- images ------------------------------------------------------------------------------
def image_cage(h: int, w: int) -> np.ndarray:
    """A non-convex cage over an image, (row, col) pixel coordinates."""
    return np.array([[2, 2], [2, w - 3], [h // 2, w // 2], [h - 3, w - 3], [h - 3, 2]], dtype=float)


@pytest.mark.parametrize("method", METHODS)
def test_identity_cage_leaves_the_image_inside_and_fills_outside(method: str) -> None:
    rng = np.random.default_rng(3)
    image = rng.random((40, 50))
    cage = image_cage(40, 50)
    out = warp_image(image, cage, cage, method=method, fill=-1.0)
    inside = cage_contains(cage, pixels((40, 50))).reshape(40, 50)
    assert np.abs(out - image)[inside].max() < 1e-10
    assert np.all(out[~inside] == -1.0)
    rgb = rng.integers(0, 256, size=(40, 50, 3), dtype=np.uint8)
    out = warp_image(rgb, cage, cage, method=method)
    assert out.dtype == np.uint8 and np.array_equal(out[inside], rgb[inside]) and not out[~inside].any()


@pytest.mark.parametrize("order", [0, 1, 3])
def test_integer_shift_of_the_cage_shifts_the_image(order: int) -> None:
    rng = np.random.default_rng(4)
    image = rng.integers(0, 256, size=(48, 40), dtype=np.uint8)
    cage = image_cage(32, 30)
    out = warp_image(image, cage, cage + [5, 7], order=order)
    q = pixels((48, 40))
    inside = cage_contains(cage + [5, 7], q).reshape(48, 40)
    r, c = np.nonzero(inside)
    assert np.array_equal(out[r, c], image[r - 5, c - 7])
    assert not out[~inside].any()


@pytest.mark.parametrize("method", METHODS)
def test_affine_cage_move_maps_a_linear_ramp_exactly(method: str) -> None:
    # bilinear interpolation reproduces a linear image, and the coordinates reproduce
    # the affine map: the warped ramp is the ramp composed with the inverse map
    h, w = 60, 70
    ramp = lambda p: 0.3 * p[:, 0] + 0.7 * p[:, 1] + 5.0
    image = ramp(pixels((h, w))).reshape(h, w)
    A, t = np.array([[0.8, 0.2], [-0.15, 0.9]]), np.array([4.0, 3.0])
    cage = image_cage(48, 52)
    new = cage @ A.T + t
    out = warp_image(image, cage, new, method=method, fill=np.nan)
    q = pixels((h, w))
    inside = cage_contains(new, q)
    src = np.linalg.solve(A, (q[inside] - t).T).T
    assert src.min() >= 0 and (src.max(axis=0) <= [h - 1, w - 1]).all()
    assert np.abs(out.reshape(-1)[inside] - ramp(src)).max() < 1e-9
    assert np.isnan(out.reshape(-1)[~inside]).all()


def test_scaling_the_cage_scales_a_disc() -> None:
    h = w = 81
    q = pixels((h, w))
    centre = np.array([40.0, 40.0])
    disc = (np.linalg.norm(q - centre, axis=1) <= 10).reshape(h, w).astype(np.uint8)
    square = np.array([[25, 25], [25, 55], [55, 55], [55, 25]], dtype=float)
    out = warp_image(disc, square, centre + 2.5 * (square - centre), order=0)
    dist = np.linalg.norm(q - centre, axis=1).reshape(h, w)
    # radius 10 -> 25; nearest-pixel sampling moves a source by up to 0.71 pixel, 1.8 on the output
    assert out[dist <= 25 - 1.8].all() and not out[dist >= 25 + 1.8].any()
    assert abs(int(out.sum()) - np.pi * 25**2) < 2 * np.pi * 25 * 0.5


def test_bad_arguments_raise_naming_them() -> None:
    image = np.zeros((10, 10))
    cage = image_cage(10, 10)
    with pytest.raises(ValueError, match=r"^cage: expected shape \(4, 2\)"):
        warp_image(image, cage, [[1, 1], [1, 8], [8, 8], [8, 1]])
    with pytest.raises(ValueError, match=r"^new_cage: the polygon intersects itself"):
        warp_image(image, cage, cage[[0, 3, 1, 4, 2]])
    with pytest.raises(ValueError, match=r"^new_cage: expected shape \(10, 2\)"):
        warp_points([[0.0, 0.0]], STAR, STAR[:4])
    with pytest.raises(ValueError, match=r"^image: expected shape \(H, W\) or \(H, W, C\)"):
        warp_image(np.zeros(10), cage, cage)
    with pytest.raises(ValueError, match="^order: "):
        warp_image(image, cage, cage, order=7)
    with pytest.raises(ValueError, match="^method: expected 'mean_value' or 'harmonic'"):
        warp_points([[0.0, 0.0]], STAR, STAR, method="green")
    with pytest.raises(ValueError, match="^points: 1 point"):
        warp_points([[0.0, 0.0], [2.0, 2.0]], STAR, STAR, method="harmonic")
    with pytest.raises(ValueError, match="^new_cage: positions must be finite"):
        warp_points([[0.0, 0.0]], STAR, np.full_like(STAR, np.nan))
