"""Flatten surface: the model (no napari) on exact cases, and the widget in a headless viewer."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import Delaunay

from conftest import skip_or_fail
from geodesia.io import read_mesh
from geodesia.mesh.trimesh import TriMesh
from geodesia.surface.measures import distortion
from geodesia.surface.parameterization import parameterize
from napari_geodesia._flatten import (
    BOUNDARIES,
    METHODS,
    align_uv,
    checker_texture,
    describe,
    flatten,
    largest_piece,
    mesh_from_mask,
    mesh_from_surface,
    open_closed,
)
from napari_geodesia._jobs import Cancelled

TIMEOUT = 60_000  # ms
DATASETS = Path(__file__).resolve().parents[3] / ".." / "shared" / "datasets" / "peyre_meshes"


def dataset(name: str) -> TriMesh:
    path = DATASETS / f"{name}.off"
    if not path.exists():
        pytest.skip(f"data set {name}.off is absent from ../shared/datasets/peyre_meshes")
    return read_mesh(path, repair=True)


def hemisphere(subdivisions: int = 3) -> TriMesh:
    """The faces of an icosphere above z = 0: a topological disk."""
    sphere = TriMesh.icosphere(subdivisions)
    keep = (sphere.vertices[sphere.faces][:, :, 2] > 0).all(axis=1)
    return largest_piece(TriMesh(sphere.vertices, sphere.faces[keep]))[0]


def planar_disk(rings: int = 6) -> TriMesh:
    """A flat disk in z = 0: rings of 6k points, the outer one a regular polygon, CCW faces."""
    pts = [np.zeros(2)] + [
        np.column_stack([k / rings * np.cos(t), k / rings * np.sin(t)])
        for k in range(1, rings + 1)
        for t in [np.linspace(0, 2 * np.pi, 6 * k, endpoint=False) + 0.1 * k]
    ]
    xy = np.vstack(pts)
    tri = Delaunay(xy).simplices
    a, b, c = xy[tri[:, 0]], xy[tri[:, 1]], xy[tri[:, 2]]
    cw = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0] < 0
    tri[cw] = tri[cw][:, [0, 2, 1]]
    return TriMesh(np.column_stack([xy, np.zeros(len(xy))]), tri)


def triangle_area(uv: np.ndarray, faces: np.ndarray) -> float:
    a, b, c = uv[faces[:, 0]], uv[faces[:, 1]], uv[faces[:, 2]]
    return float(0.5 * np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]).sum())


def triangle_signs(uv: np.ndarray, faces: np.ndarray) -> np.ndarray:
    a, b, c = uv[faces[:, 0]], uv[faces[:, 1]], uv[faces[:, 2]]
    return np.sign((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])


# ---- the model ------------------------------------------------------------------------


@pytest.mark.parametrize("method,boundary", [(m, b) for m in METHODS for b in BOUNDARIES[m]])
def test_a_hemisphere_flattens_with_no_flip_and_the_surface_area(method, boundary):
    cap = hemisphere()
    flat = flatten(cap, method, boundary, squares=8)
    p = flat.parameterization
    assert (p.method, p.boundary) == (method, boundary)
    assert p.distortion.n_flipped == 0 and not flat.opened
    assert flat.mesh.n_vertices == cap.n_vertices and np.array_equal(flat.vertex_index, np.arange(cap.n_vertices))
    # the map is scaled to the surface's area and centred; faces kept
    assert triangle_area(flat.uv, flat.mesh.faces) == pytest.approx(float(cap.face_areas.sum()), rel=1e-12)
    assert np.allclose(flat.uv.max(axis=0) + flat.uv.min(axis=0), 0, atol=1e-12)
    fv = flat.flat_vertices()
    assert np.array_equal(fv[:, 0], np.zeros(cap.n_vertices))  # z = 0
    assert np.array_equal(fv[:, 2], flat.uv[:, 0]) and np.array_equal(fv[:, 1], -flat.uv[:, 1])
    # texture coordinates: uv scaled uniformly into the unit square, touching 0 and 1
    assert flat.texcoords.min() == pytest.approx(0.0, abs=1e-15) and np.ptp(flat.texcoords, axis=0).max() == pytest.approx(1.0, rel=1e-14)
    ratio = np.ptp(flat.uv, axis=0) / np.ptp(flat.texcoords, axis=0)
    assert ratio[0] == pytest.approx(ratio[1], rel=1e-12)
    # per-face distortion: the library's, unchanged by the similarity that scaled the map
    again = distortion(cap, flat.uv)
    assert np.allclose(flat.conformal, again.conformal, rtol=1e-9) and np.allclose(flat.area, again.area, rtol=1e-9)
    assert flat.conformal.shape == (cap.n_faces,) and (flat.conformal >= 1 - 1e-12).all()


def test_the_checkerboard_colours_are_floor_k_s_plus_floor_k_t_mod_2():
    flat = flatten(hemisphere(), "lscm", squares=6)
    s, t = np.minimum(flat.texcoords, 1 - 1e-15).T
    expected = (np.floor(6 * s) + np.floor(6 * t)).astype(int) % 2
    assert np.array_equal(flat.checker, expected)
    assert set(np.unique(flat.checker)) == {0, 1}
    tex = checker_texture(6, pixels=4)
    assert tex.shape == (24, 24, 3) and tex.dtype == np.uint8
    assert (tex[0, 0] == tex[4, 4]).all() and not (tex[0, 0] == tex[0, 4]).all() and (tex[0, 0] == tex[3, 3]).all()


@pytest.mark.parametrize("method", ["lscm", "spectral", "conformal", "harmonic"])
def test_a_flat_disk_maps_onto_itself_up_to_a_rotation(method):
    """A planar mesh: the conformal maps (and the harmonic one onto the circle, its boundary
    a regular polygon) are similarities; scaled to the area and turned to face (x, y), the
    map is the mesh itself."""
    disk = planar_disk()
    flat = flatten(disk, method, facing=[[1, 0, 0], [0, 1, 0]])
    xy = disk.vertices[:, :2]
    err = np.abs((flat.uv - flat.uv.mean(axis=0)) - (xy - xy.mean(axis=0))).max()
    assert err < 1e-7, err
    assert np.abs(flat.conformal - 1).max() < 1e-7 and np.abs(flat.vertex_conformal() - 1).max() < 1e-7


def test_align_uv_undoes_rotations_not_mirrors():
    rng = np.random.default_rng(0)
    pts = rng.normal(size=(20, 2))
    turn = np.array([[np.cos(1.0), np.sin(1.0)], [-np.sin(1.0), np.cos(1.0)]])
    turned = pts @ turn + 3
    back = align_uv(turned, pts + 3)
    assert np.allclose(back.mean(axis=0), turned.mean(axis=0), atol=1e-12)  # turned about its own centroid
    assert np.allclose(back - back.mean(axis=0), pts - pts.mean(axis=0), atol=1e-12)
    mirror = pts * [1, -1]
    tri = np.array([[0, 1, 2], [3, 4, 5]])
    before, after = triangle_signs(mirror, tri), triangle_signs(align_uv(mirror, pts), tri)
    assert np.array_equal(before, after)  # a rotation keeps the orientation: no mirror undone
    with pytest.raises(ValueError, match="^target: expected shape"):
        align_uv(pts, pts[:3])


def test_a_closed_sphere_is_refused_with_what_it_is():
    with pytest.raises(ValueError) as info:
        flatten(TriMesh.icosphere(2))
    msg = str(info.value)
    assert msg.startswith("mesh: a closed surface")
    assert "0 boundary loops" in msg and "Euler characteristic 2" in msg and "cut it to a disk" in msg
    assert describe(TriMesh.icosphere(2)) == "closed surface, 162 vertices, 320 faces, 0 boundary loops, Euler characteristic 2 (genus 0)"


def test_an_open_cylinder_is_refused_with_its_two_boundary_loops():
    sphere = TriMesh.icosphere(3)
    band = (np.abs(sphere.vertices[sphere.faces][:, :, 2]) < 0.5).all(axis=1)
    with pytest.raises(ValueError, match="^mesh: 2 boundary loops") as info:
        flatten(TriMesh(sphere.vertices, sphere.faces[band]))
    assert "open surface" in str(info.value) and "Euler characteristic 0" in str(info.value)


def test_a_closed_sphere_opened_by_a_cap_flattens_with_no_flip():
    sphere = TriMesh.icosphere(3)
    disk, index = open_closed(sphere, 0.05)
    assert describe(disk).startswith("disk,") and np.array_equal(disk.vertices, sphere.vertices[index])
    removed = 1 - disk.face_areas.sum() / sphere.face_areas.sum()
    assert 0.05 <= removed < 0.05 + 3 * sphere.face_areas.max() / sphere.face_areas.sum()
    assert sphere.vertices[np.setdiff1d(np.arange(sphere.n_vertices), index)][:, 0].min() > 0.5  # the cap is at the top of axis 0
    flat = flatten(sphere, open_fraction=0.05)
    assert flat.opened and flat.parameterization.distortion.n_flipped == 0
    assert np.array_equal(flat.mesh.vertices, sphere.vertices[flat.vertex_index])
    with pytest.raises(ValueError, match="^mesh: already open"):
        open_closed(disk)
    with pytest.raises(ValueError, match="^fraction"):
        open_closed(sphere, 0.0)


def test_a_cap_that_would_pinch_a_vertex_is_widened():
    """Two fans of faces meeting at one vertex (a bow tie) are not a manifold: the cap of
    a closed mesh grows round such vertices, so what is left is refused for its genus,
    not for a pinched vertex (the elephant has three handles)."""
    elephant = dataset("elephant-50kv")
    assert describe(elephant).endswith("Euler characteristic -4 (genus 3)")
    opened, _ = open_closed(elephant, 0.02)
    assert len(opened.boundary_loops) == 1
    with pytest.raises(ValueError, match=r"^mesh: one boundary loop but Euler characteristic -5 \(genus 3\)"):
        flatten(elephant, "tutte", open_fraction=0.02)
    nefertiti = dataset("nefertiti")
    assert flatten(nefertiti).parameterization.distortion.n_flipped == 0


def test_the_largest_piece_is_flattened_and_indexed():
    cap = hemisphere(2)
    far = TriMesh.icosphere(1)
    both = TriMesh(np.vstack([far.vertices + 10, cap.vertices]), np.vstack([far.faces, cap.faces + far.n_vertices]))
    piece, index = largest_piece(both)  # the small closed sphere has the larger area: it is kept
    assert piece.is_closed and np.array_equal(index, np.arange(far.n_vertices))
    small = TriMesh(np.vstack([0.1 * far.vertices + 10, cap.vertices]), np.vstack([far.faces, cap.faces + far.n_vertices]))
    flat = flatten(small, "tutte")
    assert np.array_equal(flat.vertex_index, far.n_vertices + np.arange(cap.n_vertices))


def test_a_mask_gives_the_closed_surface_of_its_largest_region_in_physical_units():
    mask = np.zeros((8, 9, 10), np.int32)
    mask[0:4, 2:5, 1:3] = 3  # touches the border along axis 0: closed by the padding
    mask[6:8, 7:9, 8:10] = 5  # a smaller region
    mesh = mesh_from_mask(mask, spacing=(2.0, 1.0, 1.0))
    assert mesh.is_closed and mesh.euler_characteristic == 2
    assert np.allclose(mesh.vertices.min(axis=0), [-1.0, 1.5, 0.5]) and np.allclose(mesh.vertices.max(axis=0), [7.0, 4.5, 2.5])
    assert mesh.signed_volume == pytest.approx(8.0 * 3 * 2, rel=0.35)  # the box, corners cut by marching cubes
    chosen = mesh_from_mask(mask, label=5)
    assert np.allclose(chosen.vertices.min(axis=0), [5.5, 6.5, 7.5])
    with pytest.raises(ValueError, match="^mask: no voxel inside"):
        mesh_from_mask(mask, label=7)
    with pytest.raises(ValueError, match="^mask: expected a 3-D volume"):
        mesh_from_mask(mask[0])


def test_smoothing_a_mask_gives_a_rounder_surface_at_the_same_place():
    z, y, x = np.mgrid[:28, :28, :28]
    radius = 9.0
    ball = ((z - 14) ** 2 + (y - 14) ** 2 + (x - 14) ** 2) < radius**2
    spread = {}
    for smooth in (0.0, 1.0):
        mesh = mesh_from_mask(ball, smooth=smooth)
        r = np.linalg.norm(mesh.vertices - 14, axis=1)
        assert abs(r.mean() - radius) < 0.5 and mesh.euler_characteristic == 2
        spread[smooth] = r.std()
    assert spread[1.0] < 0.5 * spread[0.0], spread  # the staircase is gone
    dot = np.zeros((9, 9, 9), bool)
    dot[4, 4, 4] = True
    with pytest.raises(ValueError, match="^smooth: a blur of 2"):
        mesh_from_mask(dot, smooth=2.0)
    with pytest.raises(ValueError, match="^smooth: expected"):
        mesh_from_mask(dot, smooth=-1.0)


def test_a_surface_layers_data_becomes_a_mesh_in_world_units():
    m = mesh_from_surface([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], scale=(1.0, 3.0, 2.0))
    assert m.vertices.tolist() == [[0, 0, 0], [1, 0, 0], [0, 3, 0]]
    flat2d = mesh_from_surface([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]])
    assert flat2d.vertices[:, 0].tolist() == [0, 0, 0]  # (0, row, column)
    with pytest.raises(ValueError, match="^vertices: expected shape"):
        mesh_from_surface(np.zeros((3, 4)), [[0, 1, 2]])
    with pytest.raises(ValueError, match="^scale: expected 3 positive"):
        mesh_from_surface(np.eye(3), [[0, 1, 2]], scale=(1.0, 0.0, 1.0))


def test_the_boundary_table_is_the_librarys():
    disk = hemisphere(2)
    for method in METHODS:
        for boundary in ("free", "circle", "square"):
            if boundary in BOUNDARIES[method]:
                assert parameterize(disk, method, boundary=boundary).boundary == boundary  # type: ignore[arg-type]
            else:
                with pytest.raises(ValueError, match="^boundary"):
                    parameterize(disk, method, boundary=boundary)  # type: ignore[arg-type]
                with pytest.raises(ValueError, match="^boundary"):
                    flatten(disk, method, boundary)
        assert parameterize(disk, method).boundary == BOUNDARIES[method][0]  # type: ignore[arg-type]


def test_bad_arguments_name_themselves():
    disk = hemisphere(2)
    with pytest.raises(ValueError, match="^method"):
        flatten(disk, "isomap")
    with pytest.raises(ValueError, match="^squares"):
        flatten(disk, squares=0)
    with pytest.raises(ValueError, match="^facing"):
        flatten(disk, facing=[1, 0, 0])
    with pytest.raises(ValueError, match="^squares"):
        checker_texture(0)


def test_progress_is_reported_and_can_cancel_between_steps():
    seen: list[float] = []
    flatten(hemisphere(2), progress=seen.append)
    assert seen == sorted(seen) and 0 < seen[0] < seen[-1] < 1

    def stop(fraction: float) -> None:
        raise Cancelled

    with pytest.raises(Cancelled):
        flatten(hemisphere(2), progress=stop)


def test_the_summary_reports_flips_sigma_and_units():
    flat = flatten(hemisphere(2), "harmonic", "square")
    d = flat.parameterization.distortion
    line = flat.summary("millimeter")
    assert line.startswith(f"harmonic (square boundary): 0 flipped of {flat.mesh.n_faces} faces")
    assert f"sigma1/sigma2 {d.mean_conformal:.3f}" in line and "millimeter" in line
    assert "(layer units)" in flat.summary()
    assert repr(flat).startswith("Flattening(method='harmonic', boundary='square', n_vertices=")


# ---- the widget in a viewer ------------------------------------------------------------


def _widget(viewer):
    pytest.importorskip("npe2")
    from npe2 import PluginManager

    if PluginManager.instance().get_manifest("napari-geodesia") is None:  # pragma: no cover
        skip_or_fail("napari-geodesia is not installed (its manifest is not registered)")
    _dock, widget = viewer.window.add_plugin_dock_widget("napari-geodesia", "Flatten surface")
    assert type(widget).__name__ == "FlattenWidget"
    return widget


def _flatten(widget, qtbot) -> None:
    widget.run()
    qtbot.waitUntil(lambda: not widget.busy, timeout=TIMEOUT)


@pytest.mark.viewer
def test_the_widget_adds_the_flat_map_and_the_checkerboard(make_napari_viewer, qtbot):
    viewer = make_napari_viewer()
    cap = hemisphere()
    source = viewer.add_surface((np.asarray(cap.vertices), np.asarray(cap.faces)), name="cap", scale=(2.0, 2.0, 2.0), translate=(1.0, 2.0, 3.0))
    w = _widget(viewer)
    w._layer.value = source
    assert w._region.native.isHidden() and w._smooth.native.isHidden() and not w._cap.enabled  # the label: for Labels; the cap: when opening
    w._squares.value = 10
    _flatten(w, qtbot)
    assert "0 flipped" in w.jobs.status.value and "sigma1/sigma2" in w.jobs.status.value, w.jobs.status.value
    checker, flat = viewer.layers["checkerboard: cap"], viewer.layers["flattened: cap"]
    assert not source.visible and checker.visible and flat.visible
    # the checkerboard copy: the surface in world units, at the source's place, textured by the map
    assert np.allclose(checker.data[0], 2.0 * cap.vertices) and np.array_equal(checker.data[1], cap.faces)
    assert tuple(checker.translate) == (1.0, 2.0, 3.0) and tuple(checker.scale) == (1.0, 1.0, 1.0)
    assert checker.texture.shape == (160, 160, 3) and checker.texcoords.shape == (cap.n_vertices, 2)
    assert np.array_equal(checker.texcoords, w.result.texcoords)
    # the flat map: z = 0, same faces, the surface's area in world units (scale 2: 4 x), beside it
    assert np.array_equal(flat.data[0][:, 0], np.zeros(cap.n_vertices)) and np.array_equal(flat.data[1], cap.faces)
    assert triangle_area(flat.data[0][:, 1:], cap.faces) == pytest.approx(4 * float(cap.face_areas.sum()), rel=1e-12)
    assert np.allclose(flat.data[2], w.result.vertex_conformal())
    assert np.allclose(flat.rotate, np.eye(3))  # a 2-D view: the map in the displayed plane
    right_of_surface = 2.0 * cap.vertices[:, 2].max() + 3.0
    assert flat.extent.world[0][2] > right_of_surface
    # run again with another method: the same two layers are updated
    w._method.value = "tutte"
    assert list(w._boundary.choices) == ["circle", "square"] and w._boundary.value == "circle"
    _flatten(w, qtbot)
    assert len(viewer.layers) == 3 and w.result.parameterization.method == "tutte"
    assert w.jobs.status.value.startswith("tutte (circle boundary): 0 flipped")


@pytest.mark.viewer
def test_in_3d_the_flat_map_faces_the_camera(make_napari_viewer, qtbot):
    viewer = make_napari_viewer()
    cap = hemisphere(2)
    viewer.add_surface((np.asarray(cap.vertices), np.asarray(cap.faces)), name="cap")
    viewer.dims.ndisplay = 3
    camera = viewer.scene.camera if hasattr(viewer, "scene") else viewer.camera
    camera.set_view_direction((0.0, 0.0, -1.0), up_direction=(0.0, 1.0, 0.0))
    w = _widget(viewer)
    _flatten(w, qtbot)
    flat = viewer.layers["flattened: cap"]
    rotate = np.asarray(flat.rotate)
    assert np.allclose(rotate @ rotate.T, np.eye(3)) and np.linalg.det(rotate) == pytest.approx(1.0)
    world = flat.data[0] @ rotate.T + np.asarray(flat.translate)
    view = np.asarray(camera.view_direction)
    assert np.ptp(world @ view) == pytest.approx(0.0, abs=1e-9)  # the flat map lies in the screen's plane
    # turned to match the surface as seen: u along the screen's right, v up
    right, up = np.cross(view, camera.up_direction), np.asarray(camera.up_direction)
    seen = np.column_stack([cap.vertices @ right, cap.vertices @ up])
    uv = w.result.uv
    assert np.corrcoef(uv[:, 0], seen[:, 0])[0, 1] > 0.95 and np.corrcoef(uv[:, 1], seen[:, 1])[0, 1] > 0.95


@pytest.mark.viewer
def test_a_closed_mask_is_explained_then_opened(make_napari_viewer, qtbot):
    viewer = make_napari_viewer()
    z, y, x = np.mgrid[:24, :24, :24]
    ball = (((z - 12) ** 2 + (y - 12) ** 2 + (x - 12) ** 2) < 64).astype(np.int32)
    labels = viewer.add_labels(ball, name="ball", scale=(0.5, 0.5, 0.5), translate=(10.0, 0.0, 0.0))
    w = _widget(viewer)
    assert ("ball (mask)", labels) in w._layer_choices()
    w._layer.value = labels
    assert not w._region.native.isHidden() and not w._smooth.native.isHidden()
    _flatten(w, qtbot)
    status = w.jobs.status.value
    assert "a closed surface" in status and "Euler characteristic 2" in status and "open a closed surface" in status
    assert "flattened: ball" not in viewer.layers
    w._open.value = True
    assert w._cap.enabled
    _flatten(w, qtbot)
    assert "opened" in w.jobs.status.value and w.result.parameterization.distortion.n_flipped == 0, w.jobs.status.value
    flat = viewer.add_image(np.ones((5, 6, 7), np.float32), name="flat")
    w._layer.value = flat
    w.run()
    assert not w.busy and "a constant image has no region" in w.jobs.status.value
    checker = viewer.layers["checkerboard: ball"]
    assert tuple(checker.translate) == (10.0, 0.0, 0.0)
    lo, hi = checker.extent.data
    assert np.all(lo >= 0.5 * 4 - 0.5) and np.all(hi <= 0.5 * 20 + 0.5)  # the ball of radius 8 voxels, in physical units


@pytest.mark.viewer
def test_cancel_stops_the_job(make_napari_viewer, qtbot, monkeypatch):
    import threading

    from napari_geodesia import _flatten_widget

    started, release = threading.Event(), threading.Event()

    def endless(mesh, *args, progress, **kwargs):
        started.set()
        while not release.is_set():  # a long flattening that reports progress
            progress(0.5)
            release.wait(0.01)
        raise AssertionError("not cancelled")

    monkeypatch.setattr(_flatten_widget, "flatten", endless)
    viewer = make_napari_viewer()
    cap = hemisphere(2)
    viewer.add_surface((np.asarray(cap.vertices), np.asarray(cap.faces)), name="cap")
    w = _widget(viewer)
    try:
        w.run()
        qtbot.waitUntil(started.is_set, timeout=TIMEOUT)
        assert w.busy
        w.jobs.cancel()
        qtbot.waitUntil(lambda: not w.busy, timeout=TIMEOUT)
    finally:
        release.set()  # never leave the worker running
    assert w.jobs.status.value == "flatten: cancelled" and "flattened: cap" not in viewer.layers
