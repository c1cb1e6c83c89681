"""Parameterization of disk-topology meshes: a map of the surface onto the plane.

:func:`parameterize` maps a mesh that is a topological disk (:func:`disk_boundary`) to 2-D
coordinates ``uv``, by one of five methods:

- ``"tutte"``: Tutte's barycentric embedding (combinatorial weights), the boundary
  pinned onto a circle or a square. Every face keeps its orientation (Tutte 1963, Floater
  1997: a convex boundary and positive weights give an embedding).
- ``"harmonic"``: the same with cotangent weights (Pinkall and Polthier 1993, Eck et al.
  1995): the discrete harmonic map, closer to conformal, but negative cotangent weights
  (obtuse meshes) can fold faces.
- ``"lscm"``: least-squares conformal maps (Levy, Petitjean, Ray and Maillot 2002), free
  boundary: the piecewise-linear map closest to satisfying the Cauchy-Riemann equations
  on every face, two boundary vertices pinned (the pair farthest apart in 3-D). The
  least-squares matrix is :func:`lscm_residual`, its normal equations :func:`lscm_matrix`;
  the minimiser is found by one sparse factorisation. It can fold faces.
- ``"spectral"``: spectral conformal parameterization (Mullen, Tong, Alliez and Desbrun
  2008): the LSCM energy's generalized eigenvector against the boundary's mass, with no
  pinned vertex (no pins' bias), found by ``eigsh`` in shift-invert mode. Its failure
  mode: nothing in it prevents folds. It flips faces where LSCM does (the 4 of the
  mannequin data set), and on long, thin, curved meshes the eigenvector can fold the
  map over itself (the lowest mode of an elongated domain varies along its length
  only); use ``"conformal"`` when the map must be valid.
- ``"conformal"`` (default): a map with **no flipped face** and LSCM's conformality or
  better. It minimises the MIPS energy
  (:class:`~geodesia.surface.mips.MIPSEnergy`: the area-weighted
  ``sigma1/sigma2 + sigma2/sigma1``, infinite when a face collapses) with every step
  shorter than the first at which a face would collapse (Smith and Schaefer 2015) and an
  Armijo backtracking line search, so that every iterate is a valid map. When the first
  choice (LSCM for a free boundary, the harmonic map for a pinned one) has no flipped
  face, it starts there, with L-BFGS steps preconditioned by that map's own
  factorisation (no new one). Otherwise it starts from Tutte's map (which never has a
  flipped face) moved straight toward the first choice as far as no face collapses
  (after a best-fit similarity for a free boundary), with L-BFGS preconditioned by the
  projected MIPS Hessian there (one factorisation) and ten times the ``tolerance``
  (at most 0.5): a few iterations on a mesh like the mannequin.
  :attr:`Parameterization.start` and :attr:`Parameterization.iterations` say which and
  how many.

Fixed boundaries are laid out by :mod:`geodesia.surface.boundary`; the Laplacians come
from :mod:`geodesia.surface.operators`, the factorisations from
:mod:`geodesia.surface.factor`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..mesh.trimesh import TriMesh
from .boundary import (
    disk_boundary,
    farthest_boundary_pair,
    map_to_circle,
    map_to_square,
)
from .factor import DirichletSolver, SparseSolver
from .measures import Distortion, distortion, face_frames, signed_areas
from .mips import collapse_step, minimize_mips
from .operators import laplacian

__all__ = ["Parameterization", "lscm_matrix", "lscm_residual", "parameterize"]

Method = Literal["tutte", "harmonic", "lscm", "spectral", "conformal"]
BoundaryShape = Literal["circle", "square", "free"]
_METHODS = ("tutte", "harmonic", "lscm", "spectral", "conformal")
_BOUNDARIES = {
    "tutte": ("circle", "square"),
    "harmonic": ("circle", "square"),
    "lscm": ("free",),
    "spectral": ("free",),
    "conformal": ("free", "circle", "square"),
}


@dataclass(frozen=True, eq=False)
class Parameterization:
    """A map of a disk-topology mesh onto the plane, with its distortion.

    Attributes
    ----------
    uv : ndarray, shape (n, 2)
        The plane coordinates of each vertex (read-only).
    method : str
        The method that made it (see :func:`parameterize`).
    boundary : str
        ``"circle"``, ``"square"`` (pinned boundary) or ``"free"``.
    start : str
        For ``"conformal"``: the map it started from (``"lscm"``, ``"harmonic"`` or
        ``"tutte"``); the method itself otherwise.
    iterations : int
        For ``"conformal"``: the MIPS descent's iterations (0 when the start was already
        conformal); 0 otherwise.
    mesh : TriMesh
        The surface.
    distortion : Distortion
        Flips, per-face singular values, conformal and area distortion of the map
        (computed on first use).
    """

    uv: np.ndarray
    method: str
    boundary: str
    start: str
    iterations: int
    mesh: TriMesh = field(repr=False)

    @cached_property
    def distortion(self) -> Distortion:
        """:func:`~geodesia.surface.measures.distortion` of ``uv`` on ``mesh``."""
        return distortion(self.mesh, self.uv)

    def __repr__(self) -> str:
        d = self.distortion
        return (
            f"Parameterization(method={self.method!r}, boundary={self.boundary!r}, n_vertices={len(self.uv)}, "
            f"flipped={d.n_flipped}, mean_conformal={d.mean_conformal:.6g}, iterations={self.iterations})"
        )


def lscm_residual(mesh: TriMesh) -> sp.csr_matrix:
    """Levy et al.'s least-squares matrix ``C`` (2m x 2n): the Cauchy-Riemann residual per face.

    For ``x = [u; v]`` (the u coordinates of the n vertices, then the v ones), rows
    ``2f, 2f + 1`` of ``C x`` are ``sqrt(A_f / 2) (v_x + u_y, v_y - u_x)`` on face f, the
    derivatives taken in the face's own frame
    (:func:`~geodesia.surface.measures.face_frames`): ``|C x|^2`` is the LSCM energy, zero
    exactly when every face is mapped by a similarity that keeps its orientation.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> m = TriMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    >>> C = lscm_residual(m)
    >>> (C @ np.array([0.0, 1, 0, 0, 0, 1])).round(12).tolist()  # (u, v) = (x, y): conformal
    [0.0, 0.0]
    >>> (C @ np.array([0.0, 1, 0, 0, 0, -1])).round(12).tolist()  # (x, -y): v_y - u_x = -2
    [0.0, -1.0]
    """
    if not isinstance(mesh, TriMesh):
        raise TypeError(f"mesh: expected a geodesia.TriMesh, got {type(mesh).__name__}")
    n, f = mesh.n_vertices, mesh.faces
    m = len(f)
    p = face_frames(mesh)
    area = mesh.face_areas[:, None]
    e = p[:, [2, 0, 1]] - p[:, [1, 2, 0]]  # edge opposite corner k
    gx, gy = -e[..., 1] / (2 * area), e[..., 0] / (2 * area)  # gradient of corner k's hat function
    s = np.sqrt(area / 2)
    data = np.stack([np.stack([s * gy, s * gx], 1), np.stack([-s * gx, s * gy], 1)], 1)  # [f, row, u or v, corner]
    rows = np.broadcast_to((2 * np.arange(m)[:, None] + np.arange(2))[:, :, None, None], data.shape)
    cols = np.broadcast_to(f[:, None, None, :] + n * np.arange(2)[None, None, :, None], data.shape)
    return sp.csr_matrix((data.ravel(), (rows.ravel(), cols.ravel())), shape=(2 * m, 2 * n))


def lscm_matrix(mesh: TriMesh) -> sp.csr_matrix:
    """The LSCM energy's matrix ``Q`` (2n x 2n, symmetric positive semi-definite).

    ``0.5 x^T Q x = |C x|^2`` (:func:`lscm_residual`), assembled as the Dirichlet energy
    of the map minus its signed area (Desbrun, Meyer and Alliez 2002; Mullen et al. 2008):
    ``Q = [[L, -B/2], [B/2, L]]`` with ``L`` the cotangent Laplacian and ``B`` the
    antisymmetric adjacency of the boundary edges in their faces' direction (``+1`` from
    i to j). This is ``2 C^T C`` without the u-v couplings of interior edges, which cancel
    exactly: half the non-zeros, a cheaper factorisation. The faces must be consistently
    oriented (the signed area needs it).

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> m = TriMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> Q = lscm_matrix(m)
    >>> Q.shape
    (8, 8)
    >>> x = np.concatenate([m.vertices[:, 0], m.vertices[:, 1]])  # the identity: conformal
    >>> abs(float(x @ Q @ x)) < 1e-12
    True
    >>> mirror = np.concatenate([m.vertices[:, 0], -m.vertices[:, 1]])  # reverses orientation
    >>> round(float(0.5 * mirror @ Q @ mirror), 12)  # Dirichlet energy 1 + area 1
    2.0
    """
    if not isinstance(mesh, TriMesh):
        raise TypeError(f"mesh: expected a geodesia.TriMesh, got {type(mesh).__name__}")
    n = mesh.n_vertices
    corner = np.flatnonzero(np.asarray(mesh.topology.opposite).reshape(-1) < 0)  # the edge opposite is on the boundary
    flat = mesh.faces.reshape(-1)
    i = flat[3 * (corner // 3) + (corner % 3 + 1) % 3]  # the edge runs from corner k+1 to corner k+2
    j = flat[3 * (corner // 3) + (corner % 3 + 2) % 3]
    sign = np.concatenate([np.full(len(i), 0.5), np.full(len(i), -0.5)])  # B / 2: +1/2 at (i, j), -1/2 at (j, i)
    half = sp.csr_matrix((sign, (np.concatenate([i, j]), np.concatenate([j, i]))), shape=(n, n))
    L = laplacian(mesh)
    return sp.bmat([[L, -half], [half, L]], format="csr")


def _choice(name: str, value: object, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name}: expected one of {', '.join(map(repr, choices))}, got {value!r}")
    return value


def _fixed_boundary(mesh: TriMesh, loop: np.ndarray, weights: str, boundary: str, speed: str) -> tuple[np.ndarray, DirichletSolver]:
    """Tutte (combinatorial) or harmonic (cotangent) map, the loop pinned on a circle or square;
    with the factorisation (of the free block of the Laplacian) that made it."""
    pos = map_to_circle(mesh, loop, speed=speed) if boundary == "circle" else map_to_square(mesh, loop, speed=speed)  # type: ignore[arg-type]
    solver = DirichletSolver(laplacian(mesh, weights), loop, symmetric=True)  # type: ignore[arg-type]
    return solver.solve(pos), solver


def _lscm(mesh: TriMesh, loop: np.ndarray) -> tuple[np.ndarray, DirichletSolver]:
    """LSCM, the pins the farthest boundary pair at (0, 0) and (d, 0); with the factorisation
    of the normal equations' free block (stacked coordinates, the pins' four values fixed)."""
    n = mesh.n_vertices
    i, j = farthest_boundary_pair(mesh, loop)
    d = float(np.linalg.norm(mesh.vertices[i] - mesh.vertices[j]))
    solver = DirichletSolver(lscm_matrix(mesh), [i, j, n + i, n + j], symmetric=True)
    x = solver.solve([0.0, d, 0.0, 0.0])
    return np.ascontiguousarray(x.reshape(2, n).T), solver


def _place(uv: np.ndarray, i: int, j: int, d: float) -> np.ndarray:
    """The similarity of ``uv`` that puts vertex i at (0, 0) and vertex j at (d, 0)."""
    z = uv[:, 0] + 1j * uv[:, 1]
    z = (z - z[i]) * (d / (z[j] - z[i]))
    return np.stack([z.real, z.imag], axis=1)


def _to_area(mesh: TriMesh, uv: np.ndarray) -> np.ndarray:
    """``uv`` centred and scaled so that its area is the mesh's, turned counter-clockwise."""
    total = float(signed_areas(uv, mesh.faces).sum())
    if total < 0:
        uv = uv * [1.0, -1.0]
    uv = uv - uv.mean(axis=0)
    return uv * np.sqrt(mesh.face_areas.sum() / abs(total))


def _spectral(mesh: TriMesh, loop: np.ndarray) -> np.ndarray:
    """Mullen et al. 2008: min x^T Q x / x^T B x over maps orthogonal (in B) to translations."""
    n = mesh.n_vertices
    Q = lscm_matrix(mesh)
    seg = np.linalg.norm(mesh.vertices[np.roll(loop, -1)] - mesh.vertices[loop], axis=1)
    mass = np.zeros(n)
    mass[loop] = 0.5 * (seg + np.roll(seg, 1))  # boundary length lumped at the boundary vertices
    B = sp.diags(np.concatenate([mass, mass])).tocsr()
    sigma = -1e-6 * float(Q.diagonal().mean()) / float(mass[loop].mean())  # Q - sigma B is positive definite
    solver = SparseSolver((Q - sigma * B).tocsc(), symmetric=True)
    op = spla.LinearOperator(Q.shape, matvec=solver.solve, dtype=np.float64)
    v0 = np.random.default_rng(0).standard_normal(2 * n)
    _, vecs = spla.eigsh(Q, k=4, M=B, sigma=sigma, OPinv=op, v0=v0)
    # Rayleigh-Ritz on the eigenvectors less the translations (eigenvalues come in pairs: x and rot90 x)
    T = np.zeros((2 * n, 2))
    T[:n, 0] = T[n:, 1] = 1.0
    BT = B @ T
    V = vecs - T @ np.linalg.solve(T.T @ BT, BT.T @ vecs)
    bw, bv = np.linalg.eigh(V.T @ (B @ V))
    W = V @ (bv[:, bw > 1e-9 * bw.max()] / np.sqrt(bw[bw > 1e-9 * bw.max()]))
    _, y = np.linalg.eigh(W.T @ (Q @ W))
    return _to_area(mesh, np.ascontiguousarray((W @ y[:, 0]).reshape(2, n).T))


def _toward(uv: np.ndarray, target: np.ndarray, faces: np.ndarray, free_boundary: bool) -> np.ndarray:
    """``uv`` (no flipped face) moved straight toward ``target`` (the first choice, which has
    flips) for 0.9 times the first step at which a face would collapse; with a free
    boundary, ``uv`` is first fitted to ``target`` by a similarity (least squares)."""
    if free_boundary:
        z, w = uv[:, 0] + 1j * uv[:, 1], target[:, 0] + 1j * target[:, 1]
        zc, wc = z - z.mean(), w - w.mean()
        z = zc * (np.vdot(zc, wc) / np.vdot(zc, zc)) + w.mean()
        uv = np.stack([z.real, z.imag], axis=1)
    d = target - uv
    t = min(1.0, 0.9 * collapse_step(uv, d, faces))
    return uv + t * d


def _conformal(
    mesh: TriMesh, loop: np.ndarray, boundary: str, speed: str, max_iterations: int, tolerance: float
) -> tuple[np.ndarray, str, int]:
    """The start, then the MIPS descent: L-BFGS on the first choice's own factorisation (LSCM,
    or the harmonic map for a pinned boundary) when it has no flip; else Tutte's map moved
    toward the first choice as far as no face collapses, then L-BFGS on the projected
    Hessian there (one factorisation) with ten times the tolerance."""
    ring = "circle" if boundary == "free" else boundary
    if boundary == "free":
        first, solver = _lscm(mesh, loop)
        fixed, start = solver.fixed[:2], "lscm"
    else:
        first, solver = _fixed_boundary(mesh, loop, "cotan", ring, speed)
        fixed, start = loop, "harmonic"
    uv, preconditioner = first, solver
    if not (signed_areas(first, mesh.faces) > 0).all():
        uv, start = _fixed_boundary(mesh, loop, "combinatorial", ring, speed)[0], "tutte"
        bad = int((signed_areas(uv, mesh.faces) <= 0).sum())
        if bad and ring == "square":
            raise ValueError(
                f"mesh: {bad} face(s) with their three vertices on one side of the square (two boundary edges meeting "
                "away from a corner) collapse in any map onto it; use boundary='circle' or 'free'"
            )
        if bad:
            raise ValueError(f"mesh: Tutte's embedding has {bad} collapsed face(s) in floating point (nearly degenerate faces)")
        uv, preconditioner, tolerance = _toward(uv, first, mesh.faces, boundary == "free"), "hessian", min(10 * tolerance, 0.5)
    uv, iterations = minimize_mips(mesh, uv, fixed, preconditioner=preconditioner, max_iterations=max_iterations, tolerance=tolerance)
    if boundary == "free" and start != "lscm":
        i, j = int(fixed[0]), int(fixed[1])
        uv = _place(uv, i, j, float(np.linalg.norm(mesh.vertices[i] - mesh.vertices[j])))
    return uv, start, iterations


def parameterize(
    mesh: TriMesh,
    method: Method = "conformal",
    *,
    boundary: BoundaryShape | None = None,
    speed: Literal["uniform", "chord"] = "chord",
    max_iterations: int = 200,
    tolerance: float = 1e-3,
) -> Parameterization:
    """Map a disk-topology mesh onto the plane (see the module's description of the methods).

    Parameters
    ----------
    mesh : TriMesh
        A topological disk: connected, one boundary loop, Euler characteristic 1,
        consistently oriented faces.
    method : {"tutte", "harmonic", "lscm", "spectral", "conformal"}
        ``"conformal"`` (default) guarantees that no face is flipped.
    boundary : {"circle", "square", "free"}, optional
        ``"circle"`` (unit circle) or ``"square"`` (unit square) pin the boundary loop
        (``"tutte"``, ``"harmonic"``, default ``"circle"``; ``"conformal"`` too);
        ``"free"`` lets it move (``"lscm"``, ``"spectral"`` and, by default, ``"conformal"``).
    speed : {"chord", "uniform"}
        Spacing of a pinned boundary: by 3-D edge length, or even.
    max_iterations, tolerance
        ``"conformal"``: the most L-BFGS iterations, and the stopping rule (an iteration
        that removes less than ``tolerance`` times the MIPS energy's excess over its
        conformal floor is the last).

    Returns
    -------
    Parameterization
        ``uv`` with its :class:`~geodesia.surface.measures.Distortion`. Scale and place:
        unit circle or square for a pinned boundary; LSCM's pins at ``(0, 0)`` and
        ``(d, 0)``, ``d`` their 3-D distance; spectral and conformal maps started from a
        circle are centred with the surface's area (their own shape is free).

    Raises
    ------
    TypeError
        ``mesh`` is not a TriMesh.
    ValueError
        ``mesh`` is not a disk (the message says what it is), or an unknown ``method``,
        ``boundary``, ``speed``, or a boundary the method does not take.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> cap = TriMesh.icosphere(3)
    >>> keep = (cap.vertices[cap.faces][:, :, 2] > 0.2).all(axis=1)  # a spherical cap
    >>> used, faces = np.unique(cap.faces[keep], return_inverse=True)
    >>> disk = TriMesh(cap.vertices[used], faces.reshape(-1, 3))
    >>> p = parameterize(disk)
    >>> p.uv.shape, p.distortion.n_flipped, p.start, round(p.distortion.mean_conformal, 3)
    ((259, 2), 0, 'lscm', 1.041)
    >>> [round(parameterize(disk, m).distortion.mean_conformal, 3) for m in ("tutte", "harmonic", "lscm")]
    [1.186, 1.103, 1.041]
    >>> parameterize(TriMesh.icosphere(1))
    Traceback (most recent call last):
    ...
    ValueError: mesh: a closed surface (no boundary, Euler characteristic 2); cut it to a disk first
    """
    _choice("method", method, _METHODS)
    loop = disk_boundary(mesh)
    shape = _choice("boundary", _BOUNDARIES[method][0] if boundary is None else boundary, _BOUNDARIES[method])
    _choice("speed", speed, ("uniform", "chord"))
    if isinstance(max_iterations, bool) or not isinstance(max_iterations, int | np.integer) or max_iterations < 0:
        raise ValueError(f"max_iterations: expected a non-negative integer, got {max_iterations!r}")
    if not (isinstance(tolerance, float | int) and 0 <= tolerance < 1):
        raise ValueError(f"tolerance: expected a number in [0, 1), got {tolerance!r}")
    start, iterations = method, 0
    if method in ("tutte", "harmonic"):
        uv = _fixed_boundary(mesh, loop, "combinatorial" if method == "tutte" else "cotan", shape, speed)[0]
    elif method == "lscm":
        uv = _lscm(mesh, loop)[0]
    elif method == "spectral":
        uv = _spectral(mesh, loop)
    else:
        uv, start, iterations = _conformal(mesh, loop, shape, speed, int(max_iterations), float(tolerance))
    uv.setflags(write=False)
    return Parameterization(uv, method, shape, start, iterations, mesh)
