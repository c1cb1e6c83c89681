"""Graph and cotangent Laplacians, vertex areas and mass matrices of triangle meshes.

Sign convention: every Laplacian here is **positive semi-definite**, ``L = D - W`` with
``W`` the symmetric edge weights and ``D = diag(W 1)`` (as in Peyre's course and
robust-laplacian; libigl's ``cotmatrix`` is ``-L``). The discrete Dirichlet energy is
``0.5 f^T L f``, and ``L f = lambda M f`` approximates ``-Delta f = lambda f``: on the
unit sphere the generalized eigenvalues of the cotangent Laplacian ``L`` with the mixed
(Voronoi) mass matrix ``M`` tend to ``l (l + 1)``.

The cotangent weights and the vertex areas depend on the edge lengths only; the
``*_from_lengths`` functions take them as arrays, so that an intrinsic triangulation
(:mod:`geodesia.surface.intrinsic`) reuses the same formulas.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import scipy.sparse as sp

from .._validate import as_numeric
from ..mesh.trimesh import TriMesh

__all__ = [
    "adjacency_weights",
    "averaging_operator",
    "check_mesh",
    "cotan_weights_from_lengths",
    "dirichlet_energy",
    "laplacian",
    "mass_matrix",
    "triangle_areas_from_lengths",
    "vertex_areas",
    "vertex_areas_from_lengths",
]

WeightKind = Literal["combinatorial", "distance", "cotan"]
Normalization = Literal["none", "random_walk", "symmetric"]
AreaKind = Literal["barycentric", "mixed"]
_WEIGHT_KINDS = ("combinatorial", "distance", "cotan")
_NORMALIZATIONS = ("none", "random_walk", "symmetric")
_AREA_KINDS = ("barycentric", "mixed")


def check_mesh(mesh: object) -> TriMesh:
    """``mesh`` itself when it is a :class:`~geodesia.TriMesh`; ``TypeError`` otherwise."""
    if not isinstance(mesh, TriMesh):
        raise TypeError(f"mesh: expected a geodesia.TriMesh, got {type(mesh).__name__}")
    return mesh


def _check_choice(name: str, value: object, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name}: expected one of {', '.join(map(repr, choices))}, got {value!r}")
    return value


def triangle_areas_from_lengths(corner_lengths: np.ndarray) -> np.ndarray:
    """Triangle areas from their three side lengths (Kahan's stable Heron formula).

    Parameters
    ----------
    corner_lengths : ndarray, shape (m, 3)
        Side lengths of each triangle (any order).

    Returns
    -------
    ndarray, shape (m,)
        The areas; 0 for triangles that violate the triangle inequality.

    Examples
    --------
    >>> import numpy as np
    >>> float(triangle_areas_from_lengths(np.array([[3.0, 4.0, 5.0]]))[0])
    6.0
    """
    s = -np.sort(-np.asarray(corner_lengths, dtype=np.float64), axis=1)  # a >= b >= c
    a, b, c = s[:, 0], s[:, 1], s[:, 2]
    q = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c))
    return 0.25 * np.sqrt(np.maximum(q, 0.0))


def _corner_cotangents(corner_lengths: np.ndarray) -> np.ndarray:
    """cot of each corner angle, (m, 3): (a^2 + b^2 - c^2) / (4 A) with c the opposite side."""
    c = np.asarray(corner_lengths, dtype=np.float64)
    sq = c * c
    adjacent = sq[:, [1, 2, 0]] + sq[:, [2, 0, 1]]
    area = triangle_areas_from_lengths(c)
    return (adjacent - sq) / (4.0 * area[:, None])


def _check_lengths(faces: np.ndarray, corner_lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    f = np.asarray(faces, dtype=np.int64)
    c = np.asarray(corner_lengths, dtype=np.float64)
    if f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"faces: expected shape (m, 3), got {f.shape}")
    if c.shape != f.shape:
        raise ValueError(f"corner_lengths: expected shape {f.shape} (one length per corner), got {c.shape}")
    return f, c


def cotan_weights_from_lengths(faces: np.ndarray, corner_lengths: np.ndarray, n_vertices: int) -> sp.csr_matrix:
    """Cotangent edge weights ``(cot alpha + cot beta) / 2`` from the edge lengths alone.

    Parameters
    ----------
    faces : ndarray of int, shape (m, 3)
        Triangles.
    corner_lengths : ndarray, shape (m, 3)
        Length of the edge opposite each corner: ``corner_lengths[f, k]`` is the length
        of the edge from ``faces[f, k + 1]`` to ``faces[f, k + 2]`` (indices mod 3), as
        :attr:`TriMesh.corner_lengths`.
    n_vertices : int
        Size of the matrix.

    Returns
    -------
    scipy.sparse.csr_matrix, shape (n, n)
        Symmetric, zero diagonal; an edge in one face (on the boundary) gets one
        cotangent. Weights are negative where the two opposite angles sum above pi.
        Parallel edges (two edges joining the same vertices, as intrinsic triangulations
        may have) add up; self-edges are left out.

    Examples
    --------
    >>> import numpy as np
    >>> W = cotan_weights_from_lengths(np.array([[0, 1, 2]]), np.array([[1.0, 1.0, 2 ** 0.5]]), 3)
    >>> np.round(W.toarray(), 12) + 0.0  # the right angle at vertex 2 weighs edge (0, 1) by cot(pi/2) = 0
    array([[0. , 0. , 0.5],
           [0. , 0. , 0.5],
           [0.5, 0.5, 0. ]])
    """
    f, c = _check_lengths(faces, corner_lengths)
    half = 0.5 * _corner_cotangents(c)
    i = f[:, [1, 2, 0]].reshape(-1)
    j = f[:, [2, 0, 1]].reshape(-1)
    w = half.reshape(-1)
    keep = i != j  # an intrinsic triangulation may hold self-edges: (f_i - f_i)^2 = 0
    i, j, w = i[keep], j[keep], w[keep]
    W = sp.coo_matrix((np.concatenate([w, w]), (np.concatenate([i, j]), np.concatenate([j, i]))), shape=(n_vertices,) * 2)
    return W.tocsr()


def vertex_areas_from_lengths(
    faces: np.ndarray, corner_lengths: np.ndarray, n_vertices: int, kind: AreaKind = "mixed"
) -> np.ndarray:
    """Area of each vertex's dual cell from the edge lengths alone (see :func:`vertex_areas`).

    Examples
    --------
    >>> import numpy as np
    >>> vertex_areas_from_lengths(np.array([[0, 1, 2]]), np.array([[4.0, 3.0, 5.0]]), 3).tolist()
    [1.5, 1.5, 3.0]
    """
    f, c = _check_lengths(faces, corner_lengths)
    _check_choice("kind", kind, _AREA_KINDS)
    area = triangle_areas_from_lengths(c)
    if kind == "barycentric":
        share = np.repeat(area[:, None] / 3.0, 3, axis=1)
    else:
        cot = _corner_cotangents(c)
        sq = c * c
        # Voronoi part of corner k: (|e_{k+1}|^2 cot_{k+1} + |e_{k+2}|^2 cot_{k+2}) / 8
        share = (sq[:, [1, 2, 0]] * cot[:, [1, 2, 0]] + sq[:, [2, 0, 1]] * cot[:, [2, 0, 1]]) / 8.0
        obtuse_corner = cot < 0
        obtuse_face = obtuse_corner.any(axis=1)
        fallback = np.where(obtuse_corner, 0.5, 0.25) * area[:, None]
        share = np.where(obtuse_face[:, None], fallback, share)
    return np.bincount(f.reshape(-1), weights=share.reshape(-1), minlength=n_vertices)


def adjacency_weights(mesh: TriMesh, kind: WeightKind = "cotan") -> sp.csr_matrix:
    """Symmetric edge weights ``W`` of a mesh, zero diagonal.

    Parameters
    ----------
    mesh : TriMesh
        The mesh.
    kind : {"combinatorial", "distance", "cotan"}
        ``"combinatorial"``: 1 per edge; ``"distance"``: the inverse edge length;
        ``"cotan"``: ``(cot alpha + cot beta) / 2`` with alpha, beta the angles opposite
        the edge (one cotangent on a boundary edge). Cotangent weights are negative on
        non-Delaunay edges (:func:`~geodesia.surface.intrinsic.intrinsic_delaunay_laplacian`
        gives non-negative ones).

    Returns
    -------
    scipy.sparse.csr_matrix, shape (n, n)

    Examples
    --------
    >>> from geodesia import TriMesh
    >>> square = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> adjacency_weights(square, "combinatorial").toarray().astype(int).tolist()
    [[0, 1, 1, 1], [1, 0, 1, 0], [1, 1, 0, 1], [1, 0, 1, 0]]
    >>> abs(float(adjacency_weights(square)[0, 2])) < 1e-15  # two right angles face the diagonal
    True
    """
    check_mesh(mesh)
    _check_choice("kind", kind, _WEIGHT_KINDS)
    n = mesh.n_vertices
    if kind == "cotan":
        return cotan_weights_from_lengths(mesh.faces, mesh.corner_lengths, n)
    e = mesh.edges
    w = np.ones(len(e)) if kind == "combinatorial" else 1.0 / mesh.edge_lengths
    W = sp.coo_matrix((np.concatenate([w, w]), (np.concatenate([e[:, 0], e[:, 1]]), np.concatenate([e[:, 1], e[:, 0]]))),
                      shape=(n, n))  # fmt: skip
    return W.tocsr()


def _inverse_degrees(W: sp.csr_matrix) -> tuple[np.ndarray, np.ndarray]:
    """The degrees ``W 1`` (positive, see :func:`laplacian`) and their inverses (0 where a
    vertex has no edge)."""
    deg = np.asarray(W.sum(axis=1)).ravel()
    inv = np.zeros_like(deg)
    np.divide(1.0, deg, out=inv, where=deg > 0)
    return deg, inv


def laplacian(mesh: TriMesh, kind: WeightKind = "cotan", normalization: Normalization = "none") -> sp.csr_matrix:
    """The Laplacian of a mesh, positive semi-definite sign convention.

    Parameters
    ----------
    mesh : TriMesh
        The mesh.
    kind : {"combinatorial", "distance", "cotan"}
        Edge weights ``W`` (:func:`adjacency_weights`).
    normalization : {"none", "random_walk", "symmetric"}
        ``"none"``: ``L = D - W`` with ``D = diag(W 1)`` (symmetric, rows summing to 0,
        positive semi-definite when the weights are non-negative; the cotangent one is
        always PSD on a mesh embedded in space); ``"random_walk"``: ``I - D^-1 W``
        (rows summing to 0, not symmetric); ``"symmetric"``: ``I - D^-1/2 W D^-1/2``.
        The degrees are positive for every kind, cotangent included, even where some
        weights are negative: a face adds ``(cot beta + cot gamma) / 2 =
        sin alpha / (2 sin beta sin gamma) > 0`` to the degree of its corner of angle
        alpha. A vertex in no face gets a zero row and column.

    Returns
    -------
    scipy.sparse.csr_matrix, shape (n, n)

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> square = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> laplacian(square).toarray().round(12) + 0.0
    array([[ 1. , -0.5,  0. , -0.5],
           [-0.5,  1. , -0.5,  0. ],
           [ 0. , -0.5,  1. , -0.5],
           [-0.5,  0. , -0.5,  1. ]])
    >>> float(np.abs(laplacian(square, "combinatorial", "random_walk") @ np.ones(4)).max()) < 1e-15
    True
    """
    check_mesh(mesh)
    _check_choice("normalization", normalization, _NORMALIZATIONS)
    W = adjacency_weights(mesh, kind)
    deg, inv = _inverse_degrees(W)
    L = (sp.diags(deg) - W).tocsr()
    if normalization == "none":
        return L
    if normalization == "random_walk":
        return (sp.diags(inv) @ L).tocsr()
    s = sp.diags(np.sqrt(inv))
    return (s @ L @ s).tocsr()


def vertex_areas(mesh: TriMesh, kind: AreaKind = "mixed") -> np.ndarray:
    """The area of each vertex's dual cell; they sum to the surface area.

    Parameters
    ----------
    mesh : TriMesh
        The mesh.
    kind : {"barycentric", "mixed"}
        ``"barycentric"``: a third of each adjacent face; ``"mixed"``: the mixed Voronoi
        cell of Meyer, Desbrun, Schroeder and Barr (2003): the Voronoi area inside
        non-obtuse faces, and half (at the obtuse corner) or a quarter (at the two others)
        of each obtuse face.

    Returns
    -------
    ndarray of float64, shape (n,)
        Zero at vertices in no face.

    Examples
    --------
    >>> from geodesia import TriMesh
    >>> square = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> vertex_areas(square).tolist()
    [0.25, 0.25, 0.25, 0.25]
    >>> vertex_areas(square, "barycentric").round(4).tolist()
    [0.3333, 0.1667, 0.3333, 0.1667]
    """
    check_mesh(mesh)
    return vertex_areas_from_lengths(mesh.faces, mesh.corner_lengths, mesh.n_vertices, kind)


def mass_matrix(mesh: TriMesh, kind: AreaKind = "mixed") -> sp.csr_matrix:
    """The lumped (diagonal) mass matrix ``M = diag(vertex_areas(mesh, kind))``.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> sphere = TriMesh.icosphere(3)
    >>> M = mass_matrix(sphere)
    >>> round(float(M.sum()), 4), round(4 * np.pi, 4)  # the inscribed polyhedron's area
    (12.5065, 12.5664)
    """
    return sp.diags(vertex_areas(mesh, kind), format="csr")


def dirichlet_energy(mesh: TriMesh, f: object, kind: WeightKind = "cotan") -> float:
    """The Dirichlet energy ``0.5 f^T L f`` (summed over columns for f of shape (n, k)).

    With cotangent weights, it is ``0.5 * integral |grad f|^2`` of the piecewise-linear
    interpolant of ``f``.

    Examples
    --------
    >>> from geodesia import TriMesh
    >>> square = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> dirichlet_energy(square, square.vertices[:, 0])  # 0.5 * |grad x|^2 * area
    0.5
    """
    check_mesh(mesh)
    values = as_numeric("f", f).astype(np.float64, copy=False)
    if values.ndim not in (1, 2) or values.shape[0] != mesh.n_vertices:
        raise ValueError(f"f: expected shape ({mesh.n_vertices},) or ({mesh.n_vertices}, k), got {values.shape}")
    L = laplacian(mesh, kind)
    return float(0.5 * np.sum(values * (L @ values)))


def averaging_operator(mesh: TriMesh, kind: WeightKind = "combinatorial") -> sp.csr_matrix:
    """Local averaging ``A = D^-1 W``: row-stochastic, ``(A f)_i`` the weighted mean of f over
    the neighbours of vertex i (so ``laplacian(mesh, kind, "random_walk") = I - A``).

    A vertex in no face keeps its value (its row is the identity's). With cotangent
    weights the rows still sum to 1 but may hold negative entries on obtuse meshes.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> square = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> A = averaging_operator(square)
    >>> (A @ np.array([0.0, 3.0, 0.0, 3.0])).tolist()
    [2.0, 0.0, 2.0, 0.0]
    """
    check_mesh(mesh)
    W = adjacency_weights(mesh, kind)
    _, inv = _inverse_degrees(W)
    isolated = np.diff(W.indptr) == 0
    return (sp.diags(inv) @ W + sp.diags(isolated.astype(np.float64))).tocsr()
