"""Errors that name the argument at fault, for values at the edges of what the functions
take: huge integers, coordinates whose squares overflow, too few samples, a radius that is
not a number (issue 15)."""

import numpy as np
import pytest

import geodesia
from geodesia import TriMesh

SPHERE = TriMesh.icosphere(2)
COST = np.ones((10, 10))
HUGE = 10**400


@pytest.mark.parametrize("target", [COST, SPHERE], ids=["grid", "mesh"])
@pytest.mark.parametrize(("name", "kwargs"), [
    ("max_sweeps", {"max_sweeps": 10**20, "method": "iterative"}),
    ("tol", {"tol": HUGE, "method": "iterative"}),
    ("bucket_width", {"bucket_width": HUGE}),
    ("max_distance", {"max_distance": HUGE}),
])  # fmt: skip
def test_huge_integers_are_value_errors_naming_the_option(target, name, kwargs):
    seeds = [[1, 1]] if target is COST else [0]
    with pytest.raises(ValueError, match=rf"^{name}: "):
        geodesia.march(target, seeds, **kwargs)


@pytest.mark.parametrize("scale", [1e41, 1e150, 1e200])
def test_vertices_too_large_name_a_vertex_and_say_rescale(scale):
    with pytest.raises(ValueError, match=r"^vertices: coordinates up to .* \(vertices\[\d+\] = .*\), beyond 1e\+40, where products of "
                                         r"lengths overflow: rescale the mesh"):  # fmt: skip
        TriMesh(SPHERE.vertices * scale, SPHERE.faces)


@pytest.mark.parametrize("scale", [1e-41, 1e-200])
def test_vertices_too_small_say_rescale_not_degenerate(scale):
    with pytest.raises(ValueError, match=r"^vertices: the mesh is .* across .*, below 1e-40, where products of lengths underflow"):
        TriMesh(SPHERE.vertices * scale, SPHERE.faces)


@pytest.mark.parametrize("scale", [1e-40, 1e-12, 1e12, 1e40])
@pytest.mark.parametrize("method", ["fast_marching", "iterative"])
def test_meshes_at_extreme_but_valid_scales_scale_their_geometry_and_distances(scale, method):
    m = TriMesh(SPHERE.vertices * scale, SPHERE.faces)
    np.testing.assert_allclose(m.face_areas / scale**2, SPHERE.face_areas, rtol=1e-12)
    np.testing.assert_allclose(m.face_normals, SPHERE.face_normals, atol=1e-12)
    d = geodesia.march(m, [0], method=method).distance
    np.testing.assert_allclose(d / scale, geodesia.march(SPHERE, [0], method=method).distance, rtol=1e-9, atol=1e-12)


def test_subdividing_past_int32_faces_is_refused_at_once():
    with pytest.raises(ValueError, match=r"^levels: 100000000000000000000 levels would make 320 x 4\*\*"):
        SPHERE.subdivide(10**20)


@pytest.mark.parametrize("n", [1, 2])
def test_remesh_into_fewer_than_three_vertices_is_a_value_error(n):
    with pytest.raises(ValueError, match=rf"^n: a remeshed surface needs at least 3 vertices \(one triangle\), got {n}"):
        geodesia.geodesic_remesh(SPHERE, n)


@pytest.mark.parametrize("snap", ["x", None, [1.0]])
def test_snap_that_is_not_a_number_names_snap(snap):
    with pytest.raises(TypeError, match=r"^snap: expected a number"):
        geodesia.minimal_path(COST, [[1, 1], [8, 8]], snap=snap)


@pytest.mark.parametrize(("option", "value"), [("snap", 10**20), ("roi", 10**20), ("snap", 1e300), ("roi", 1e300)])
def test_radii_wider_than_the_grid_cover_the_grid(option, value):
    ref = geodesia.minimal_path(COST, [[1, 1], [8, 8]], roi=None)
    p = geodesia.minimal_path(COST, [[1, 1], [8, 8]], **{option: value})
    assert p.length == pytest.approx(ref.length, rel=1e-12)


def test_roi_that_is_not_a_number_names_roi():
    with pytest.raises(TypeError, match=r"^roi: expected a number, 'auto' or None, got 'abc'"):
        geodesia.minimal_path(COST, [[1, 1], [8, 8]], roi="abc")
