"""The MIPS energy of a map of a surface into the plane (:class:`MIPSEnergy`) and its
descent without flips (:func:`minimize_mips`), which the ``"conformal"``
parameterization runs.

The MIPS energy (Hormann and Greiner 2000) of a face is ``sigma1/sigma2 + sigma2/sigma1``
(at least 2, equal for a similarity; the singular values of
:mod:`geodesia.surface.measures`), weighted by the face's area: it is smooth, invariant
under similarities of the plane, and infinite as a face collapses, so a descent that
never lets a face's orientation flip (:func:`collapse_step`, after Smith and Schaefer
2015) stays a valid map.
"""

from __future__ import annotations

from functools import cached_property
from typing import Literal

import numpy as np
import scipy.sparse as sp

from .._validate import as_vertex_indices
from ..mesh.trimesh import TriMesh
from .factor import DirichletSolver, SparseSolver
from .measures import as_uv, face_frames
from .operators import laplacian

__all__ = ["MIPSEnergy", "collapse_step", "minimize_mips"]

def _projected_mips_hessian(jac: np.ndarray) -> np.ndarray:
    """Per face, the Hessian (4 x 4, J row-major) of ``sigma1/sigma2 + sigma2/sigma1`` with its
    negative eigenvalues set to 0, from the analytic eigensystem of 2-D isotropic energies
    (Smith, De Goes and Kim 2019): ``J = U diag(s1, s2) V^T``; the twist and flip modes
    ``U [[0, -+1], [1, 0]] V^T / sqrt 2`` have eigenvalues ``-(s1 - s2)^2 / (s1 s2)^2`` and
    ``(s1 + s2)^2 / (s1 s2)^2``, the two scaling modes ``U diag(e) V^T`` those of the 2 x 2
    Hessian in (s1, s2)."""
    a, b, c, d = jac.T
    e, f, g, h = (a + d) / 2, (a - d) / 2, (c + b) / 2, (c - b) / 2
    s1, s2 = np.hypot(e, h) + np.hypot(f, g), np.hypot(e, h) - np.hypot(f, g)  # s2 > 0: not flipped
    a1, a2 = np.arctan2(g, f), np.arctan2(h, e)  # U = rot((a2 + a1) / 2), V^T = rot((a2 - a1) / 2)
    p1, p2 = s1 * s1, s2 * s2
    h11, h22, h12 = 2 * s2 / (p1 * s1), 2 * s1 / (p2 * s2), -(1 / p1 + 1 / p2)
    mid, rad = 0.5 * (h11 + h22), np.hypot(0.5 * (h11 - h22), h12)
    theta = 0.5 * np.arctan2(2 * h12, h11 - h22)
    lam = np.stack([-((s1 - s2) ** 2) / (p1 * p2), (s1 + s2) ** 2 / (p1 * p2), mid + rad, mid - rad], axis=1)
    # vec(U D V^T) in closed form: U V^T = rot(a2), U diag(1, -1) V^T = rot(a1) diag(1, -1)
    cp, sp_, cg, sg = np.cos(a2), np.sin(a2), np.cos(a1), np.sin(a1)
    same, other = np.stack([cp, -sp_, sp_, cp], 1), np.stack([cg, sg, sg, -cg], 1)
    r = np.sqrt(0.5)
    ct, st = np.cos(theta)[:, None], np.sin(theta)[:, None]
    q = np.stack([
        r * np.stack([-sp_, -cp, cp, -sp_], 1),  # twist: U rot(90 deg) V^T / sqrt 2
        r * np.stack([-sg, cg, cg, sg], 1),  # flip: U [[0, 1], [1, 0]] V^T / sqrt 2
        0.5 * ((ct + st) * same + (ct - st) * other),  # U diag(cos, sin) V^T
        0.5 * ((ct - st) * same - (st + ct) * other),  # U diag(-sin, cos) V^T
    ], axis=1)
    return (q.transpose(0, 2, 1) * np.maximum(lam, 0.0)[:, None, :]) @ q


class MIPSEnergy:
    """The area-weighted MIPS energy of maps of one mesh, its gradient, and safe steps.

    ``E(uv) = sum_f A_f (sigma1/sigma2 + sigma2/sigma1)``, computed as
    ``A_f D_f / a_f`` with ``D_f`` the face's cotangent Dirichlet energy of the map (times
    2) and ``a_f`` its signed image area: ``E >= 2 sum_f A_f``, with equality exactly for a
    similarity of every face. Infinite when a face is flipped.

    Parameters
    ----------
    mesh : TriMesh
        The surface; its cotangents and areas are computed once.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> m = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> energy = MIPSEnergy(m)
    >>> round(energy.value(m.vertices[:, :2] * 5), 12)  # a similarity: 2 * total area
    2.0
    >>> value, grad = energy.value_and_gradient(m.vertices[:, :2] * [2, 1])
    >>> value, bool(np.allclose(grad.sum(axis=0), 0))  # 2.5 per unit area; translations keep E
    (2.5, True)
    >>> energy.max_step(m.vertices[:, :2], np.array([[0, 0], [0, 0], [-2.0, -2], [0, 0]]))  # corner 2 crosses 0-1-3 at t=1/2
    0.5
    """

    def __init__(self, mesh: TriMesh) -> None:
        if not isinstance(mesh, TriMesh):
            raise TypeError(f"mesh: expected a geodesia.TriMesh, got {type(mesh).__name__}")
        self.faces = mesh.faces
        self.n_vertices = mesh.n_vertices
        self.areas = mesh.face_areas
        sq = mesh.corner_lengths**2
        # cot of corner k = (a^2 + b^2 - c^2) / (4 A), c the opposite side
        self.cot = (sq[:, [1, 2, 0]] + sq[:, [2, 0, 1]] - sq) / (4 * self.areas[:, None])
        p = face_frames(mesh)
        e = p[:, [2, 0, 1]] - p[:, [1, 2, 0]]  # edge opposite corner k, in the face's frame
        #: gradient (m, 3, 2) of each corner's hat function in the face's frame: rot90(e_k) / (2 A)
        self.grads = np.stack([-e[..., 1], e[..., 0]], axis=-1) / (2 * self.areas[:, None, None])
        m, n = len(self.faces), self.n_vertices
        rows = np.arange(3 * m)
        #: (3m, n): ``edge_operator @ uv`` is each face's edge opposite corner k (row 3 f + k),
        #: from corner k + 1 to corner k + 2; ``corner_operator @ uv`` the corners' points
        self.edge_operator = sp.csr_matrix(
            (np.tile([1.0, -1.0], 3 * m), (np.repeat(rows, 2), np.stack([self.faces[:, [2, 0, 1]].ravel(), self.faces[:, [1, 2, 0]].ravel()], 1).ravel())),
            shape=(3 * m, n),
        )
        self.corner_operator = sp.csr_matrix((np.ones(3 * m), (rows, self.faces.ravel())), shape=(3 * m, n))
        self._scatter_edges, self._scatter_corners = self.edge_operator.T.tocsr(), self.corner_operator.T.tocsr()

    def _parts(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        edge = (self.edge_operator @ uv).reshape(-1, 3, 2)  # edge k: from corner k+1 to corner k+2
        dirichlet = 0.5 * np.einsum("fk,fkd->f", self.cot, edge * edge)
        e1, e2 = edge[:, 1], edge[:, 2]  # a = cross(q1 - q0, q2 - q0) / 2, q1 - q0 = e2, q2 - q0 = -e1
        area = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
        return edge, dirichlet, area

    def value(self, uv: np.ndarray) -> float:
        """The energy of ``uv`` (n, 2); ``inf`` if a face is flipped or collapsed."""
        _, dirichlet, area = self._parts(uv)
        if not (area > 0).all():
            return float("inf")
        return float(np.sum(self.areas * dirichlet / area))

    def value_and_gradient(self, uv: np.ndarray) -> tuple[float, np.ndarray]:
        """The energy and its gradient (n, 2) at a map with no flipped face."""
        edge, dirichlet, area = self._parts(uv)
        if not (area > 0).all():
            raise ValueError(f"uv: {int((area <= 0).sum())} flipped face(s); the MIPS energy is infinite there")
        w = self.areas / area
        # E_f = w D_f: d D / d edge_k = cot_k edge_k; d a / d corner k = -rot(edge_k) / 2, rot(x, y) = (y, -x)
        ce = (self.cot * w[:, None])[:, :, None] * edge
        rot = np.stack([edge[..., 1], -edge[..., 0]], axis=-1)
        da = (0.5 * w * dirichlet / area)[:, None, None] * rot
        grad = self._scatter_edges @ ce.reshape(-1, 2) + self._scatter_corners @ da.reshape(-1, 2)
        return float(np.sum(w * dirichlet)), grad

    def hessian(self, uv: np.ndarray, free: np.ndarray | None = None) -> sp.csr_matrix:
        """The energy's Hessian at ``uv``, each face's part projected onto the positive
        semi-definite matrices (projected Newton): 2n x 2n, on the stacked coordinates
        ``[u; v]`` (vertex i's u at row i, its v at row n + i); with ``free`` (increasing
        stacked indices), only the block ``H[free][:, free]``, assembled directly."""
        m, n = len(self.faces), self.n_vertices
        q = uv[self.faces]
        jac = (q.transpose(0, 2, 1) @ self.grads).reshape(m, 4)  # J = [[a, b], [c, d]] row-major
        a, b, c, d = jac.T
        det = a * d - b * c
        if not (det > 0).all():
            raise ValueError(f"uv: {int((det <= 0).sum())} flipped face(s); the MIPS energy is infinite there")
        h = _projected_mips_hessian(jac)
        dj = self._jacobian_map
        hq = self.areas[:, None, None] * (dj.transpose(0, 2, 1) @ h @ dj)
        free = np.arange(2 * n) if free is None else free
        local = np.full(2 * n, -1, dtype=np.int64)  # COO, summed by scipy
        local[free] = np.arange(len(free))
        dof = local[(self.faces[:, :, None] + n * np.arange(2)).reshape(m, 6)]
        rows, cols = np.broadcast_arrays(dof[:, :, None], dof[:, None, :])
        keep = (rows >= 0) & (cols >= 0)
        return sp.csr_matrix((hq[keep], (rows[keep], cols[keep])), shape=(len(free), len(free)))

    @cached_property
    def _jacobian_map(self) -> np.ndarray:
        """(m, 4, 6): d J / d (corner points), J_rc = sum_i q_ir grad_i,c."""
        m = len(self.faces)
        dj = np.zeros((m, 2, 2, 3, 2))  # (r, c) by (i, s): delta_rs grad_i,c
        for r in range(2):
            dj[:, r, :, :, r] = self.grads.transpose(0, 2, 1)
        return dj.reshape(m, 4, 6)

    def max_step(self, uv: np.ndarray, direction: np.ndarray) -> float:
        """:func:`collapse_step` of ``uv`` along ``direction`` on this mesh's faces."""
        return collapse_step(uv, direction, self.faces)


def collapse_step(uv: np.ndarray, direction: np.ndarray, faces: np.ndarray) -> float:
    """The first ``t > 0`` at which a face of ``uv + t direction`` collapses (``inf`` if none).

    The signed area of each face is a quadratic in ``t``; this is its smallest positive
    root over the faces (Smith and Schaefer 2015). Steps shorter than it keep every
    face's orientation.

    Examples
    --------
    >>> import numpy as np
    >>> collapse_step(np.array([[0.0, 0], [1, 0], [0, 1]]), np.array([[0.0, 0], [0, 0], [0, -2]]), np.array([[0, 1, 2]]))
    0.5
    """
    q, p = uv[faces], direction[faces]
    e1, e2, f1, f2 = q[:, 1] - q[:, 0], q[:, 2] - q[:, 0], p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]  # area: cross(e1, e2) / 2
    a, c = f1[:, 0] * f2[:, 1] - f1[:, 1] * f2[:, 0], e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    b = e1[:, 0] * f2[:, 1] - e1[:, 1] * f2[:, 0] + f1[:, 0] * e2[:, 1] - f1[:, 1] * e2[:, 0]
    disc = b * b - 4 * a * c
    real = disc >= 0
    sq = np.sqrt(np.where(real, disc, 0.0))
    qq = -0.5 * (b + np.copysign(sq, b))  # the stable pair of roots: qq / a and c / qq
    with np.errstate(divide="ignore", invalid="ignore"):
        r1 = np.where(real & (a != 0), qq / a, np.inf)
        r2 = np.where(real & (qq != 0), c / qq, np.inf)
    roots = np.concatenate([r1, r2])
    roots = roots[roots > 0]
    return float(roots.min()) if roots.size else float("inf")


def _lbfgs_direction(g: np.ndarray, pairs: list[tuple[np.ndarray, np.ndarray]], precondition: object, scale: float) -> np.ndarray:
    """The L-BFGS two-loop product ``H g``, ``H0 = scale * P^-1`` (the preconditioner)."""
    q = g.copy()
    alphas = []
    for s, y in reversed(pairs):
        a = float(np.sum(s * q)) / float(np.sum(s * y))
        alphas.append(a)
        q -= a * y
    r = scale * precondition(q)  # type: ignore[operator]
    for (s, y), a in zip(pairs, reversed(alphas)):
        b = float(np.sum(y * r)) / float(np.sum(s * y))
        r += (a - b) * s
    return r


def _initial_hessian(
    energy: MIPSEnergy, mesh: TriMesh, x: np.ndarray, held: np.ndarray, free: np.ndarray, preconditioner: object
) -> object:
    """L-BFGS's ``g -> H0^-1 g`` (zero at the held vertices) for :func:`minimize_mips`'s ``preconditioner``."""
    if isinstance(preconditioner, str) and preconditioner == "hessian":
        solver = _hessian_solver(energy, x, free)
        return lambda g: _on_free(solver, g, free)
    if not (preconditioner in (None, "laplacian") or isinstance(preconditioner, DirichletSolver)):
        raise ValueError(f"preconditioner: expected a DirichletSolver, 'laplacian' or 'hessian', got {preconditioner!r}")
    n = mesh.n_vertices  # a solver on one coordinate (n) or on the stacked [u; v] (2n); the cotangent Laplacian by default
    pre = DirichletSolver(laplacian(mesh, "cotan"), held, symmetric=True) if not isinstance(preconditioner, DirichletSolver) else preconditioner
    if pre.n == n:
        zeros = np.zeros((len(pre.fixed), 2))
        return lambda g: pre.solve(zeros, g)
    if pre.n != 2 * n:
        raise ValueError(f"preconditioner: expected a solver of size {n} or {2 * n}, got {pre.n}")
    zeros1 = np.zeros(len(pre.fixed))
    return lambda g: np.ascontiguousarray(pre.solve(zeros1, g.T.ravel()).reshape(2, n).T)


def _hessian_solver(energy: MIPSEnergy, x: np.ndarray, free: np.ndarray) -> SparseSolver:
    """The factorised projected Hessian at ``x`` on the ``free`` stacked coordinates, with a
    tiny diagonal shift (positive definite)."""
    H = energy.hessian(x, free)
    diagonal = H.diagonal()
    H.setdiag(diagonal + 1e-10 * float(diagonal.mean()))
    return SparseSolver(H, symmetric=True)


def _on_free(solver: SparseSolver, g: np.ndarray, free: np.ndarray) -> np.ndarray:
    """``H^-1 g`` on the ``free`` stacked coordinates of ``g`` (n, 2), zero elsewhere."""
    n = len(g)
    d = np.zeros(2 * n)
    d[free] = solver.solve(g.T.ravel()[free])
    return np.ascontiguousarray(d.reshape(2, n).T)


def _line_search(energy: MIPSEnergy, x: np.ndarray, f: float, d: np.ndarray, slope: float) -> tuple[float, float]:
    """Step ``t`` (and the energy there): at most 0.9 times the first collapse, Armijo-backtracked
    (a step whose change is within the energy's rounding is taken: the last one, see
    :func:`minimize_mips`)."""
    t = min(1.0, 0.9 * energy.max_step(x, d))
    f_new = energy.value(x + t * d)
    noise = 1e-14 * abs(f)  # near the minimum the decrease is below the energy's rounding: take the step
    while not f_new <= f + 1e-4 * t * slope + noise and t > 1e-16:
        t *= 0.5
        f_new = energy.value(x + t * d)
    return t, f_new


def minimize_mips(
    mesh: TriMesh,
    uv: np.ndarray,
    fixed: object,
    *,
    newton: bool = False,
    preconditioner: DirichletSolver | Literal["laplacian", "hessian"] | None = None,
    max_iterations: int = 200,
    tolerance: float = 1e-3,
    memory: int = 8,
) -> tuple[np.ndarray, int]:
    """Minimise the MIPS energy from a map with no flipped face, ``uv[fixed]`` held.

    Each step goes along a descent direction for at most 0.9 times the first step at
    which a face would collapse (:meth:`MIPSEnergy.max_step`), backtracked until the
    energy decreases enough (Armijo): no iterate has a flipped face. The direction is
    L-BFGS's (``memory`` pairs), its initial Hessian the ``preconditioner``'s factorised
    matrix (a :class:`~geodesia.surface.factor.DirichletSolver` on one coordinate, size n,
    or on the stacked coordinates ``[u; v]``, size 2n; ``"laplacian"`` or ``None``: the
    cotangent Laplacian with ``fixed`` pinned; ``"hessian"``: the projected Hessian below
    at the start, factorised once: Newton's model of a start far from conformal at the
    cost of one factorisation), or with ``newton=True`` projected Newton's (the Hessian
    of each face made positive semi-definite, one factorisation per iteration). Hold at least two vertices with a free
    boundary (the energy does not change under similarities).

    Stops after ``max_iterations``, when an iteration removes less than ``tolerance``
    times the energy's excess over its floor ``2 * area`` (a conformal map's value), or at
    the floor.

    Returns
    -------
    uv : ndarray, shape (n, 2)
    iterations : int

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> m = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 0]],
    ...             [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])
    >>> start = m.vertices[:, :2] + [[0, 0], [0, 0], [0, 0], [0, 0], [0.2, 0.1]]
    >>> uv, iterations = minimize_mips(m, start, [0, 1, 2, 3], tolerance=1e-9)
    >>> uv[4].round(6).tolist()  # the centre goes back: the identity is conformal
    [0.5, 0.5]
    """
    energy = MIPSEnergy(mesh)
    held = np.unique(as_vertex_indices("fixed", fixed, mesh.n_vertices, allow_mask=True))
    x = as_uv(uv, mesh.n_vertices).copy()
    free = np.setdiff1d(np.arange(2 * mesh.n_vertices), np.concatenate([held, mesh.n_vertices + held]))
    precondition = None if newton else _initial_hessian(energy, mesh, x, held, free, preconditioner)
    floor = 2.0 * float(mesh.face_areas.sum())
    f, g = energy.value_and_gradient(x)
    g[held] = 0.0
    pairs: list[tuple[np.ndarray, np.ndarray]] = []
    it, scale = 0, 1.0
    while it < max_iterations and f - floor > 1e-14 * floor:
        d = -_on_free(_hessian_solver(energy, x, free), g, free) if precondition is None else -_lbfgs_direction(g, pairs, precondition, scale)
        slope = float(np.sum(g * d))
        if not slope < 0 and pairs:  # L-BFGS lost its way: drop the memory
            pairs, d = [], -scale * precondition(g)  # type: ignore[misc]
            slope = float(np.sum(g * d))
        if not slope < 0:
            break
        t, f_new = _line_search(energy, x, f, d, slope)
        if not f_new <= f + 1e-14 * abs(f):
            break
        x_new = x + t * d
        f_new, g_new = energy.value_and_gradient(x_new)
        g_new[held] = 0.0
        s, y = x_new - x, g_new - g
        sy = float(np.sum(s * y))
        if sy > 1e-30:
            if not pairs and precondition is not None:  # H0's scale, once: s^T y / y^T P^-1 y of the first pair
                scale = sy / float(np.sum(y * precondition(y)))  # type: ignore[operator]
            pairs = (pairs + [(s, y)])[-memory:]
        it += 1
        done = f - f_new <= tolerance * (f - floor)
        x, f, g = x_new, f_new, g_new
        if done:
            break
    return x, it
