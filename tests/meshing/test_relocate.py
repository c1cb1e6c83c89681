"""Vertex relocation: exact star gains, independent moves, and what the moves buy the
image meshes and the codec."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia.meshing import cartoon_image, compress, decompress, image_metric, image_samples, mesh_image, psnr
from geodesia.meshing.raster import delaunay_faces, fit_p1, rasterize, signed_areas
from geodesia.meshing.relocate import grid_moves, move_gains, relocate_vertices, star_independent
from geodesia.meshing.triangulate import fixed_connectivity


@pytest.fixture(scope="module")
def cartoon() -> np.ndarray:
    return cartoon_image(48, seed=6)


@pytest.fixture(scope="module")
def mesh(cartoon: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    pts = image_samples(image_metric(cartoon, 70), 70).points.astype(np.float64)
    faces = delaunay_faces(pts)
    return pts, faces, fit_p1(rasterize(pts, faces, cartoon.shape), cartoon)


def _error_with_refit(pts: np.ndarray, faces: np.ndarray, values: np.ndarray, image: np.ndarray, i: int) -> float:
    """The squared error with vertex i's value refitted, the others held (1-D least squares)."""
    a = rasterize(pts, faces, image.shape).matrix()
    col = a[:, i].toarray().ravel()
    rest = a @ values - col * values[i] - image.ravel()
    vi = -(col @ rest) / (col @ col)
    return float(np.sum((rest + col * vi) ** 2))


def test_star_gains_are_the_exact_change_of_the_error(cartoon, mesh):
    pts, faces, values = mesh
    moves = grid_moves()
    best, gain = move_gains(pts, faces, values, cartoon, moves)
    movers = np.flatnonzero(gain > 0)
    assert len(movers) > 10
    for i in movers[:: max(1, len(movers) // 8)]:
        moved = pts.copy()
        moved[i] += moves[best[i]]
        before = _error_with_refit(pts, faces, values, cartoon, i)
        after = _error_with_refit(moved, faces, values, cartoon, i)
        assert before - after == pytest.approx(gain[i], rel=1e-9, abs=1e-6)


def test_moves_keep_the_triangulation_the_border_and_the_corners(cartoon, mesh):
    pts, faces, values = mesh
    moves = grid_moves()
    best, gain = move_gains(pts, faces, values, cartoon, moves)
    assert (gain >= 0).all() and (best[gain == 0] == 0).all() and (gain[:4] == 0).all()  # corners stay
    chosen = star_independent(gain, faces)
    assert chosen.any() and (gain[chosen] > 0).all()
    assert (chosen[faces].sum(axis=1) <= 1).all()  # no triangle holds two movers
    moved = pts.copy()
    moved[chosen] += moves[best[chosen]]
    assert (signed_areas(moved, faces) > 0).all()
    h, w = cartoon.shape
    for side, col, limit in ((0, 0, 0), (0, 0, h - 1), (1, 1, 0), (1, 1, w - 1)):
        on = pts[:, side] == limit
        assert (moved[on, side] == limit).all()  # border vertices slide along their side
    assert len({tuple(p) for p in moved.tolist()}) == len(moved)


def test_relocation_lowers_the_error_and_reports_it(cartoon, mesh):
    pts, faces, _ = mesh
    evaluate = fixed_connectivity(cartoon)
    start = evaluate(pts, faces)
    r = relocate_vertices(pts, cartoon, evaluate, state=start, rounds=6)
    assert 0 < r.rounds <= 6 and r.moved > 0
    assert r.state.error < 0.8 * start.error  # measured 0.52
    a = rasterize(r.points, r.state.faces, cartoon.shape).matrix()
    assert r.state.error == pytest.approx(float(np.sum((a @ r.state.values - cartoon.ravel()) ** 2)), rel=1e-9)
    assert np.array_equal(r.points, np.round(r.points)) and (signed_areas(r.points, r.state.faces) > 0).all()
    assert repr(r).startswith("Relocation(70 vertices, ")
    assert relocate_vertices(pts, cartoon, evaluate, rounds=0).rounds == 0


def test_relocation_reports_progress_and_stops_when_told(cartoon, mesh):
    pts, _, _ = mesh
    evaluate = fixed_connectivity(cartoon)
    seen: list[float] = []
    r = relocate_vertices(pts, cartoon, evaluate, rounds=4, progress=seen.append)
    assert seen == [(k + 1) / 4 for k in range(r.rounds)] and seen

    class Stop(Exception):
        pass

    def stop(fraction: float) -> None:
        raise Stop

    with pytest.raises(Stop):  # a GUI's cancel
        mesh_image(cartoon, 60, optimize=5, progress=stop)


def test_mesh_optimisation_gains_measured(cartoon):
    plain = mesh_image(cartoon, 90).psnr(cartoon)
    two = mesh_image(cartoon, 90, optimize=2).psnr(cartoon)
    ten = mesh_image(cartoon, 90, optimize=10)
    assert ten.raster.covered and (signed_areas(ten.points, ten.faces) > 0).all()
    # measured 28.01 / 32.31 / 34.67 dB
    assert two > plain + 2.9 and ten.psnr(cartoon) > two + 1.5


def test_relocation_in_the_codec_keeps_the_rate(cartoon):
    img = np.round(cartoon).astype(np.uint8)
    plain, moved = compress(img, 0.3, optimize=0), compress(img, 0.3)
    for data in (plain, moved):
        assert abs(8 * len(data) / img.size - 0.3) <= 0.02 * 0.3
    assert psnr(decompress(moved), img) > psnr(decompress(plain), img) + 2.0  # measured +3.3 dB


def test_bad_arguments(cartoon, mesh):
    pts, _, _ = mesh
    evaluate = fixed_connectivity(cartoon)
    with pytest.raises(ValueError, match="points"):
        relocate_vertices(pts + 0.5, cartoon, evaluate)
    with pytest.raises(ValueError, match="image"):
        relocate_vertices(pts, cartoon[0], evaluate)
    with pytest.raises(ValueError, match="rounds"):
        relocate_vertices(pts, cartoon, evaluate, rounds=-1)
    with pytest.raises(ValueError, match="steps"):
        relocate_vertices(pts, cartoon, evaluate, steps=(0,))
    with pytest.raises(ValueError, match="min_fraction"):
        relocate_vertices(pts, cartoon, evaluate, min_fraction=0.0)
    with pytest.raises(ValueError, match="grid points"):  # the core checks its inputs too
        move_gains(pts + [0, 900], delaunay_faces(pts), np.zeros(len(pts)), cartoon, grid_moves())
    with pytest.raises(ValueError, match="optimize"):
        compress(np.zeros((8, 8), np.uint8), 0.5, optimize=-2)
