"""Curvature-adapted remeshing of surfaces (issue 18): the curvature tensor on closed forms,
and anisotropic remeshes closer to the input (Hausdorff) than uniform ones of the same size."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia
from geodesia.mesh.compare import hausdorff_distance
from geodesia.meshing import curvature_metric, curvature_tensors, remesh_surface


def _tangent_curvatures(mesh: geodesia.TriMesh) -> np.ndarray:
    """Principal curvatures per face, the face normal's (zero) eigenvalue left out."""
    t = curvature_tensors(mesh)
    n = mesh.face_normals
    w, v = np.linalg.eigh(t)
    normal = np.argmax(np.abs(np.einsum("mi,mik->mk", n, v)), axis=1)  # the eigenvector along the normal
    keep = np.ones_like(w, bool)
    keep[np.arange(len(w)), normal] = False
    return np.sort(w[keep].reshape(-1, 2), axis=1)


def test_sphere_and_cylinder_curvatures():
    # sphere of radius 2: both curvatures 1/2 (Max's normals are exact on a sphere)
    s = geodesia.TriMesh(2.0 * geodesia.TriMesh.icosphere(4).vertices, geodesia.TriMesh.icosphere(4).faces)
    k = _tangent_curvatures(s)
    np.testing.assert_allclose(k, 0.5, atol=1e-9)
    # cylinder of radius 1 (an open tube): curvatures 0 along the axis, 1 around it
    th, z = np.meshgrid(np.linspace(0, 2 * np.pi, 60, endpoint=False), np.linspace(0, 3, 40))
    v = np.c_[np.cos(th).ravel(), np.sin(th).ravel(), z.ravel()]
    idx = np.arange(60 * 40).reshape(40, 60)
    a, b, c, d = idx[:-1, :], np.roll(idx, -1, axis=1)[:-1, :], idx[1:, :], np.roll(idx, -1, axis=1)[1:, :]
    tube = geodesia.TriMesh(v, np.r_[np.c_[a.ravel(), b.ravel(), d.ravel()], np.c_[a.ravel(), d.ravel(), c.ravel()]])
    inner = np.abs(tube.vertices[tube.faces].mean(axis=1)[:, 2] - 1.5) < 1.0  # away from the rims
    k = np.abs(_tangent_curvatures(tube)[inner])
    k.sort(axis=1)
    assert np.abs(k[:, 0]).max() < 0.02 and np.abs(k[:, 1] - 1).max() < 0.01


def test_the_metric_is_positive_on_every_face_and_bounded_in_anisotropy():
    sphere = geodesia.TriMesh.icosphere(4)
    cap = geodesia.TriMesh(sphere.vertices * [1.0, 1.0, 3.0], sphere.faces)
    m = curvature_metric(cap, anisotropy=4.0, smooth=0)
    # on each face's plane: eigenvalues > 0 with a ratio at most 4
    bu = cap.vertices[cap.faces[:, 1]] - cap.vertices[cap.faces[:, 0]]
    bu /= np.linalg.norm(bu, axis=1, keepdims=True)
    basis = np.stack([bu, np.cross(cap.face_normals, bu)], -1)
    w = np.linalg.eigvalsh(np.einsum("mia,mij,mjb->mab", basis, m.tensors, basis))
    assert w.min() > 0 and (w[:, 1] / w[:, 0]).max() <= 4.0 * (1 + 1e-9)


def test_anisotropic_remesh_is_closer_than_the_uniform_one():
    """An elongated ellipsoid (1, 1, 3), 300 vertices: Hausdorff 0.029 (anisotropy 4) against
    0.077 for the uniform geodesic remesh (measured); the bounds are 1.4x those."""
    sphere = geodesia.TriMesh.icosphere(5)
    cap = geodesia.TriMesh(sphere.vertices * [1.0, 1.0, 3.0], sphere.faces)
    adapted = remesh_surface(cap, 300)
    uniform = geodesia.geodesic_remesh(cap, 300, relax=0)
    assert adapted.n_vertices == 300 and adapted.is_closed and adapted.euler_characteristic == 2
    ha, hu = hausdorff_distance(cap, adapted), hausdorff_distance(cap, uniform)
    assert ha < 0.041 and hu > 0.055 and ha < 0.6 * hu, (ha, hu)


@pytest.mark.parametrize(
    "kw,name", [({"anisotropy": 0.5}, "anisotropy"), ({"floor": 0.0}, "floor"), ({"floor": 2.0}, "floor"), ({"smooth": -1}, "smooth")]
)
def test_bad_arguments_name_themselves(kw, name):
    with pytest.raises(ValueError, match=name):
        curvature_metric(geodesia.TriMesh.icosphere(2), **kw)


def test_bad_inputs():
    with pytest.raises(TypeError, match="mesh"):
        curvature_tensors(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="n"):
        remesh_surface(geodesia.TriMesh.icosphere(2), 2)
