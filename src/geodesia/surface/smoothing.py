"""Smoothing of functions and of meshes by diffusion: explicit averaging and implicit
(backward Euler) heat steps.

Explicit steps ``f <- f + step (A f - f)`` with the local averaging ``A = D^-1 W``
(:func:`~geodesia.surface.operators.averaging_operator`) are cheap and, for
``0 < step <= 1`` and non-negative weights, keep every value between its neighbours'
(a maximum principle) and never raise the Dirichlet energy of their weights. Implicit
steps solve ``(M + t L) f_new = M f``: one sparse factorisation reused for every step,
stable for any ``t`` (the heat equation ``M df/dt = -L f`` by backward Euler, which damps
the eigenmode of eigenvalue lambda by ``1 / (1 + t lambda)``).

On the vertex positions, the explicit cotangent step is a step of mean curvature flow,
the combinatorial one the "umbrella" smoothing; the implicit step is Kazhdan, Solomon
and Ben-Chen's *conformalized* mean curvature flow (2012): the Laplacian stays the input
mesh's, the mass matrix is the current mesh's (recomputed each step). Unlike the flow of
Desbrun et al. (1999), which recomputes both, it does not pinch. Both shrink a surface
(a sphere of radius r by about ``2 t / r`` per unit time): the positions are not rescaled.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import scipy.sparse as sp

from .._validate import as_numeric
from ..mesh.trimesh import TriMesh
from .factor import SparseSolver
from .operators import WeightKind, averaging_operator, check_mesh, laplacian, mass_matrix

__all__ = ["smooth_function", "smooth_mesh"]

Method = Literal["explicit", "implicit"]


def _check_options(iterations: object, method: object, kind: object) -> tuple[int, str, str]:
    if isinstance(iterations, bool) or not isinstance(iterations, int | np.integer) or iterations < 0:
        raise ValueError(f"iterations: expected an integer >= 0, got {iterations!r}")
    if method not in ("explicit", "implicit"):
        raise ValueError(f"method: expected 'explicit' or 'implicit', got {method!r}")
    if kind is None:
        kind = "combinatorial" if method == "explicit" else "cotan"
    if kind not in ("combinatorial", "distance", "cotan"):
        raise ValueError(f"kind: expected one of 'combinatorial', 'distance', 'cotan', got {kind!r}")
    return int(iterations), str(method), str(kind)


def _check_step(step: object, mesh: TriMesh, method: str, kind: str) -> float:
    """The step: a fraction in (0, 1] (explicit), a time > 0 (implicit); defaults 1 and h^2."""
    if step is None:
        return 1.0 if method == "explicit" or kind != "cotan" else float(np.mean(mesh.edge_lengths) ** 2)
    if isinstance(step, bool) or not isinstance(step, int | float | np.integer | np.floating) or not np.isfinite(step):
        raise ValueError(f"step: expected a finite number, got {step!r}")
    if method == "explicit" and not 0 < step <= 1:
        raise ValueError(f"step: explicit steps need 0 < step <= 1 (larger ones are unstable), got {step}; "
                         "use method='implicit' for long times")  # fmt: skip
    if step <= 0:
        raise ValueError(f"step: expected a time > 0, got {step}")
    return float(step)


def _implicit_mass(mesh: TriMesh, kind: str) -> sp.csr_matrix:
    """The mass matrix of the implicit step: the mixed areas with cotangent weights, else I."""
    return mass_matrix(mesh) if kind == "cotan" else sp.identity(mesh.n_vertices, format="csr")


def smooth_function(
    mesh: TriMesh,
    f: object,
    iterations: int = 1,
    *,
    method: Method = "explicit",
    step: float | None = None,
    kind: WeightKind | None = None,
) -> np.ndarray:
    """Diffuse values on a mesh's vertices.

    Parameters
    ----------
    mesh : TriMesh
    f : array_like, shape (n,) or (n, k)
        Values at the vertices (each column smoothed alike).
    iterations : int
        Number of steps (0 returns a copy of ``f``).
    method : {"explicit", "implicit"}
        ``"explicit"``: ``f <- f + step (A f - f)``, ``A`` the local averaging (with
        ``step = 1``, ``A^iterations f``). ``"implicit"``: ``f <- (M + step L)^-1 M f``,
        one factorisation for all steps; ``M`` is the mixed mass matrix with cotangent
        weights and the identity with the graph weights.
    step : float, optional
        Explicit: the fraction of the way to the neighbours' mean, in (0, 1] (default 1).
        Implicit: the time step ``t > 0`` (default: the mean edge length squared with
        cotangent weights, 1 with the graph weights); any size is stable.
    kind : {"combinatorial", "distance", "cotan"}, optional
        The weights of ``A`` or ``L`` (default: ``"combinatorial"`` explicit, ``"cotan"``
        implicit).

    Returns
    -------
    ndarray of float64, the shape of ``f``

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> sphere = TriMesh.icosphere(3)
    >>> rng = np.random.default_rng(0)
    >>> noisy = sphere.vertices[:, 2] + 0.1 * rng.normal(size=sphere.n_vertices)
    >>> smooth = smooth_function(sphere, noisy, 3, method="implicit", step=0.003)
    >>> round(float((noisy - sphere.vertices[:, 2]).std()), 3), round(float((smooth - sphere.vertices[:, 2]).std()), 3)
    (0.1, 0.038)
    >>> float(np.abs(smooth_function(sphere, np.ones(sphere.n_vertices), 3) - 1).max()) < 1e-15  # constants stay
    True
    """
    check_mesh(mesh)
    iterations, method, kind = _check_options(iterations, method, kind)
    t = _check_step(step, mesh, method, kind)
    values = as_numeric("f", f).astype(np.float64)
    if values.ndim not in (1, 2) or values.shape[0] != mesh.n_vertices:
        raise ValueError(f"f: expected shape ({mesh.n_vertices},) or ({mesh.n_vertices}, k), got {values.shape}")
    if iterations == 0:
        return values
    if method == "explicit":
        A = averaging_operator(mesh, kind)
        for _ in range(iterations):
            values = values + t * (A @ values - values) if t != 1.0 else A @ values
        return values
    M = _implicit_mass(mesh, kind)
    solver = SparseSolver(M + t * laplacian(mesh, kind), symmetric=True)
    for _ in range(iterations):
        values = solver.solve(M @ values)
    return values


def smooth_mesh(
    mesh: TriMesh,
    iterations: int = 1,
    *,
    method: Method = "explicit",
    step: float | None = None,
    kind: WeightKind | None = None,
) -> TriMesh:
    """Smooth a mesh's vertex positions (the faces are kept).

    Parameters
    ----------
    mesh : TriMesh
    iterations : int
        Number of steps.
    method : {"explicit", "implicit"}
        ``"explicit"``: ``v <- v + step (A v - v)`` with the weights of ``kind``
        recomputed on the current positions at every step (with cotangent weights, an
        explicit step of mean curvature flow; combinatorial: umbrella smoothing).
        ``"implicit"``: conformalized mean curvature flow, ``(M_k + step L_0) v_{k+1} =
        M_k v_k``, ``L_0`` the input mesh's Laplacian (fixed) and ``M_k`` the current
        mass matrix (recomputed, so refactorised, at every step); stable for any step.
    step : float, optional
        As in :func:`smooth_function` (explicit: in (0, 1], default 1; implicit: a time,
        default the mean edge length squared).
    kind : {"combinatorial", "distance", "cotan"}, optional
        Default ``"combinatorial"`` explicit, ``"cotan"`` implicit.

    Returns
    -------
    TriMesh
        The smoothed mesh, with the same faces. It shrinks: nothing rescales it.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> sphere = TriMesh.icosphere(3)
    >>> rng = np.random.default_rng(1)
    >>> bumpy = TriMesh(sphere.vertices * (1 + 0.05 * rng.normal(size=(sphere.n_vertices, 1))), sphere.faces)
    >>> def roughness(m):
    ...     r = np.linalg.norm(m.vertices - m.vertices.mean(axis=0), axis=1)
    ...     return float(r.std() / r.mean())
    >>> smooth = smooth_mesh(bumpy, 3, method="implicit")
    >>> bool(roughness(smooth) < 0.2 * roughness(bumpy)), smooth.n_faces == bumpy.n_faces
    (True, True)
    """
    check_mesh(mesh)
    iterations, method, kind = _check_options(iterations, method, kind)
    t = _check_step(step, mesh, method, kind)
    v = np.array(mesh.vertices)
    current = mesh
    fixed = kind == "combinatorial" if method == "explicit" else kind != "cotan"  # the operator never changes
    if fixed:
        A = averaging_operator(mesh, kind) if method == "explicit" else None
        solver = None if method == "explicit" else SparseSolver(sp.identity(mesh.n_vertices) + t * laplacian(mesh, kind))
        for _ in range(iterations):
            v = v + t * (A @ v - v) if solver is None else solver.solve(v)
        return _rebuilt(mesh, v, iterations)
    L = laplacian(mesh, kind)
    for k in range(iterations):
        if method == "explicit":
            v = v + t * (averaging_operator(current, kind) @ v - v)
        else:
            M = mass_matrix(current)
            v = SparseSolver(M + t * L, symmetric=True).solve(M @ v)
        current = _rebuilt(mesh, v, k + 1)
    return current


def _rebuilt(mesh: TriMesh, v: np.ndarray, done: int) -> TriMesh:
    """The mesh with new positions; a ValueError naming ``step`` if faces collapsed."""
    try:
        return TriMesh(v, mesh.faces)
    except ValueError as exc:
        raise ValueError(f"step: the smoothed mesh has collapsed faces after {done} iteration(s) ({exc}); "
                         "take fewer or smaller steps, or method='implicit'") from None  # fmt: skip
