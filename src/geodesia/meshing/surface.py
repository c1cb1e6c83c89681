"""Curvature-adapted anisotropic remeshing of surfaces.

The sizing field of a surface is its second fundamental form: a piecewise-linear
interpolant of a surface with curvatures ``k1, k2`` along the principal directions errs by
about ``k h**2 / 8`` over an edge of length ``h`` in that direction, so for a uniform error
the edges should have constant length in the metric ``|II|`` (the curvature tensor with its
eigenvalues made positive), as ``|H|`` is the L-inf-optimal metric of an image
(:func:`geodesia.meshing.hessian_metric`). :func:`curvature_tensors` estimates ``II`` per
face (Rusinkiewicz 2004: the least-squares fit of the change of the vertex normals along the
face's edges); :func:`curvature_metric` makes it a :class:`~geodesia.MeshMetric` (absolute
eigenvalues, an anisotropy bound, a floor so that flat parts still get vertices, averaged
over neighbouring faces); :func:`remesh_surface` samples it by geodesic farthest points and
connects the samples by the geodesic Delaunay triangulation
(:func:`geodesia.geodesic_remesh` on the metric).
"""

from __future__ import annotations

import numpy as np
from scipy import sparse

from .._validate import as_int, as_positive
from ..mesh.metric import MeshMetric
from ..mesh.trimesh import TriMesh
from ..sampling.remesh import geodesic_remesh

__all__ = ["MIN_CELL", "curvature_metric", "curvature_tensors", "remesh_surface", "vertex_normals_max"]

#: Mesh vertices per sample below which :func:`remesh_surface` subdivides the input first.
MIN_CELL = 30


def _face_frames(mesh: TriMesh) -> tuple[np.ndarray, np.ndarray]:
    """An orthonormal tangent basis (u, v) per face."""
    v, f = mesh.vertices, mesh.faces
    u = v[f[:, 1]] - v[f[:, 0]]
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    w = np.cross(mesh.face_normals, u)
    return u, w


def _lift(basis: np.ndarray, m2: np.ndarray) -> np.ndarray:
    """2x2 tangent forms (m, 2, 2) as ambient 3x3 tensors ``B M B^T``; basis (m, 3, 2)."""
    return np.einsum("mia,mab,mjb->mij", basis, m2, basis)


def _project(basis: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Ambient 3x3 tensors restricted to the faces' planes: ``B^T T B`` (m, 2, 2)."""
    return np.einsum("mia,mij,mjb->mab", basis, t, basis)


def _second_forms(mesh: TriMesh) -> tuple[np.ndarray, np.ndarray]:
    """Per face, the fitted 2x2 second fundamental form in its tangent basis, and that basis
    (m, 3, 2): see :func:`curvature_tensors`."""
    v, f, n = mesh.vertices, mesh.faces, vertex_normals_max(mesh)
    bu, bv = _face_frames(mesh)
    rows, rhs = [], []
    for i, j in ((0, 1), (1, 2), (2, 0)):
        e, dn = v[f[:, j]] - v[f[:, i]], n[f[:, j]] - n[f[:, i]]
        eu, ev = np.einsum("ij,ij->i", e, bu), np.einsum("ij,ij->i", e, bv)
        du, dv = np.einsum("ij,ij->i", dn, bu), np.einsum("ij,ij->i", dn, bv)
        z = np.zeros_like(eu)
        # [eu ev 0; 0 eu ev] @ (a, b, c) = (du, dv), S = [[a, b], [b, c]]
        rows += [np.stack([eu, ev, z], -1), np.stack([z, eu, ev], -1)]
        rhs += [du, dv]
    a = np.stack(rows, 1)  # (m, 6, 3)
    y = np.stack(rhs, 1)  # (m, 6)
    sol = np.linalg.solve(np.einsum("mki,mkj->mij", a, a), np.einsum("mki,mk->mi", a, y)[..., None])[..., 0]
    s = np.stack([np.stack([sol[:, 0], sol[:, 1]], -1), np.stack([sol[:, 1], sol[:, 2]], -1)], 1)  # (m, 2, 2)
    return s, np.stack([bu, bv], -1)


def vertex_normals_max(mesh: TriMesh) -> np.ndarray:
    """Unit vertex normals with Max's weights (1999): the sum over a vertex's faces of
    ``e1 x e2 / (|e1|^2 |e2|^2)`` (its two edges there), exact for vertices on a sphere."""
    v, f = mesh.vertices, mesh.faces
    out = np.zeros_like(v)
    for k in range(3):
        a, b, c = f[:, k], f[:, (k + 1) % 3], f[:, (k + 2) % 3]
        e1, e2 = v[b] - v[a], v[c] - v[a]
        w = np.cross(e1, e2) / (np.einsum("ij,ij->i", e1, e1) * np.einsum("ij,ij->i", e2, e2))[:, None]
        np.add.at(out, a, w)
    return out / np.maximum(np.linalg.norm(out, axis=1, keepdims=True), 1e-300)


def curvature_tensors(mesh: TriMesh) -> np.ndarray:
    """The second fundamental form per face, as a symmetric 3x3 tensor in the ambient frame.

    Per face, the symmetric 2x2 ``S`` (in a tangent basis) that best maps the face's edges
    to the changes of the vertex normals (:func:`vertex_normals_max`) along them, least
    squares over the three edges (Rusinkiewicz, "Estimating curvatures and their
    derivatives on triangle meshes", 2004);
    returned as ``B S B^T`` with ``B`` the face's tangent basis. Its eigenvalues on the face
    are the principal curvatures (1 / radius: a sphere of radius r gives ``1 / r`` twice).

    Parameters
    ----------
    mesh : TriMesh

    Returns
    -------
    ndarray, shape (n_faces, 3, 3)

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> sphere = geodesia.TriMesh.icosphere(3)          # radius 1
    >>> k = np.linalg.eigvalsh(curvature_tensors(sphere))[:, 1:]   # the two tangent ones
    >>> bool(np.allclose(k, 1.0, atol=1e-6))
    True
    """
    if not isinstance(mesh, TriMesh):
        raise TypeError(f"mesh: expected a TriMesh, got {type(mesh).__name__}")
    s, basis = _second_forms(mesh)
    return _lift(basis, s)


def curvature_metric(mesh: TriMesh, *, anisotropy: float = 4.0, floor: float = 0.05, smooth: int = 2) -> MeshMetric:
    """The curvature sizing field of a surface as a per-face tensor :class:`MeshMetric`.

    ``M = |II|`` on each face's plane (absolute principal curvatures), the smaller
    eigenvalue raised to at least ``1 / anisotropy`` of the larger and both to at least
    ``floor`` times the mesh's mean largest curvature (flat parts get vertices too),
    averaged ``smooth`` times over the faces sharing a vertex.

    Parameters
    ----------
    mesh : TriMesh
    anisotropy : float
        Largest ratio of the metric's eigenvalues (>= 1; 1: isotropic, sized by ``|k|max``).
    floor : float
        In (0, 1]: the floor relative to the mean largest curvature.
    smooth : int
        Averaging passes (face -> vertex -> face, area-weighted).

    Returns
    -------
    MeshMetric

    Examples
    --------
    >>> import geodesia
    >>> curvature_metric(geodesia.TriMesh.icosphere(2))
    MeshMetric(TriMesh(n_vertices=162, n_faces=320), tensors, unfolding=True)
    """
    aniso = as_positive("anisotropy", anisotropy)
    if aniso < 1:
        raise ValueError(f"anisotropy: expected a ratio >= 1, got {anisotropy}")
    fl = as_positive("floor", floor)
    if fl > 1:
        raise ValueError(f"floor: expected a value in (0, 1], got {floor}")
    passes = as_int("smooth", smooth, low=0)
    if not isinstance(mesh, TriMesh):
        raise TypeError(f"mesh: expected a TriMesh, got {type(mesh).__name__}")
    s, basis = _second_forms(mesh)
    w, q = np.linalg.eigh(s)
    k = np.abs(w)
    kmax = k.max(axis=1)
    low = fl * float(np.mean(kmax)) if np.mean(kmax) > 0 else 1.0
    k = np.maximum(k, np.maximum(kmax / aniso, low)[:, None])
    m2 = np.einsum("mab,mb,mcb->mac", q, k, q)
    if passes:
        f = mesh.faces
        area = mesh.face_areas
        rows = f.ravel()
        cols = np.repeat(np.arange(mesh.n_faces), 3)
        incid = sparse.csr_matrix((np.repeat(area, 3), (rows, cols)), shape=(mesh.n_vertices, mesh.n_faces))
        to_vertex = sparse.diags(1.0 / np.maximum(np.asarray(incid.sum(axis=1)).ravel(), 1e-300)) @ incid
        to_face = sparse.csr_matrix((np.full(rows.size, 1.0 / 3.0), (cols, rows)), shape=(mesh.n_faces, mesh.n_vertices))
        t3 = _lift(basis, m2).reshape(mesh.n_faces, 9)
        for _ in range(passes):
            t3 = to_face @ (to_vertex @ t3)
        m2 = _project(basis, t3.reshape(-1, 3, 3))
    return MeshMetric(mesh, tensors=_lift(basis, m2))


def remesh_surface(mesh: TriMesh, n: int, *, anisotropy: float = 4.0, floor: float = 0.05, relax: int = 0) -> TriMesh:
    """Remesh a surface into ``n`` vertices adapted to its curvature (anisotropic).

    Farthest-point samples and their geodesic Delaunay faces in :func:`curvature_metric`
    (:func:`geodesia.geodesic_remesh` on it): vertices gather where the surface bends and
    stretch along its flatter direction, so the piecewise-linear surface stays closer to the
    input than a uniform remesh of the same size (``benchmarks/RESULTS_meshing.md``: the
    Hausdorff distances side by side).

    Parameters
    ----------
    mesh : TriMesh
        A connected manifold surface.
    n : int
        Vertices of the result.
    anisotropy, floor
        As for :func:`curvature_metric`.
    relax : int
        Lloyd iterations in the metric (as :func:`geodesia.geodesic_remesh`).

    Returns
    -------
    TriMesh

    Raises
    ------
    ValueError
        As :func:`geodesia.geodesic_remesh` (too few samples for the surface's features).

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> sphere = geodesia.TriMesh.icosphere(4)
    >>> capsule = geodesia.TriMesh(sphere.vertices * [1.0, 1.0, 3.0], sphere.faces)
    >>> remesh_surface(capsule, 300).n_vertices
    300
    """
    metric = curvature_metric(mesh, anisotropy=anisotropy, floor=floor)
    count = as_int("n", n, low=3)
    levels = 0  # ragged Voronoi cells of a few vertices have no manifold dual: subdivide first,
    while mesh.n_vertices * 4**levels < MIN_CELL * count and levels < 3:  # as geodesic_remesh does
        levels += 1
    return geodesic_remesh(metric.subdivide(levels) if levels else metric, count, relax=relax)
