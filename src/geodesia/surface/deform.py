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
from .operators import WeightKind, adjacency_weights, check_mesh, vertex_areas

__all__ = ["Deformation", "LaplacianDeformer", "fit_rotations"]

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
        (:func:`~geodesia.surface.operators.adjacency_weights`).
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
        kind: WeightKind = "cotan",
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
        L = (self._signed @ sp.diags(W.data) @ self._signed.T).tocsr()  # D - W
        self._arap = None
        if method == "arap":
            self._arap = DirichletSolver((self._signed @ sp.diags(self._w) @ self._signed.T).tocsr(), self.handles)
        self._e0 = x0[self._i] - x0[self._j]
        self._e0_sq = np.einsum("ea,ea->e", self._e0, self._e0)
        self._we0 = self._w[:, None] * self._e0
        self._nonnegative = bool(np.all(self._w >= 0))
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
        try:
            base = TriMesh(self._base, f)
        except ValueError as exc:
            raise ValueError(
                f"detail_scale: the smooth base of scale {scale:g} collapses faces ({exc}); take a smaller scale"
            ) from None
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
        """ARAP's local step: the rotation ``R_i`` (n, 3, 3) that maximises ``tr(R_i S_i)``,
        ``S_i = sum_j w_ij (x0_i - x0_j) (x_i - x_j)^T``: the SVD solution with its
        reflection fixed, found as a unit quaternion (see :func:`fit_rotations`)."""
        return self._local(x)[0]

    def _local(self, x: np.ndarray) -> tuple[np.ndarray, float]:
        """The rotations of :meth:`rotations` and the energy ``min_R E(x, R)``, as
        ``sum_i (sum_j w_ij (|e_ij|^2 + |e0_ij|^2) - 2 tr(R_i S_i))``."""
        e = x[self._i] - x[self._j]
        S = np.asarray(self._both @ (self._we0[:, :, None] * e[:, None, :]).reshape(-1, 9)).reshape(-1, 3, 3)
        sums = self._both @ (self._w * (np.einsum("ea,ea->e", e, e) + self._e0_sq))
        R = fit_rotations(S, 0.5 * sums if self._nonnegative else None)  # sums / 2 bounds tr(R S) when w >= 0
        return R, float(sums.sum() - 2.0 * np.einsum("nab,nba->", R, S))

    def energy(self, x: np.ndarray, R: np.ndarray) -> float:
        """The ARAP energy ``sum_i sum_j w_ij |(x_i - x_j) - R_i (x0_i - x0_j)|^2``."""
        e = x[self._i] - x[self._j]
        ri = e - np.einsum("eab,eb->ea", R[self._i], self._e0)
        rj = e - np.einsum("eab,eb->ea", R[self._j], self._e0)
        return float(np.sum(self._w * (np.einsum("ea,ea->e", ri, ri) + np.einsum("ea,ea->e", rj, rj))))

    def _arap_iterations(self, x: np.ndarray, p: np.ndarray, n_iter: int, tol: float) -> Deformation:
        assert self._arap is not None
        R, e = self._local(x)
        energy = [e]
        converged, it = False, 0
        while it < n_iter and not converged:
            rot = R[self._i] + R[self._j]
            b = self._signed @ (0.5 * np.einsum("eab,eb->ea", rot, self._we0))
            x_new = self._arap.solve(p, rhs=b)
            converged = float(np.abs(x_new - x).max()) <= tol * self._diagonal
            x, it = x_new, it + 1
            R, e = self._local(x)
            energy.append(e)
        return Deformation(x, np.asarray(energy), it, converged)


def _minors(v: list[np.ndarray], w: list[np.ndarray]) -> dict[tuple[int, int], np.ndarray]:
    """The 2 x 2 minors ``v_k w_l - v_l w_k`` (k < l) of two rows of 4-vectors (per item)."""
    return {(k, m): v[k] * w[m] - v[m] * w[k] for k in range(4) for m in range(k + 1, 4)}


def _orthogonal(u: list[np.ndarray], minors: dict[tuple[int, int], np.ndarray]) -> np.ndarray:
    """(4, n): the vector orthogonal to ``u`` and to the two rows of ``minors`` (the
    cofactors of a 4 x 4 matrix along one row)."""
    out = []
    for i in range(4):
        a, b, c = (k for k in range(4) if k != i)
        out.append((-1) ** i * (u[a] * minors[(b, c)] - u[b] * minors[(a, c)] + u[c] * minors[(a, b)]))
    return np.stack(out)


def fit_rotations(S: np.ndarray, upper: np.ndarray | None = None) -> np.ndarray:
    """The rotations ``R`` (n, 3, 3) maximising ``tr(R S)`` for a stack of 3 x 3 matrices
    ``S`` (n, 3, 3): ``R = V U^T`` from ``S = U Sigma V^T`` with the reflection fixed.

    Horn's quaternion form (1987): the best rotation is the unit quaternion of the largest
    eigenvalue of a symmetric traceless 4 x 4 matrix ``N(S)``; the eigenvalue is the
    largest root of its characteristic quartic, found by Newton's method from above
    (Theobald 2005, "QCP"), and the eigenvector is the longest of the four cofactor
    vectors of ``N - lambda I``. Vectorised over the stack, about 5 times faster than a
    batched ``numpy.linalg.svd``; the few matrices whose top eigenvalue is (nearly)
    double, where the quaternion is ill-determined, go through the SVD.

    ``upper`` is an upper bound of ``max tr(R S)`` per matrix (default
    ``sqrt(3) |S|_F``, always one).

    Examples
    --------
    >>> import numpy as np
    >>> a = np.random.default_rng(0).normal(size=(5, 3))
    >>> R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    >>> S = (a.T @ (a @ R.T))[None]  # sum of a_k (R a_k)^T
    >>> bool(np.abs(fit_rotations(S)[0] - R).max() < 1e-12)
    True
    """
    s = S.reshape(-1, 9).T
    xx, xy, xz, yx, yy, yz, zx, zy, zz = s
    rows = [[xx + yy + zz, yz - zy, zx - xz, xy - yx], [yz - zy, xx - yy - zz, xy + yx, zx + xz],
            [zx - xz, xy + yx, yy - xx - zz, yz + zy], [xy - yx, zx + xz, yz + zy, zz - xx - yy]]  # fmt: skip
    c2 = -2.0 * np.einsum("in,in->n", s, s)
    c1 = -8.0 * (xx * (yy * zz - yz * zy) - xy * (yx * zz - yz * zx) + xz * (yx * zy - yy * zx))
    top, bottom = _minors(rows[0], rows[1]), _minors(rows[2], rows[3])
    c0 = (top[(0, 1)] * bottom[(2, 3)] - top[(0, 2)] * bottom[(1, 3)] + top[(0, 3)] * bottom[(1, 2)]
          + top[(1, 2)] * bottom[(0, 3)] - top[(1, 3)] * bottom[(0, 2)] + top[(2, 3)] * bottom[(0, 1)])  # det N
    lam = np.sqrt(3.0 * -0.5 * c2)
    if upper is not None:
        lam = np.minimum(lam, upper)
    todo = np.arange(len(lam))
    for _ in range(60):  # Newton from above: monotone to the largest root of the quartic
        lt = lam[todo]
        p = ((lt * lt + c2[todo]) * lt + c1[todo]) * lt + c0[todo]
        dp = (4.0 * lt * lt + 2.0 * c2[todo]) * lt + c1[todo]
        step = np.divide(p, dp, out=np.zeros_like(p), where=dp > 0)
        lam[todo] = lt - step
        todo = todo[np.abs(step) > 1e-14 * np.abs(lt)]
        if todo.size == 0:
            break
    A = [[r[k] - lam if k == i else r[k] for k in range(4)] for i, r in enumerate(rows)]
    m01, m23 = _minors(A[0], A[1]), _minors(A[2], A[3])
    cand = np.stack([_orthogonal(A[1], m23), _orthogonal(A[0], m23), _orthogonal(A[3], m01), _orthogonal(A[2], m01)])
    norms = np.sqrt(np.einsum("cin,cin->cn", cand, cand))
    best, idx = np.argmax(norms, axis=0), np.arange(len(lam))
    q = cand[best, :, idx] / np.maximum(norms[best, idx], np.finfo(float).tiny)[:, None]
    w, x, y, z = q.T
    R = np.stack([w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y),
                  2 * (y * x + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x),
                  2 * (z * x - w * y), 2 * (z * y + w * x), w * w - x * x - y * y + z * z], axis=1).reshape(-1, 3, 3)  # fmt: skip
    weak = np.flatnonzero(norms[best, idx] <= 1e-6 * np.maximum(np.abs(lam), np.finfo(float).tiny) ** 3)
    if weak.size:
        U, _, Vt = np.linalg.svd(S[weak])
        U[np.linalg.det(U) * np.linalg.det(Vt) < 0, :, 2] *= -1  # the singular vector of the smallest singular value
        R[weak] = np.swapaxes(Vt, 1, 2) @ np.swapaxes(U, 1, 2)
    return R


def _bilaplacian(mesh: TriMesh, kind: WeightKind, L: sp.csr_matrix | None = None) -> sp.csr_matrix:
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
