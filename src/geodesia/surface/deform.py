"""Handle-based surface deformation: factorise once, drag the handles many times.

:class:`LaplacianDeformer` takes a mesh and a set of handle vertices; each call of
:meth:`~LaplacianDeformer.deform` with new handle positions returns the deformed vertices.
Every linear system is factorised when the deformer is made
(:class:`~geodesia.surface.factor.DirichletSolver`), so that a call costs back
substitutions (and, for ARAP, one small SVD per vertex per iteration).

Three methods (Botsch and Sorkine 2008, "On linear variational surface deformation
methods"; Botsch, Kobbelt, Pauly, Alliez and Levy 2010, "Polygon mesh processing", ch. 9):

- ``"laplacian"``: the displacement ``d = x - x0`` minimises the thin-plate energy
  ``d^T L M^-1 L d`` (``L`` the Laplacian, ``M`` the mixed Voronoi areas), equivalently
  ``||L x - L x0||^2`` in the ``M^-1`` norm, with ``d`` prescribed at the handles: the
  biharmonic deformation. Linear and smooth at point handles (a harmonic one has a spike
  at each handle); translations are exact, rotations are not (the details do not turn).
- ``"detail"``: multiresolution editing. A smooth base ``B0`` of the rest shape (one
  implicit heat step ``(M + t L) B0 = M x0``, ``t = detail_scale^2``, through the
  handles) carries the details ``x0 - B0`` in local frames (its normal and two tangents);
  the base is deformed as in ``"laplacian"`` and the details are put back in the frames of
  the deformed base, so that bumps follow the turning of the surface.
- ``"arap"``: as-rigid-as-possible (Sorkine and Alexa 2007). The energy
  ``E = sum_i sum_j w_ij |(x_i - x_j) - R_i (x0_i - x0_j)|^2`` (``w`` the edge weights of
  ``kind``, negative cotangent weights clamped to zero: with a negative weight the energy
  is unbounded below and the rest shape stops being its minimum) is minimised by
  alternation: the local step gives each vertex the rotation
  ``R_i`` closest to its weighted edge covariance (an SVD, the reflection fixed by flipping
  the singular vector of the smallest singular value), the global step solves
  ``L x = b(R)`` with the handles fixed. Each step minimises ``E`` over its variables, so
  the energy never increases; :meth:`~LaplacianDeformer.solve` reports it per iteration.
  The first guess is the ``"laplacian"`` deformation (or ``initial``, e.g. the previous
  frame's result while dragging).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp

from .._validate import as_numeric, as_vertex_indices
from ..mesh.trimesh import TriMesh
from .factor import DirichletSolver
from .laplacian import adjacency_weights, check_mesh, vertex_areas

__all__ = ["Deformation", "LaplacianDeformer"]

DeformMethod = Literal["laplacian", "detail", "arap"]
_METHODS = ("laplacian", "detail", "arap")


@dataclass(frozen=True, eq=False, repr=False)
class Deformation:
    """The result of :meth:`LaplacianDeformer.solve`.

    Attributes
    ----------
    vertices : ndarray (n, 3)
        The deformed vertices (the handles at their given positions).
    energy : ndarray
        ARAP: the energy ``min_R E(x, R)`` of the first guess, then after each iteration
        (non-increasing). Empty for the linear methods.
    iterations : int
        ARAP iterations run (0 for the linear methods).
    converged : bool
        ARAP: whether the last iteration moved no vertex by more than ``tol`` times the
        bounding-box diagonal (always True for the linear methods).
    """

    vertices: np.ndarray
    energy: np.ndarray
    iterations: int
    converged: bool

    def __repr__(self) -> str:
        e = f", energy {self.energy[0]:.4g} -> {self.energy[-1]:.4g}" if len(self.energy) else ""
        return f"Deformation({len(self.vertices)} vertices, {self.iterations} iterations{e}, converged={self.converged})"


def _check_handles(mesh: TriMesh, handles: object) -> np.ndarray:
    """Distinct vertex indices, at least one in each connected component."""
    h = as_vertex_indices("handles", handles, mesh.n_vertices, allow_mask=False)
    uniq, counts = np.unique(h, return_counts=True)
    if (counts > 1).any():
        raise ValueError(f"handles: {int((counts > 1).sum())} vertex(es) repeated, the first is {int(uniq[counts > 1][0])}")
    comp = mesh.components
    free = np.setdiff1d(np.unique(comp), comp[h])
    if free.size:
        first = int(np.flatnonzero(comp == free[0])[0])
        raise ValueError(
            f"handles: {free.size} connected component(s) of the mesh have no handle, the first holds vertex {first} "
            "(each component needs at least one handle, or its position is undetermined)"
        )
    return h


def _vertex_frames(x: np.ndarray, faces: np.ndarray, incidence: sp.csr_matrix, ref: np.ndarray) -> np.ndarray:
    """Orthonormal frames (n, 3, 3), rows (normal, tangent, binormal): the area-weighted
    normal, the direction to the reference neighbour projected on the tangent plane, and
    their cross product."""
    a, b, c = x[faces[:, 0]], x[faces[:, 1]], x[faces[:, 2]]
    nrm = incidence @ np.cross(b - a, c - a)
    nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), np.finfo(float).tiny)
    tan = x[ref] - x
    tan -= np.einsum("ij,ij->i", tan, nrm)[:, None] * nrm
    tan /= np.maximum(np.linalg.norm(tan, axis=1, keepdims=True), np.finfo(float).tiny)
    return np.stack([nrm, tan, np.cross(nrm, tan)], axis=1)


class LaplacianDeformer:
    """Deform a mesh by moving handle vertices; construct once, :meth:`deform` many times.

    Parameters
    ----------
    mesh : TriMesh
        The rest shape.
    handles : array_like of int, shape (h,)
        Distinct vertex indices whose positions are given; at least one per connected
        component. Vertices not listed are free (a region kept in place is a set of
        handles left at rest).
    method : {"laplacian", "detail", "arap"}
        See the module's notes. Default ``"arap"``.
    kind : {"cotan", "combinatorial", "distance"}
        Edge weights of the Laplacian and of the ARAP energy
        (:func:`~geodesia.surface.laplacian.adjacency_weights`).
    iterations : int
        ARAP: the most iterations per call (default 50).
    tol : float
        ARAP: stop when no vertex moved by more than ``tol`` times the bounding-box
        diagonal in an iteration (default ``1e-5``).
    detail_scale : float, optional
        ``"detail"``: the length scale of the smooth base (``t = detail_scale^2`` in the
        heat step); default 5 % of the bounding-box diagonal.

    Raises
    ------
    ValueError
        ``handles`` out of range, repeated, or missing from a connected component (the
        message names ``handles``); a bad ``method``, ``kind``, ``iterations``, ``tol`` or
        ``detail_scale``.

    Examples
    --------
    Pull the north pole of a sphere up by 0.5 while a ring of vertices near the south
    pole stays put:

    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> sphere = TriMesh.icosphere(2)
    >>> z = sphere.vertices[:, 2]
    >>> north, fixed = int(np.argmax(z)), np.flatnonzero(z < -0.8)
    >>> handles = np.concatenate([[north], fixed])
    >>> deformer = LaplacianDeformer(sphere, handles, method="arap")
    >>> target = sphere.vertices[handles] + np.r_[[[0, 0, 0.5]], np.zeros((len(fixed), 3))]
    >>> result = deformer.solve(target)
    >>> bool(np.allclose(result.vertices[handles], target)), bool(np.all(np.diff(result.energy) <= 1e-12))
    (True, True)
    >>> bool(np.abs(deformer.deform(sphere.vertices[handles]) - sphere.vertices).max() < 1e-10)  # at rest
    True
    """

    def __init__(
        self,
        mesh: TriMesh,
        handles: object,
        *,
        method: DeformMethod = "arap",
        kind: str = "cotan",
        iterations: int = 50,
        tol: float = 1e-5,
        detail_scale: float | None = None,
    ) -> None:
        check_mesh(mesh)
        if not isinstance(method, str) or method not in _METHODS:
            raise ValueError(f"method: expected one of {', '.join(map(repr, _METHODS))}, got {method!r}")
        self.mesh: TriMesh = mesh
        self.handles: np.ndarray = _check_handles(mesh, handles)
        self.method: str = method
        self.iterations: int = _check_iterations(iterations)
        self.tol: float = _check_positive("tol", tol)
        x0 = mesh.vertices
        self._diagonal = float(np.linalg.norm(np.ptp(x0, axis=0)))
        W = sp.triu(adjacency_weights(mesh, kind), k=1).tocoo()
        self._i, self._j = W.row.astype(np.int64), W.col.astype(np.int64)
        # ARAP: negative cotangent weights (non-Delaunay edges) clamped to zero, or the
        # energy is unbounded below and the rest shape is not its minimum
        self._w = np.maximum(W.data, 0.0) if method == "arap" else W.data
        n, ne = mesh.n_vertices, len(self._w)
        cols = np.concatenate([np.arange(ne), np.arange(ne)])
        rows = np.concatenate([self._i, self._j])
        self._both = sp.csr_matrix((np.ones(2 * ne), (rows, cols)), shape=(n, ne))
        self._signed = sp.csr_matrix((np.concatenate([np.ones(ne), -np.ones(ne)]), (rows, cols)), shape=(n, ne))
        self._kind = kind
        L = (self._signed @ sp.diags(self._w) @ self._signed.T).tocsr()  # D - W
        self._arap = DirichletSolver(L, self.handles) if method == "arap" else None
        self._e0 = x0[self._i] - x0[self._j]
        if method == "detail":
            self._setup_detail(L, vertex_areas(mesh, "mixed"), detail_scale)
        else:
            self._biharmonic = DirichletSolver(_bilaplacian(mesh, kind, L), self.handles)

    def __repr__(self) -> str:
        return f"LaplacianDeformer(method={self.method!r}, n_vertices={self.mesh.n_vertices}, handles={len(self.handles)})"

    def _setup_detail(self, L: sp.csr_matrix, area: np.ndarray, detail_scale: float | None) -> None:
        """The smooth base through the handles, its own biharmonic operator, and the
        details in its frames."""
        scale = 0.05 * self._diagonal if detail_scale is None else _check_positive("detail_scale", detail_scale)
        x0, f = self.mesh.vertices, self.mesh.faces
        smooth = DirichletSolver((sp.diags(area) + scale**2 * L).tocsr(), self.handles)
        self._base = smooth.solve(x0[self.handles], rhs=area[:, None] * x0)
        base = TriMesh(self._base, f, repair=False)
        self._biharmonic = DirichletSolver(_bilaplacian(base, self._kind), self.handles)
        m = len(f)
        self._incidence = sp.csr_matrix((np.ones(3 * m), (f.reshape(-1), np.repeat(np.arange(m), 3))), shape=(len(x0), m))
        self._ref = np.zeros(len(x0), dtype=np.int64)  # a neighbour of each vertex: the next corner of one of its faces
        self._ref[f[:, 0]], self._ref[f[:, 1]], self._ref[f[:, 2]] = f[:, 1], f[:, 2], f[:, 0]
        frames = _vertex_frames(self._base, f, self._incidence, self._ref)
        self._detail = np.einsum("nij,nj->ni", frames, x0 - self._base)

    def _positions(self, handle_positions: object) -> np.ndarray:
        p = as_numeric("handle_positions", handle_positions).astype(np.float64)
        if p.shape != (len(self.handles), 3):
            raise ValueError(f"handle_positions: expected shape ({len(self.handles)}, 3), one row per handle, got {p.shape}")
        if not np.isfinite(p).all():
            raise ValueError("handle_positions: positions must be finite")
        return p

    def _linear(self, p: np.ndarray) -> np.ndarray:
        """The biharmonic deformation: x0 plus the displacement of least thin-plate energy."""
        x0 = self.mesh.vertices
        return x0 + self._biharmonic.solve(p - x0[self.handles])

    def solve(
        self, handle_positions: object, *, iterations: int | None = None, tol: float | None = None, initial: object = None
    ) -> Deformation:
        """Deform with the handles at ``handle_positions`` (h, 3); see :class:`Deformation`.

        ``iterations`` and ``tol`` override the deformer's (ARAP); ``initial`` (n, 3) is the
        ARAP first guess (default: the ``"laplacian"`` deformation), e.g. the previous
        result while dragging; its handle rows are replaced by ``handle_positions``.
        """
        p = self._positions(handle_positions)
        empty = np.zeros(0)
        if self.method == "laplacian":
            return Deformation(self._linear(p), empty, 0, True)
        if self.method == "detail":
            base = self._base + self._biharmonic.solve(p - self._base[self.handles])
            frames = _vertex_frames(base, self.mesh.faces, self._incidence, self._ref)
            x = base + np.einsum("nij,ni->nj", frames, self._detail)
            x[self.handles] = p
            return Deformation(x, empty, 0, True)
        n_iter = self.iterations if iterations is None else _check_iterations(iterations)
        tolerance = self.tol if tol is None else _check_positive("tol", tol)
        x = self._linear(p) if initial is None else self._initial(initial, p)
        return self._arap_iterations(x, p, n_iter, tolerance)

    def deform(self, handle_positions: object, **options: object) -> np.ndarray:
        """The deformed vertices (n, 3): ``solve(handle_positions, **options).vertices``."""
        return self.solve(handle_positions, **options).vertices  # type: ignore[arg-type]

    def _initial(self, initial: object, p: np.ndarray) -> np.ndarray:
        x = as_numeric("initial", initial).astype(np.float64)
        if x.shape != self.mesh.vertices.shape or not np.isfinite(x).all():
            raise ValueError(f"initial: expected finite vertices of shape {self.mesh.vertices.shape}, got {x.shape}")
        x = x.copy()
        x[self.handles] = p
        return x

    def rotations(self, x: np.ndarray) -> np.ndarray:
        """ARAP's local step: the best rotation (n, 3, 3) of each vertex's edges from the
        rest shape to ``x`` (SVD of the weighted covariance, reflections fixed)."""
        e = x[self._i] - x[self._j]
        cov = (self._w[:, None, None] * self._e0[:, :, None] * e[:, None, :]).reshape(-1, 9)
        S = np.asarray(self._both @ cov).reshape(-1, 3, 3)
        U, _, Vt = np.linalg.svd(S)
        flip = np.linalg.det(U) * np.linalg.det(Vt) < 0
        U[flip, :, 2] *= -1  # the singular vector of the smallest singular value
        return np.swapaxes(Vt, 1, 2) @ np.swapaxes(U, 1, 2)

    def energy(self, x: np.ndarray, R: np.ndarray) -> float:
        """The ARAP energy ``sum_i sum_j w_ij |(x_i - x_j) - R_i (x0_i - x0_j)|^2``."""
        e = x[self._i] - x[self._j]
        ri = e - np.einsum("eab,eb->ea", R[self._i], self._e0)
        rj = e - np.einsum("eab,eb->ea", R[self._j], self._e0)
        return float(np.sum(self._w * (np.einsum("ea,ea->e", ri, ri) + np.einsum("ea,ea->e", rj, rj))))

    def _arap_iterations(self, x: np.ndarray, p: np.ndarray, n_iter: int, tol: float) -> Deformation:
        assert self._arap is not None
        R = self.rotations(x)
        energy = [self.energy(x, R)]
        converged, it = False, 0
        while it < n_iter and not converged:
            rot = R[self._i] + R[self._j]
            b = self._signed @ (0.5 * self._w[:, None] * np.einsum("eab,eb->ea", rot, self._e0))
            x_new = self._arap.solve(p, rhs=b)
            converged = float(np.abs(x_new - x).max()) <= tol * self._diagonal
            x, it = x_new, it + 1
            R = self.rotations(x)
            energy.append(self.energy(x, R))
        return Deformation(x, np.asarray(energy), it, converged)


def _bilaplacian(mesh: TriMesh, kind: str, L: sp.csr_matrix | None = None) -> sp.csr_matrix:
    """``L M^-1 L``: the thin-plate (biharmonic) operator, ``M`` the mixed Voronoi areas."""
    if L is None:
        W = adjacency_weights(mesh, kind)
        L = (sp.diags(np.asarray(W.sum(axis=1)).ravel()) - W).tocsr()
    area = vertex_areas(mesh, "mixed")
    inv_area = np.divide(1.0, area, out=np.zeros_like(area), where=area > 0)
    return (L @ sp.diags(inv_area) @ L).tocsr()


def _check_iterations(iterations: object) -> int:
    if isinstance(iterations, bool) or not isinstance(iterations, int | np.integer) or iterations < 0:
        raise ValueError(f"iterations: expected an integer >= 0, got {iterations!r}")
    return int(iterations)


def _check_positive(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating) or not 0 < value < np.inf:
        raise ValueError(f"{name}: expected a finite number > 0, got {value!r}")
    return float(value)
