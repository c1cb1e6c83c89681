"""The core's scanline rasteriser (src/cpp/raster.hpp) against the vectorised numpy code it
replaced (kept here as the reference): the same pixels, owners, barycentric coordinates and
per-triangle errors, to the bit."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia import _core
from geodesia.meshing.flips import edge_table, l2_gains
from geodesia.meshing.raster import barycentric, rasterize, scan_pixels
from geodesia.meshing.triangulate import delaunay_faces


def _scan_reference(points: np.ndarray, faces: np.ndarray, shape: tuple[int, int]) -> tuple:
    h, w = shape
    t = points[faces]
    order = np.argsort(t[:, :, 0], axis=1, kind="stable")
    s = np.take_along_axis(t, order[:, :, None], axis=1)
    area = np.abs((s[:, 1, 0] - s[:, 0, 0]) * (s[:, 2, 1] - s[:, 0, 1]) - (s[:, 1, 1] - s[:, 0, 1]) * (s[:, 2, 0] - s[:, 0, 0]))
    eps = 1e-9
    r_lo = np.clip(np.ceil(s[:, 0, 0] - eps), 0, h - 1).astype(np.int64)
    r_hi = np.clip(np.floor(s[:, 2, 0] + eps), 0, h - 1).astype(np.int64)
    nrows = np.where(area > 0, np.maximum(r_hi - r_lo + 1, 0), 0)
    tid = np.repeat(np.arange(len(faces)), nrows)
    row = r_lo[tid] + np.arange(int(nrows.sum())) - np.repeat(np.cumsum(nrows) - nrows, nrows)
    v = s[tid]
    y = row.astype(np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_long = v[:, 0, 1] + (y - v[:, 0, 0]) * (v[:, 2, 1] - v[:, 0, 1]) / (v[:, 2, 0] - v[:, 0, 0])
        upper = (y <= v[:, 1, 0]) & (v[:, 1, 0] > v[:, 0, 0])
        x_up = v[:, 0, 1] + (y - v[:, 0, 0]) * (v[:, 1, 1] - v[:, 0, 1]) / (v[:, 1, 0] - v[:, 0, 0])
        x_dn = v[:, 1, 1] + (y - v[:, 1, 0]) * (v[:, 2, 1] - v[:, 1, 1]) / (v[:, 2, 0] - v[:, 1, 0])
    x_short = np.where(upper, x_up, x_dn)
    ok = np.isfinite(x_long) & np.isfinite(x_short)
    with np.errstate(invalid="ignore"):
        c_lo = np.clip(np.ceil(np.minimum(x_long, x_short) - eps), 0, w - 1)
        c_hi = np.clip(np.floor(np.maximum(x_long, x_short) + eps), 0, w - 1)
    c_lo, c_hi = np.where(ok, c_lo, 0).astype(np.int64), np.where(ok, c_hi, -1).astype(np.int64)
    ncols = np.maximum(c_hi - c_lo + 1, 0)
    seg = np.repeat(np.arange(len(row)), ncols)
    col = c_lo[seg] + np.arange(int(ncols.sum())) - np.repeat(np.cumsum(ncols) - ncols, ncols)
    fid, rr = tid[seg], row[seg]
    return rr * w + col, fid, barycentric(t[fid], rr.astype(np.float64), col.astype(np.float64))


def _meshes() -> list[tuple[np.ndarray, np.ndarray, tuple[int, int]]]:
    rng = np.random.default_rng(7)
    out = []
    for trial in range(6):
        h, w = (int(s) for s in rng.integers(5, 60, 2))
        corners = [[0, 0], [0, w - 1], [h - 1, 0], [h - 1, w - 1]]
        inner = np.c_[rng.integers(0, h, 80), rng.integers(0, w, 80)].astype(float)
        if trial % 2:  # off-grid vertices
            inner = np.clip(inner + rng.uniform(-0.5, 0.5, inner.shape), 0, [h - 1, w - 1])
        pts = np.unique(np.vstack([corners, inner]), axis=0)
        faces = delaunay_faces(pts)
        if trial == 5:  # both orientations, a degenerate triangle, one partly off the grid
            pts = np.vstack([pts, [[-3.5, 2.0], [h + 1.5, w / 2]]])
            faces = np.vstack([faces, faces[:, [0, 2, 1]], [[0, 0, 1], [len(pts) - 2, 1, len(pts) - 1]]])
        out.append((pts, faces, (h, w)))
    return out


@pytest.mark.parametrize("case", range(6))
def test_scan_and_cover_equal_the_numpy_reference(case):
    pts, faces, shape = _meshes()[case]
    ref = _scan_reference(pts, faces, shape)
    for a, b in zip(scan_pixels(pts, faces, shape), ref, strict=True):
        np.testing.assert_array_equal(a, b)
    owner = np.full(shape[0] * shape[1], -1)
    owner[ref[0]] = ref[1]  # the last triangle that holds a pixel owns it
    pixel = np.flatnonzero(owner >= 0)
    r = rasterize(pts, faces, shape)
    np.testing.assert_array_equal(r.pixel, pixel)
    np.testing.assert_array_equal(r.face, owner[pixel])
    np.testing.assert_array_equal(r.weights, barycentric(pts[faces[owner[pixel]]], pixel // shape[1], pixel % shape[1]))


@pytest.mark.parametrize("case", range(6))
def test_triangle_errors_equal_the_numpy_reference(case):
    pts, faces, shape = _meshes()[case]
    rng = np.random.default_rng(case)
    values, image = rng.uniform(0, 255, len(pts)), rng.uniform(0, 255, shape)
    pix, face, bary = _scan_reference(pts, faces, shape)
    pred = np.einsum("ij,ij->i", bary, values[faces[face]])
    ref = np.bincount(face, weights=(pred - image.ravel()[pix]) ** 2, minlength=len(faces))
    err = np.empty(len(faces))
    _core.raster_errors(pts, faces, values, image, err)
    np.testing.assert_array_equal(err, ref)
    if case % 2 == 0:  # gains: a flip of every interior edge
        e = edge_table(faces, len(pts))
        g = l2_gains(pts, faces, e, values, image)
        assert g.shape == (len(e),) and np.isfinite(g).all()


def test_empty_meshes_and_grids_of_one_pixel():
    pix, tri, bary = scan_pixels(np.zeros((0, 2)), np.zeros((0, 3), dtype=np.int64), (3, 4))
    assert pix.shape == tri.shape == (0,) and bary.shape == (0, 3)
    r = rasterize([[0, 0], [0, 0], [0, 0]], [[0, 1, 2]], (1, 1))
    assert len(r.pixel) == 0 and not r.covered


@pytest.mark.parametrize(
    ("points", "faces", "shape", "message"),
    [
        ([[0, 0], [0, 1], [np.nan, 0]], [[0, 1, 2]], (3, 3), "points: NaN or infinite"),
        ([[0, 0], [0, 1], [np.inf, 0]], [[0, 1, 2]], (3, 3), "points: NaN or infinite"),
        ([[0, 0, 0]], [[0, 0, 0]], (3, 3), "points: expected shape"),
        ([[0, 0], [0, 1], [1, 0]], [[0, 1, 3]], (3, 3), "faces: expected"),
        ([[0, 0], [0, 1], [1, 0]], [[0, -1, 2]], (3, 3), "faces: expected"),
        ([[0, 0], [0, 1], [1, 0]], [[0, 1]], (3, 3), "faces: expected"),
        ([[0, 0], [0, 1], [1, 0]], [[0, 1, 2]], (0, 3), "shape: expected"),
        ([[0, 0], [0, 1], [1, 0]], [[0, 1, 2]], (3, 2.5), "shape: expected"),
    ],
)
def test_bad_meshes_are_refused(points, faces, shape, message):
    for f in (rasterize, scan_pixels):
        with pytest.raises(ValueError, match=message):
            f(points, faces, shape)


def test_the_core_checks_its_arguments():
    p, f = np.array([[0.0, 0.0], [0.0, 2.0], [2.0, 0.0]]), np.array([[0, 2, 1]])
    with pytest.raises(ValueError, match="faces index out of range"):
        _core.raster_cover(p, np.array([[0, 2, 3]]), 3, 3)
    with pytest.raises(ValueError, match="points must be finite"):
        _core.raster_scan(np.array([[0.0, 0.0], [0.0, 2.0], [np.nan, 0.0]]), f, 3, 3)
    with pytest.raises(ValueError, match="shape must be"):
        _core.raster_cover(p, f, 0, 3)
    with pytest.raises(ValueError, match="values must have one value per point"):
        _core.raster_errors(p, f, np.zeros(2), np.zeros((3, 3)), np.zeros(1))
    with pytest.raises(ValueError, match="err must have one value per face"):
        _core.raster_errors(p, f, np.zeros(3), np.zeros((3, 3)), np.zeros(2))
    with pytest.raises(ValueError, match="image must be 2-D"):
        _core.raster_errors(p, f, np.zeros(3), np.zeros(9), np.zeros(1))


@pytest.mark.parametrize("case", [0, 1, 5])
def test_p1_fit_and_render_equal_the_sparse_reference(case):
    from scipy.sparse import csr_matrix
    from scipy.sparse.linalg import spsolve

    from geodesia.meshing.raster import fit_p1, render_p1

    pts, faces, shape = _meshes()[case]
    rng = np.random.default_rng(case)
    image = rng.uniform(0, 255, shape)
    r = rasterize(pts, faces, shape)
    a = r.matrix()
    ata = (a.T @ a).tocsc()
    diag = ata.diagonal()
    blind = diag <= 0
    reg = 1e-12 * max(float(diag.max(initial=0.0)), 1.0)
    ata = ata + csr_matrix((np.where(blind, 1.0, reg), (np.arange(len(diag)),) * 2), shape=ata.shape).tocsc()
    ref = spsolve(ata, np.where(blind, float(image.mean()), a.T @ image.ravel()))
    np.testing.assert_array_equal(fit_p1(r, image), ref)
    values = rng.uniform(0, 255, len(pts))
    img = np.full(shape[0] * shape[1], np.nan)
    img[r.pixel] = np.einsum("ij,ij->i", r.weights, values[r.faces[r.face]])
    np.testing.assert_array_equal(render_p1(r, values).ravel(), img)
    with pytest.raises(ValueError, match="values: expected one value per vertex"):
        render_p1(r, values[:-1])
    with pytest.raises(ValueError, match="image: expected"):
        fit_p1(r, image[:-1])


def test_the_core_checks_raster_arrays():
    p, f = np.array([[0.0, 0.0], [0.0, 2.0], [2.0, 0.0]]), np.array([[0, 2, 1]])
    r = rasterize(p, f, (3, 3))
    args = (r.pixel, r.face, r.weights, r.faces)
    with pytest.raises(ValueError, match="faces index out of range"):
        _core.raster_normal_equations(*args, 2, np.zeros(9))
    with pytest.raises(ValueError, match="pixel index out of range"):
        _core.raster_normal_equations(*args, 3, np.zeros(4))
    with pytest.raises(ValueError, match="face index out of range"):
        _core.raster_render(r.pixel, r.face + 1, r.weights, r.faces, np.zeros(3), np.zeros(len(r.pixel)))
    with pytest.raises(ValueError, match="weights must be"):
        _core.raster_render(r.pixel, r.face, r.weights[:, :2].copy(), r.faces, np.zeros(3), np.zeros(len(r.pixel)))
    with pytest.raises(ValueError, match="out must have one value per pixel"):
        _core.raster_render(*args, np.zeros(3), np.zeros(1))


def _tv_reference(p: np.ndarray, v: np.ndarray):
    def tv(tri: np.ndarray) -> np.ndarray:
        dv1, dv2 = v[tri[:, 1]] - v[tri[:, 0]], v[tri[:, 2]] - v[tri[:, 0]]
        e1, e2 = p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]]
        return np.hypot(dv1 * e2[:, 1] - dv2 * e1[:, 1], dv2 * e1[:, 0] - dv1 * e2[:, 0])

    def gain(f: np.ndarray, e: object, ok: np.ndarray) -> np.ndarray:
        return tv(f[e.t1]) + tv(f[e.t2]) - (tv(np.stack([e.c, e.a, e.d], 1)) + tv(np.stack([e.d, e.b, e.c], 1)))

    return gain


@pytest.mark.parametrize("case", range(5))
def test_core_flips_equal_the_python_rounds(case):
    from geodesia.meshing.flips import flip_edges, l2_flips, tv_flips

    pts, faces, shape = _meshes()[case]
    rng = np.random.default_rng(case)
    values = np.round(rng.uniform(0, 255, len(pts)) / 8) * 8  # quantised: ties among the gains
    image = rng.uniform(0, 255, shape)
    tv = tv_flips(pts, faces, values, max_rounds=30)
    np.testing.assert_array_equal(tv, flip_edges(pts, faces, _tv_reference(pts, values), max_rounds=30))
    l2 = l2_flips(pts, tv, values, image, max_rounds=3)
    ref = flip_edges(pts, tv, lambda f, e, ok: l2_gains(pts, f, e, values, image, ok), max_rounds=3)
    np.testing.assert_array_equal(l2, ref)
    np.testing.assert_array_equal(tv_flips(pts, faces, values, max_rounds=0), faces)


def test_core_flips_check_their_arguments():
    p, f = np.array([[0.0, 0.0], [0.0, 2.0], [2.0, 0.0]]), np.array([[0, 2, 1]])
    with pytest.raises(ValueError, match="max_rounds"):
        _core.mesh_flips(p, f, np.zeros(3), None, -1, 1e-9)
    with pytest.raises(ValueError, match="values must have one value per point"):
        _core.mesh_flips(p, f, np.zeros(2), None, 1, 1e-9)
    with pytest.raises(ValueError, match="tol must be a number"):
        _core.mesh_flips(p, f, np.zeros(3), None, 1, np.nan)
    with pytest.raises(ValueError, match="faces index out of range"):
        _core.mesh_flips(p, np.array([[0, 2, 7]]), np.zeros(3), np.zeros((3, 3)), 1, 1e-9)
