"""Image meshes: farthest-point samples from the corners, geodesic Delaunay conformed to the
square, flips, the ImageMesh result, and the JPEG2000 comparison."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia.meshing import (
    ImageMesh,
    cartoon_image,
    compare_jpeg2000,
    image_metric,
    image_samples,
    jpeg2000_roundtrip,
    l2_flips,
    mesh_image,
    psnr,
    ssim,
    tv_flips,
)
from geodesia.meshing.raster import signed_areas
from geodesia.meshing.triangulate import delaunay_faces


@pytest.fixture(scope="module")
def cartoon() -> np.ndarray:
    return cartoon_image(48, seed=6)


def test_samples_start_at_the_corners_and_prefixes_are_samplings():
    s = image_samples(np.ones((20, 30)), 12)
    assert s.points[:4].tolist() == [[0, 0], [0, 29], [19, 0], [19, 29]]
    assert np.all(np.diff(s.radii[3:]) <= 1e-12)  # covering radii never grow
    assert len({tuple(p) for p in s.points.tolist()}) == 12


def test_anisotropic_samples_crowd_across_an_edge():
    img = np.zeros((40, 40))
    img[:, 20:] = 200.0
    s = image_samples(image_metric(img, 80), 80)
    near = np.abs(s.points[:, 1] - 19.5) < 4
    assert near.mean() > 2 * 8 / 40  # a band of 8 columns of 40 holds over twice its share (measured 2.7x)


@pytest.mark.parametrize("connectivity", ["geodesic", "delaunay"])
def test_meshes_cover_the_square_exactly(cartoon, connectivity):
    m = mesh_image(cartoon, 90, connectivity=connectivity)
    assert m.n_vertices == 90 and m.raster.covered
    assert (signed_areas(m.points, m.faces) > 0).all()
    assert signed_areas(m.points, m.faces).sum() / 2 == pytest.approx(47 * 47)
    assert m.mesh.n_faces == m.n_faces  # a valid manifold TriMesh


def test_geodesic_connectivity_and_optimisation_do_not_lose(cartoon):
    plain = mesh_image(cartoon, 90, connectivity="delaunay").psnr(cartoon)
    geo = mesh_image(cartoon, 90).psnr(cartoon)
    opt = mesh_image(cartoon, 90, optimize=2).psnr(cartoon)
    assert geo > plain - 0.5 and opt >= geo  # opt keeps a round only when the error falls


def test_p0_is_worse_than_p1_and_renders_face_means(cartoon):
    p1 = mesh_image(cartoon, 90)
    p0 = mesh_image(cartoon, 90, approximation="P0")
    assert p0.kind == "P0" and p0.values.shape == (p0.n_faces,)
    assert p0.psnr(cartoon) < p1.psnr(cartoon)


def test_image_mesh_result(cartoon):
    m = mesh_image(cartoon, 40)
    assert repr(m) == f"ImageMesh(40 vertices, {m.n_faces} triangles on 48x48, P1)"
    lifted = m.lift(0.1)
    assert lifted.n_vertices == 40 and np.allclose(lifted.vertices[:, 2], 0.1 * m.values)
    assert m.render((95, 95)).shape == (95, 95) and not np.isnan(m.render((95, 95))).any()
    with pytest.raises(ValueError, match="values"):
        ImageMesh(m.points, m.faces, m.values[:-1], m.shape)
    with pytest.raises(ValueError, match="lift"):
        mesh_image(cartoon, 40, approximation="P0").lift()


def test_flips_keep_a_valid_triangulation_and_lower_their_energy(cartoon):
    rng = np.random.default_rng(2)
    pts = np.vstack([[[0, 0], [0, 47], [47, 0], [47, 47]], rng.integers(1, 47, (60, 2))]).astype(float)
    pts = np.unique(pts, axis=0)
    faces = delaunay_faces(pts)
    values = rng.uniform(0, 255, len(pts))
    for new in (tv_flips(pts, faces, values), l2_flips(pts, faces, values, cartoon)):
        assert (signed_areas(pts, new) > 0).all()
        assert signed_areas(pts, new).sum() == pytest.approx(signed_areas(pts, faces).sum())
    from geodesia.meshing.raster import rasterize, render_p1

    before = psnr(render_p1(rasterize(pts, faces, cartoon.shape), values), cartoon)
    after = psnr(render_p1(rasterize(pts, l2_flips(pts, faces, values, cartoon), cartoon.shape), values), cartoon)
    assert after >= before


def test_ssim_matches_scikit_image():
    metrics = pytest.importorskip("skimage.metrics")
    rng = np.random.default_rng(3)
    a = cartoon_image(64, seed=1)
    b = np.clip(a + rng.normal(0, 12, a.shape), 0, 255)
    ref = metrics.structural_similarity(a, b, data_range=255.0, gaussian_weights=True, sigma=1.5,
                                        use_sample_covariance=False)  # fmt: skip
    assert ssim(a, b) == pytest.approx(ref, abs=0.01)


def test_jpeg2000_rate_is_counted_on_the_raw_codestream(cartoon):
    data, back = jpeg2000_roundtrip(cartoon, 1.0)
    assert data[:2] == b"\xff\x4f" and back.shape == cartoon.shape
    assert 8 * len(data) / cartoon.size <= 1.0 * 1.1


def test_compare_jpeg2000_table_and_plot(tmp_path):
    pytest.importorskip("matplotlib")
    img = cartoon_image(64, seed=7)
    rd = compare_jpeg2000(img, [0.3], name="cartoon", plot=tmp_path / "rd.png")
    row = rd.rows[0]
    assert abs(row["mesh_bpp"] - 0.3) <= 0.02 * 0.3 and row["mesh_vertices"] > 4
    assert 0 < row["mesh_ssim"] <= 1 and 0 < row["j2k_ssim"] <= 1
    assert (tmp_path / "rd.png").stat().st_size > 1000
    assert "| 0.3 |" in rd.table() and repr(rd).startswith("RateDistortion('cartoon'")


def test_mesh_domain_keeps_the_contour_and_compares_with_triangle():
    from geodesia.meshing import mesh_domain, triangle_quality, triangle_reference

    r, c = np.mgrid[:96, :96]
    mask = (np.hypot(r - 48, c - 48) < 40) & ~(np.hypot(r - 40, c - 55) < 12)  # a disk with a hole
    m = mesh_domain(mask, size=6.0)
    area = np.abs(signed_areas(m.points, m.faces)).sum() / 2
    assert area == pytest.approx(mask.sum(), rel=0.04)  # the shape, hole left out (pixel vs polygon)
    assert m.min_angle > 21 and m.mean_radius_ratio > 0.85  # measured 31.5 deg, 0.892 (Triangle q30: 31.6, 0.890)
    ref = triangle_reference(mask, 6.0, len(m.points))
    assert abs(len(ref.points) - len(m.points)) <= 0.02 * len(m.points) + 2
    assert ref.min_angle >= 30 - 1e-6  # Triangle's guarantee: it wins on the smallest angle
    assert ref.mean_radius_ratio > 0.85  # measured 0.890 (and 31.6 deg)
    ang, _ = triangle_quality(m.points, m.faces)
    assert ang.min() == pytest.approx(m.min_angle) and repr(m).startswith("DomainMesh(")
    with pytest.raises(ValueError, match="mask"):
        mesh_domain(np.zeros((8, 8), dtype=bool))
