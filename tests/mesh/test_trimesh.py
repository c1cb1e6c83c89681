"""TriMesh: checks, geometry, boundary loops and conversions."""

from __future__ import annotations

import numpy as np
import pytest

from geodesia import TriMesh

from .cases import flat_grid

TET_V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
TET_F = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]  # outward


def test_geometry_of_a_tetrahedron():
    m = TriMesh(TET_V, TET_F)
    assert m.is_closed and m.euler_characteristic == 2 and m.boundary_loops == []
    np.testing.assert_allclose(m.angles.sum(axis=1), np.pi)
    assert m.signed_volume == pytest.approx(1 / 6)
    assert len(m.edges) == 6
    np.testing.assert_allclose(sorted(m.edge_lengths), [1, 1, 1, 2**0.5, 2**0.5, 2**0.5])
    np.testing.assert_allclose(m.face_areas.sum(), 1.5 + 3**0.5 / 2)
    c = np.mean(TET_V, axis=0)
    assert (np.einsum("ij,ij->i", m.vertex_normals, m.vertices - c) > 0).all()


def test_boundary_loops_and_components():
    grid = flat_grid(5)
    (loop,) = grid.boundary_loops
    assert len(loop) == 16 and not grid.is_closed and grid.euler_characteristic == 1
    two = TriMesh(np.vstack([grid.vertices, grid.vertices + [0, 0, 5]]), np.vstack([grid.faces, grid.faces + 25]))
    assert len(two.boundary_loops) == 2
    assert len(np.unique(two.components)) == 2


@pytest.mark.parametrize(
    ("vertices", "faces", "match"),
    [
        (TET_V, [[0, 1, 4]], r"faces: 1 face\(s\) index vertices out of range \[0, 4\), the first is faces\[0\]"),
        (TET_V, [[0, 1, -1]], r"out of range"),
        (TET_V, [[0, 1, 1]], r"faces: 1 degenerate face\(s\).*faces\[0\] = \[0, 1, 1\]"),
        (TET_V, [[0, 1, 2], [2, 1, 0]], r"faces: 1 duplicate face\(s\), the first is faces\[1\]"),
        ([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]], [[0, 1, 2]], r"vertices: 1 vertex\(es\) are not finite, the first is vertices\[2\]"),
        ([[0, 0, 0], [1, 0, 0]], [[0, 1, 0]], r"vertices: expected shape \(n, 3\)"),
        (TET_V, [[0, 1]], r"faces: expected shape \(m, 3\)"),
        (TET_V, np.zeros((0, 3), int), r"faces: expected shape"),
    ],
)
def test_bad_meshes_raise_naming_the_argument(vertices, faces, match):
    with pytest.raises(ValueError, match=match):
        TriMesh(vertices, faces)


def test_wrong_dtypes():
    with pytest.raises(TypeError, match="faces: expected an integer array"):
        TriMesh(TET_V, np.asarray(TET_F, dtype=float))
    with pytest.raises(TypeError, match="vertices: expected a real numeric array"):
        TriMesh(np.asarray(TET_V, dtype=bool), TET_F)
    with pytest.raises(TypeError, match="vertices"):
        TriMesh([[0, 0], [1, 2, 3]], TET_F)


def test_non_manifold_edge_and_vertex():
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]]
    with pytest.raises(ValueError, match=r"faces: 1 non-manifold edge\(s\).*edge \[0, 1\]"):
        TriMesh(v, [[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    # two triangles sharing only vertex 0 (a bow tie)
    v = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, -1, 0]]
    with pytest.raises(ValueError, match=r"faces: 1 non-manifold vertex\(es\).*the first is vertex 0"):
        TriMesh(v, [[0, 1, 2], [0, 3, 4]])


def test_repair_drops_degenerate_and_duplicate_faces():
    v = TET_V + [[2, 0, 0]]
    m = TriMesh(v, TET_F + [[0, 1, 4], TET_F[0]], repair=True)  # collinear 0, 1, 4; a duplicate
    assert m.n_faces == 4 and m.dropped_faces.tolist() == [4, 5]


def test_icosphere():
    m = TriMesh.icosphere(3)
    assert m.n_vertices == 642 and m.n_faces == 1280 and m.is_closed and m.euler_characteristic == 2
    np.testing.assert_allclose(np.linalg.norm(m.vertices, axis=1), 1)
    assert m.signed_volume > 0
    with pytest.raises(ValueError, match="subdivisions"):
        TriMesh.icosphere(-1)


def test_pyvista_round_trip():
    pv = pytest.importorskip("pyvista")
    m = TriMesh.icosphere(2)
    back = TriMesh.from_pyvista(m.to_pyvista())
    np.testing.assert_array_equal(back.faces, m.faces)
    np.testing.assert_allclose(back.vertices, m.vertices)
    quads = TriMesh.from_pyvista(pv.Plane(i_resolution=3, j_resolution=2))
    assert quads.n_faces == 12
    with pytest.raises(TypeError, match="polydata"):
        TriMesh.from_pyvista(np.zeros((3, 3)))


def test_marching_cubes_with_spacing_outward():
    pytest.importorskip("skimage")
    from skimage.measure import marching_cubes

    z, y, x = np.mgrid[0:24, 0:30, 0:36].astype(float)
    spacing = (0.5, 0.4, 1 / 3)
    r = np.sqrt(((z - 11.5) * spacing[0]) ** 2 + ((y - 14.5) * spacing[1]) ** 2 + ((x - 17.5) * spacing[2]) ** 2)
    ball = r < 4.0
    mesh = TriMesh.from_volume(ball, spacing=spacing)
    centre = np.array([11.5, 14.5, 17.5]) * spacing
    radial = mesh.vertices - centre
    assert mesh.is_closed and mesh.signed_volume > 0
    assert (np.einsum("ij,ij->i", mesh.face_normals, radial[mesh.faces].mean(axis=1)) > 0).mean() > 0.99
    np.testing.assert_allclose(np.linalg.norm(radial, axis=1), 4.0, atol=0.5)
    assert mesh.signed_volume == pytest.approx(4 / 3 * np.pi * 64, rel=0.05)
    # marching_cubes output in index units, spacing applied here; faces flipped: reoriented
    verts, faces, normals, _ = marching_cubes(ball.astype(float), 0.5)
    flipped = TriMesh.from_marching_cubes(verts, faces[:, ::-1], normals, spacing=spacing)
    assert flipped.signed_volume == pytest.approx(mesh.signed_volume, rel=1e-6)
