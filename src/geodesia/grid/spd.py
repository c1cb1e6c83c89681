"""Validation of tensor fields: finite, symmetric, positive definite, bounded anisotropy.

Closed forms on the six distinct entries of each 2x2 or 3x3 tensor, vectorised over the field
(no per-tensor eigen-decomposition): positive definiteness from the pivots of the Cholesky
factorisation (``LDL^T`` written out, stable where leading minors would cancel), the anisotropy
``sqrt(lambda_max / lambda_min)`` from ``lambda_max`` (exact in 2D, Smith's trigonometric form
in 3D) and ``lambda_min = det / (lambda_max * lambda_mid)``. The tensors whose closed-form
anisotropy comes within a factor 2 of the bound, or is not finite, are checked again with
``numpy.linalg.eigvalsh``, so the verdict near the bound is the eigen-decomposition's.
``benchmarks/bench_spd.py`` times it against ``eigvalsh`` on every tensor.
"""

from __future__ import annotations

import numpy as np

__all__ = ["check_spd"]

CHUNK = 4096  # tensors per block of the closed-form pass: 288 KiB of entries, in L2 with the temporaries


def check_spd(name: str, flat: np.ndarray, lead: tuple[int, ...], max_anisotropy: float = np.inf) -> None:
    """Raise ValueError naming ``name`` unless every tensor of ``flat`` is finite, symmetric
    (to 1e-10 of its largest entry), positive definite and at most ``max_anisotropy``
    anisotropic; the message counts the bad tensors and gives the first one's index in ``lead``.

    Parameters
    ----------
    name : str
        The argument's name, for the messages.
    flat : ndarray, shape (n, d, d)
        The tensors, d = 2 or 3, float64.
    lead : tuple of int
        The grid shape that ``flat`` was reshaped from (``prod(lead) == n``).
    max_anisotropy : float
        Largest ``sqrt(lambda_max / lambda_min)`` accepted.

    Examples
    --------
    >>> import numpy as np
    >>> check_spd("H", np.array([[[2.0, 0.5], [0.5, 1.0]]]), (1,))
    >>> check_spd("H", np.array([[[1.0, 2.0], [2.0, 1.0]]]), (1,))
    Traceback (most recent call last):
    ValueError: H: 1 tensor(s) are not positive definite, the first at (0,) (eigenvalues [-1.0, 3.0])
    """
    n = flat.shape[0]
    finite, asym, sure = (np.empty(n, dtype=bool) for _ in range(3))
    limit = min(0.5 * max_anisotropy**2, 1e12)
    for start in range(0, n, CHUNK):  # a chunk's entries and temporaries stay in cache
        part = slice(start, min(start + CHUNK, n))
        finite[part], asym[part], sure[part] = _flags(flat[part], limit)
    _first_bad(name, ~finite, lead, "have non-finite entries")
    _first_bad(name, asym, lead, "are not symmetric")
    if sure.all():
        return
    idx = np.flatnonzero(~sure)  # eigvalsh decides for these few, as it did for all
    ev = np.linalg.eigvalsh(_symmetric(flat[idx]))
    notpd = ~(ev[:, 0] > 0)
    if notpd.any():
        k = int(np.flatnonzero(notpd)[0])
        raise ValueError(
            f"{name}: {int(notpd.sum())} tensor(s) are not positive definite, the first at "
            f"{_where(int(idx[k]), lead)} (eigenvalues {ev[k].tolist()})"
        )
    kappa = np.sqrt(ev[:, -1] / ev[:, 0])
    over = kappa > max_anisotropy
    if over.any():
        k = int(np.flatnonzero(over)[0])
        raise ValueError(
            f"{name}: {int(over.sum())} tensor(s) exceed the anisotropy bound {max_anisotropy:g} "
            f"(sqrt(lambda_max / lambda_min)), the first at {_where(int(idx[k]), lead)} with {kappa[k]:.4g}"
        )


def _flags(flat: np.ndarray, limit: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per tensor: finite; not symmetric; surely positive definite with a squared anisotropy
    below ``limit``."""
    n, d = flat.shape[0], flat.shape[-1]
    comp = np.ascontiguousarray(flat.reshape(n, d * d).T)  # one contiguous row per entry
    finite = np.isfinite(comp).all(axis=0)
    tol = 1e-10 * np.maximum(np.abs(comp).max(axis=0), 1e-300)
    upper = [(i, j) for i in range(d) for j in range(i + 1, d)]
    asym = np.logical_or.reduce([np.abs(comp[i * d + j] - comp[j * d + i]) > tol for i, j in upper])
    diag = [comp[i * d + i] for i in range(d)]
    off = {(i, j): 0.5 * (comp[i * d + j] + comp[j * d + i]) for i, j in upper}
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        pivots, lower = _ldl(diag, off)
        # lambda_max <= trace(A) and 1 / lambda_min <= trace(A^-1): their product bounds the
        # squared anisotropy from above, within a factor d^2 (trace(A^-1) from L D L^T is as
        # accurate as an eigen-decomposition, Cholesky being backward stable). Positive pivots
        # and a bound below 1e12 make A positive definite well above rounding.
        bound = np.add.reduce(diag) * _inverse_trace(pivots, lower)
        sure = np.logical_and.reduce([p > 0 for p in pivots]) & (bound < limit)
    return finite, asym, sure


def _where(flat_index: int, lead: tuple[int, ...]) -> tuple[int, ...]:
    return tuple(int(i) for i in np.unravel_index(flat_index, lead)) if lead else ()


def _first_bad(name: str, bad: np.ndarray, lead: tuple[int, ...], what: str) -> None:
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name}: {int(bad.sum())} tensor(s) {what}, the first at {_where(i, lead)}")


def _symmetric(t: np.ndarray) -> np.ndarray:
    return 0.5 * (t + np.swapaxes(t, -1, -2))


def _ldl(diag: list[np.ndarray], off: dict[tuple[int, int], np.ndarray]) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """``A = L D L^T`` written out: the pivots ``D`` (all > 0 exactly when A is positive
    definite) and the entries l10, l20, l21 of the unit lower triangular ``L``."""
    d0 = diag[0]
    l10 = off[0, 1] / d0
    d1 = diag[1] - off[0, 1] * l10
    if len(diag) == 2:
        return [d0, d1], [l10]
    l20 = off[0, 2] / d0
    l21 = (off[1, 2] - off[0, 2] * l10) / d1
    d2 = diag[2] - off[0, 2] * l20 - d1 * l21 * l21
    return [d0, d1, d2], [l10, l20, l21]


def _inverse_trace(pivots: list[np.ndarray], lower: list[np.ndarray]) -> np.ndarray:
    """``trace(A^-1) = sum_k |row k of L^-1|^2 / D_k`` from the factors of :func:`_ldl`."""
    l10 = lower[0]
    out = 1 / pivots[0] + (1 + l10 * l10) / pivots[1]
    if len(pivots) == 3:
        l20, l21 = lower[1], lower[2]
        m20 = l10 * l21 - l20
        out += (1 + l21 * l21 + m20 * m20) / pivots[2]
    return out
