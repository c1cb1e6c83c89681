"""Rasterization, checkerboard pictures and geometry images of parameterizations."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia import TriMesh
from geodesia.surface.parameterization import parameterize
from geodesia.surface.texture import (
    checker_pattern,
    checkerboard,
    geometry_image,
    rasterize,
)
from tests.surface.cases import flat_disk, hemisphere


def test_rasterize_covers_a_split_square_once_and_interpolates_exactly():
    pts = np.array([[0.0, 0.0], [8.0, 0.0], [8.0, 6.0], [0.0, 6.0]])
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    face, bary = rasterize(pts, faces, (6, 8))
    assert (face >= 0).all()
    rows, cols = np.mgrid[0:6, 0:8]
    centre = np.einsum("hwk,hwkd->hwd", bary, pts[faces[face]])
    np.testing.assert_allclose(centre, np.stack([cols + 0.5, rows + 0.5], axis=-1), atol=1e-12)
    np.testing.assert_allclose(bary.sum(axis=2), 1.0)
    face, _ = rasterize(pts + [10.0, 0.0], faces, (6, 8))  # off the picture
    assert (face == -1).all()


def test_rasterize_keeps_the_nearest_face():
    pts = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])
    faces = np.array([[0, 1, 2], [3, 4, 5]])  # the same triangle twice
    near_first, _ = rasterize(pts, faces, (10, 10), depth=np.array([0.0, 0, 0, 1, 1, 1]))
    near_last, _ = rasterize(pts, faces, (10, 10), depth=np.array([1.0, 1, 1, 0, 0, 0]))
    covered = near_first >= 0
    assert covered.sum() == 55
    assert (near_first[covered] == 0).all() and (near_last[covered] == 1).all()
    tilted, _ = rasterize(pts, faces, (10, 10), depth=np.array([0.0, 2, 0, 1, 1, 1]))  # they cross at x = 5
    assert tilted[0, 2] == 0 and tilted[0, 7] == 1
    with pytest.raises(ValueError, match="^depth"):
        rasterize(pts, faces, (10, 10), depth=np.zeros(3))
    with pytest.raises(ValueError, match="^points"):
        rasterize(np.zeros((4, 3)), faces, (10, 10))
    with pytest.raises(ValueError, match="^shape"):
        rasterize(pts, faces, (0, 10))


def test_geometry_image_of_a_flat_disk_is_the_sampled_plane():
    mesh = flat_disk()
    size = 48
    g = geometry_image(mesh, mesh.vertices[:, :2], size)
    inside = ~np.isnan(g[..., 0])
    rows, cols = np.mgrid[0:size, 0:size]
    expected = np.stack([-1 + 2 * (cols + 0.5) / size, 1 - 2 * (rows + 0.5) / size], axis=-1)
    np.testing.assert_allclose(g[inside][:, :2], expected[inside], atol=1e-12)
    np.testing.assert_allclose(g[inside][:, 2], 0.0)
    assert np.isnan(g[~inside]).all()
    area = inside.mean() * 4.0  # the uv square is [-1, 1]^2
    assert abs(area - mesh.face_areas.sum()) < 4 * 2 * np.pi / size  # up to the pixels along the rim


def test_geometry_image_of_the_hemisphere_lies_on_its_faces():
    mesh = hemisphere()
    p = parameterize(mesh)
    g = geometry_image(mesh, p.uv, 64)
    inside = ~np.isnan(g[..., 0])
    r = np.linalg.norm(g[inside], axis=1)
    assert inside.mean() > 0.5
    assert r.max() <= 1 + 1e-12 and r.min() > 0.95  # chords of the unit sphere's icosphere
    assert g[inside][:, 2].min() > -0.02


def test_checkerboard_of_a_flat_square_seen_face_on():
    mesh = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    rgb = checkerboard(mesh, mesh.vertices[:, :2], size=100, squares=4, colors=((255, 255, 255), (0, 0, 0)), background=(0, 0, 255))
    dark = (rgb == 0).all(axis=2).sum()
    light = (rgb == 255).all(axis=2).sum()
    blue = ((rgb[..., 2] == 255) & (rgb[..., 0] == 0)).sum()
    assert dark + light + blue == 100 * 100
    assert abs(dark - light) <= 0.02 * (dark + light) and blue > 0
    again = checkerboard(mesh, mesh.vertices[:, :2], size=100, squares=4, colors=((255, 255, 255), (0, 0, 0)), background=(0, 0, 255))
    np.testing.assert_array_equal(rgb, again)


def test_checkerboard_of_a_curved_surface_is_shaded_and_checks_its_arguments():
    mesh = hemisphere()
    uv = parameterize(mesh).uv
    rgb = checkerboard(mesh, uv, size=96)  # along -z, from above the cap: a disk
    covered = ~(rgb == 255).all(axis=2)
    assert 0.6 < covered.mean() < 0.8  # pi / 4 of the picture, less the margin
    assert len(np.unique(rgb[covered].reshape(-1, 3), axis=0)) > 20  # shading varies
    with pytest.raises(ValueError, match="^uv"):
        checkerboard(mesh, uv[:-1])
    with pytest.raises(ValueError, match="^size"):
        checkerboard(mesh, uv, size=2)
    with pytest.raises(ValueError, match="^squares"):
        checker_pattern(uv, squares=0)
    with pytest.raises(ValueError, match="^uv: all points coincide"):
        geometry_image(mesh, np.zeros_like(uv))
    assert checker_pattern([[0.1, 0.1], [0.6, 0.1], [0.6, 0.6]], squares=2).tolist() == [0, 1, 0]
