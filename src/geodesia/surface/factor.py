"""Sparse factorisations held by solver objects: factorise once, solve many.

:class:`SparseSolver` factorises a square sparse matrix once (CHOLMOD through
scikit-sparse when it is installed and the matrix is symmetric positive definite, else
SuperLU) and solves for any number of right-hand sides. :class:`DirichletSolver` solves
``L x = rhs`` with ``x`` prescribed on a set of fixed vertices (the harmonic extension
behind Tutte and harmonic parameterizations and handle-based deformation): it factorises
the free block ``L[free, free]`` once, so moving the handles costs one solve.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .._validate import as_numeric, as_vertex_indices

try:  # optional: CHOLMOD, much faster than SuperLU on large meshes
    from sksparse.cholmod import CholmodNotPositiveDefiniteError, cholesky
except ImportError:  # pragma: no cover - depends on the installation
    cholesky = None

__all__ = ["DirichletSolver", "SparseSolver", "solve_dirichlet"]


def _as_square_sparse(name: str, A: object) -> sp.csc_matrix:
    if sp.issparse(A):
        M = sp.csc_matrix(A)
        if M.dtype == bool or not (np.issubdtype(M.dtype, np.integer) or np.issubdtype(M.dtype, np.floating)):
            raise TypeError(f"{name}: expected a real matrix, got dtype {M.dtype}")
    else:
        arr = as_numeric(name, A)
        if arr.ndim != 2:
            raise ValueError(f"{name}: expected a square matrix, got shape {arr.shape}")
        M = sp.csc_matrix(arr)
    if M.shape[0] != M.shape[1] or M.shape[0] == 0:
        raise ValueError(f"{name}: expected a non-empty square matrix, got shape {M.shape}")
    M = M.astype(np.float64)
    if not np.all(np.isfinite(M.data)):
        raise ValueError(f"{name}: the matrix has {int((~np.isfinite(M.data)).sum())} non-finite entries")
    M.sum_duplicates()
    return M


def _is_symmetric(M: sp.csc_matrix) -> bool:
    diff = M - M.T
    scale = np.abs(M.data).max() if M.nnz else 0.0
    return bool(diff.nnz == 0 or np.abs(diff.data).max() <= 1e-13 * scale)


def _cholmod(M: sp.csc_matrix) -> object | None:
    """The CHOLMOD factor of M, or None (scikit-sparse absent, or M not positive definite)."""
    if cholesky is None:
        return None
    try:
        return cholesky(M)
    except CholmodNotPositiveDefiniteError:
        return None


def _superlu(M: sp.csc_matrix, symmetric: bool) -> spla.SuperLU:
    """SuperLU of M; ValueError naming ``A`` when it is (numerically) singular.

    A symmetric matrix is first tried in SuperLU's symmetric mode (minimum degree on
    A + A^T, diagonal pivots: far less fill), then with partial pivoting.
    """
    n = M.shape[0]
    tries = [{"permc_spec": "MMD_AT_PLUS_A", "diag_pivot_thresh": 0.0, "options": {"SymmetricMode": True}}] if symmetric else []
    tries.append({"permc_spec": "COLAMD"})
    for options in tries:
        try:
            lu = spla.splu(M, **options)
        except RuntimeError:  # "Factor is exactly singular"
            continue
        pivots = np.abs(lu.U.diagonal())
        if np.all(np.isfinite(pivots)) and pivots.min() > n * np.finfo(np.float64).eps * pivots.max():
            return lu
    raise ValueError(
        f"A: the {n} x {n} matrix is singular (a Laplacian needs at least one fixed vertex, or a mass term, "
        "per connected component)"
    )


class SparseSolver:
    """A sparse linear system ``A x = b``, factorised once, solved for many ``b``.

    Parameters
    ----------
    A : sparse matrix or array_like, shape (n, n)
        The matrix (converted to CSC float64; the factor keeps no reference to ``A``).
    symmetric : bool, optional
        Whether ``A`` is symmetric; detected (to a relative ``1e-13``) when not given,
        trusted when given (CHOLMOD reads one triangle only). A symmetric matrix is
        factorised by CHOLMOD (scikit-sparse) when that is installed and the matrix is
        positive definite, else by SuperLU in its symmetric mode (minimum degree on
        ``A + A^T``, diagonal pivots), falling back to partial pivoting.

    Attributes
    ----------
    n : int
        Size of the system.
    backend : str
        ``"cholmod"`` or ``"superlu"``.
    symmetric : bool

    Raises
    ------
    TypeError
        ``A`` is not a real matrix.
    ValueError
        ``A`` is not square, has non-finite entries, or is (numerically) singular.

    Examples
    --------
    >>> import numpy as np
    >>> import scipy.sparse as sp
    >>> A = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(4, 4))
    >>> solver = SparseSolver(A)
    >>> solver  # doctest: +ELLIPSIS
    SparseSolver(n=4, nnz=10, symmetric=True, backend='...')
    >>> x = solver.solve(np.ones(4))
    >>> x.round(12).tolist()
    [2.0, 3.0, 3.0, 2.0]
    >>> solver.solve(np.eye(4)).shape
    (4, 4)
    >>> SparseSolver(sp.csr_matrix((3, 3)))
    Traceback (most recent call last):
    ...
    ValueError: A: the 3 x 3 matrix is singular (a Laplacian needs at least one fixed vertex, or a mass term, per connected component)
    """

    def __init__(self, A: object, *, symmetric: bool | None = None) -> None:
        M = _as_square_sparse("A", A)
        if symmetric is not None and not isinstance(symmetric, bool | np.bool_):
            raise TypeError(f"symmetric: expected a bool or None, got {type(symmetric).__name__}")
        sym = _is_symmetric(M) if symmetric is None else bool(symmetric)
        self.n: int = M.shape[0]
        self.nnz: int = int(M.nnz)
        self.symmetric: bool = sym
        factor = _cholmod(M) if sym else None
        if factor is not None:
            self._solve = factor
            self.backend: str = "cholmod"
        else:
            self._solve = _superlu(M, sym).solve
            self.backend = "superlu"

    def __repr__(self) -> str:
        return f"SparseSolver(n={self.n}, nnz={self.nnz}, symmetric={self.symmetric}, backend={self.backend!r})"

    def solve(self, b: object) -> np.ndarray:
        """The solution ``x`` of ``A x = b``, for ``b`` of shape (n,) or (n, k)."""
        rhs = as_numeric("b", b).astype(np.float64)
        if rhs.ndim not in (1, 2) or rhs.shape[0] != self.n:
            raise ValueError(f"b: expected shape ({self.n},) or ({self.n}, k), got {rhs.shape}")
        if rhs.ndim == 2 and rhs.shape[1] == 0:
            return rhs.copy()
        x = self._solve(np.asfortranarray(rhs) if rhs.ndim == 2 else rhs)
        return np.asarray(x, dtype=np.float64).reshape(rhs.shape)


def _as_values(name: str, values: object, k: int) -> np.ndarray:
    arr = as_numeric(name, values).astype(np.float64)
    if arr.ndim not in (1, 2) or arr.shape[0] != k:
        raise ValueError(f"{name}: expected shape ({k},) or ({k}, d), one row per fixed vertex, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: values must be finite")
    return arr


class DirichletSolver:
    """``L x = rhs`` on the free vertices, ``x`` prescribed on ``fixed``: one factorisation
    of ``L[free, free]`` for every set of fixed values.

    Parameters
    ----------
    L : sparse matrix, shape (n, n)
        The operator (a Laplacian, or any matrix whose free block is non-singular).
    fixed : array_like of int, shape (k,)
        Distinct vertex indices where ``x`` is given (at least one).
    symmetric : bool, optional
        Passed to :class:`SparseSolver` for the free block.

    Attributes
    ----------
    fixed, free : ndarray of int64
        The fixed vertices (as given) and the others (increasing).
    n : int

    Raises
    ------
    ValueError
        Indices out of range or repeated, or a singular free block (a connected
        component with no fixed vertex).

    Examples
    --------
    The harmonic function on a path graph between two fixed ends is linear:

    >>> import numpy as np
    >>> import scipy.sparse as sp
    >>> L = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(5, 5)).tolil()
    >>> L[0, 0] = L[4, 4] = 1.0
    >>> solver = DirichletSolver(L.tocsr(), [0, 4])
    >>> solver
    DirichletSolver(n=5, fixed=2, backend='superlu')
    >>> solver.solve([0.0, 1.0]).tolist()
    [0.0, 0.25, 0.5, 0.75, 1.0]
    >>> solver.solve([[0.0, 4.0], [1.0, 0.0]])[:, 1].tolist()
    [4.0, 3.0, 2.0, 1.0, 0.0]
    """

    def __init__(self, L: object, fixed: object, *, symmetric: bool | None = None) -> None:
        M = _as_square_sparse("L", L).tocsr()
        n = M.shape[0]
        idx = as_vertex_indices("fixed", fixed, n, allow_mask=False)
        uniq, counts = np.unique(idx, return_counts=True)
        if (counts > 1).any():
            raise ValueError(f"fixed: {int((counts > 1).sum())} index(es) repeated, the first is {int(uniq[counts > 1][0])}")
        is_fixed = np.zeros(n, dtype=bool)
        is_fixed[idx] = True
        self.n: int = n
        self.fixed: np.ndarray = idx
        self.free: np.ndarray = np.flatnonzero(~is_fixed)
        self._L_fc = M[self.free][:, idx].tocsr()
        self._solver: SparseSolver | None = None
        if len(self.free):
            try:
                self._solver = SparseSolver(M[self.free][:, self.free], symmetric=symmetric)
            except ValueError as exc:
                raise ValueError(
                    f"fixed: the free block L[free, free] is singular: a connected component has no fixed vertex ({exc})"
                ) from None

    @property
    def backend(self) -> str:
        """The factorisation's backend (``"cholmod"`` or ``"superlu"``; ``"none"`` when all is fixed)."""
        return self._solver.backend if self._solver is not None else "none"

    def __repr__(self) -> str:
        return f"DirichletSolver(n={self.n}, fixed={len(self.fixed)}, backend={self.backend!r})"

    def solve(self, values: object, rhs: object = None) -> np.ndarray:
        """The solution ``x``: ``x[fixed] = values`` and ``(L x)[free] = rhs[free]``.

        Parameters
        ----------
        values : array_like, shape (k,) or (k, d)
            The values at the fixed vertices (one column per coordinate).
        rhs : array_like, shape (n,) or (n, d), optional
            Right-hand side (zero by default: the harmonic extension); its rows at the
            fixed vertices are ignored.

        Returns
        -------
        ndarray, shape (n,) or (n, d)
        """
        vals = _as_values("values", values, len(self.fixed))
        shape = (self.n,) + vals.shape[1:]
        b = -(self._L_fc @ vals)
        if rhs is not None:
            r = as_numeric("rhs", rhs).astype(np.float64)
            if r.shape != shape:
                raise ValueError(f"rhs: expected shape {shape} (like the solution), got {r.shape}")
            b = b + r[self.free]
        x = np.empty(shape)
        x[self.fixed] = vals
        if self._solver is not None:
            x[self.free] = self._solver.solve(b)
        return x


def solve_dirichlet(L: object, fixed: object, values: object, rhs: object = None) -> np.ndarray:
    """Solve ``L x = rhs`` on the free vertices with ``x[fixed] = values`` (one factorisation
    for all columns of ``values``; use :class:`DirichletSolver` to reuse it across calls).

    Parameters
    ----------
    L : sparse matrix, shape (n, n)
    fixed : array_like of int, shape (k,)
    values : array_like, shape (k,) or (k, d)
    rhs : array_like, shape (n,) or (n, d), optional

    Returns
    -------
    ndarray, shape (n,) or (n, d)

    Examples
    --------
    A harmonic function on a flat mesh with linear boundary values is that linear function:

    >>> import numpy as np
    >>> from geodesia import TriMesh
    >>> from geodesia.surface.operators import laplacian
    >>> mesh = TriMesh([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0], [1, 1, 0]],
    ...                [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])
    >>> x = solve_dirichlet(laplacian(mesh), [0, 1, 2, 3], mesh.vertices[:4, :2])
    >>> x[4].round(12).tolist()
    [1.0, 1.0]
    """
    return DirichletSolver(L, fixed).solve(values, rhs)
