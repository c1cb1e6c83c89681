"""Vertex relocation: moves of mesh vertices on the pixel grid that lower the L2 error of
the P1 approximation of an image.

A round proposes, for every vertex at once, the best of its grid moves (the 8 directions,
at a few step lengths): with the connectivity fixed, moving vertex ``i`` changes only the
triangles of its star, and with the other values fixed the error there is a quadratic in
``i``'s value, so each candidate's error (value refitted) is exact on the star's pixels
and all candidates are scored in one pass (in the core). A move must keep every triangle of
the star counter-clockwise (the mesh stays a triangulation), border vertices move along
their side, corners stay (so no two vertices meet: a move onto another vertex
flattens a triangle). The moves made together share no triangle (a greedy
independent set by gain), and the caller's ``evaluate`` says what the moved points give
(a refit, flips, or a codec's whole decode); a round that does not lower the error is
retried with the better half of its moves, then a quarter, and so on.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from .. import _core
from .._validate import as_int
from .raster import delaunay_faces

__all__ = ["MeshState", "Relocation", "move_gains", "relocate_vertices", "star_independent"]

_D8 = np.array([[1, 0], [-1, 0], [0, 1], [0, -1], [1, 1], [1, -1], [-1, 1], [-1, -1]], dtype=np.int64)


def grid_moves(steps: tuple[int, ...] = (1, 2, 4)) -> np.ndarray:
    """The candidate moves: no move first, then the 8 directions at each step length."""
    return np.vstack([np.zeros((1, 2), dtype=np.int64)] + [s * _D8 for s in steps])


class MeshState(Protocol):
    """What ``evaluate`` returns: the mesh the points give (``points`` in the order
    ``faces`` index, which may differ from the order given), and its squared error."""

    points: np.ndarray
    faces: np.ndarray
    values: np.ndarray
    error: float


def move_gains(points: np.ndarray, faces: np.ndarray, values: np.ndarray, image: np.ndarray,
               moves: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """For each vertex, its best move (index into ``moves``, 0: stay) and how much it
    lowers the squared error on the vertex's star (its value refitted, the others fixed);
    in the core (``relocate.hpp``), on all cores.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((9, 9)); img[3:6, 4:7] = 90.0               # a bright square at (4, 5)
    >>> pts = np.array([[0, 0], [0, 8], [8, 0], [8, 8], [4, 3]], dtype=float)
    >>> faces = np.array([[0, 4, 1], [1, 4, 3], [3, 4, 2], [2, 4, 0]])
    >>> best, gain = move_gains(pts, faces, np.zeros(5), img, grid_moves((1, 2)))
    >>> grid_moves((1, 2))[best[4]].tolist(), bool(gain[4] > 0), gain[:4].tolist()  # onto it
    ([0, 2], True, [0.0, 0.0, 0.0, 0.0])
    """
    best, gain = _core.move_gains(
        points=np.ascontiguousarray(points, dtype=np.float64), faces=np.ascontiguousarray(faces, dtype=np.int64),
        values=np.ascontiguousarray(values, dtype=np.float64), image=np.ascontiguousarray(image, dtype=np.float64),
        moves=np.ascontiguousarray(moves, dtype=np.int64),
    )
    return np.asarray(best), np.asarray(gain)


def star_independent(gain: np.ndarray, faces: np.ndarray, passes: int = 4) -> np.ndarray:
    """A set of vertices with positive gain no two of which share a triangle, picked
    greedily by gain (``passes`` rounds of local maxima); a boolean mask."""
    n = len(gain)
    count = np.bincount(faces.ravel(), minlength=n)
    free = gain > 0
    chosen = np.zeros(n, dtype=bool)
    for _ in range(passes):
        g = np.where(free, gain, -1.0)
        vote = faces[np.arange(len(faces)), np.argmax(g[faces], axis=1)]
        new = (np.bincount(vote, minlength=n) == count) & free
        if not new.any():
            break
        chosen |= new
        near = np.zeros(n, dtype=bool)
        near[faces[new[faces].any(axis=1)].ravel()] = True
        free &= ~near
    return chosen


class Relocation:
    """The outcome of :func:`relocate_vertices`: the points and the state they give."""

    __slots__ = ("moved", "points", "rounds", "state")

    def __init__(self, points: np.ndarray, state: MeshState, rounds: int, moved: int) -> None:
        self.points, self.state, self.rounds, self.moved = points, state, rounds, moved

    def __repr__(self) -> str:
        return f"Relocation({len(self.points)} vertices, {self.moved} moves in {self.rounds} rounds, error {self.state.error:.6g})"


def relocate_vertices(points: object, image: object, evaluate: Callable[[np.ndarray, np.ndarray], MeshState], *,
                      state: MeshState | None = None, rounds: int = 20, steps: tuple[int, ...] = (1, 2, 4),
                      min_fraction: float = 0.1, progress: Callable[[float], None] | None = None) -> Relocation:  # fmt: skip
    """Move vertices on the pixel grid while the error ``evaluate`` measures falls.

    Parameters
    ----------
    points : array_like (n, 2)
        Integer vertex positions ``(row, col)`` on ``image``'s grid, the four corners among
        them.
    image : array_like (h, w)
    evaluate : callable
        ``evaluate(points, faces) -> state`` with ``faces``, ``values`` (per vertex) and
        ``error`` (the squared error it is to lower): the mesh the moved points give
        (``faces`` is the current mesh, moved: a fixed-connectivity refit may keep it).
    state : optional
        ``evaluate``'s state of ``points`` (computed when absent); the moves start from
        its ``points``.
    rounds : int
        At most this many evaluations.
    steps : tuple of int
        Move lengths, pixels.
    min_fraction : float
        A rejected round is retried with the better half of its moves, down to this share.
    progress : callable, optional
        Called with the share of ``rounds`` done after each round (it may raise to stop
        the relocation: a GUI's cancel).

    Returns
    -------
    Relocation

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia.meshing.triangulate import delaunay_faces, fixed_connectivity
    >>> img = np.zeros((16, 16)); img[:, 9:] = 90.0
    >>> pts = np.array([[0, 0], [0, 15], [15, 0], [15, 15], [0, 6], [15, 6], [7, 5]], float)
    >>> ev = fixed_connectivity(img)
    >>> r = relocate_vertices(pts, img, ev, state=ev(pts, delaunay_faces(pts)), rounds=8)
    >>> bool(r.state.error < ev(pts, delaunay_faces(pts)).error)
    True
    """
    f = np.asarray(image, dtype=np.float64)
    p = np.asarray(points, dtype=np.float64)
    if f.ndim != 2:
        raise ValueError(f"image: expected a 2-D array, got shape {f.shape}")
    if p.ndim != 2 or p.shape[1] != 2 or np.any(p != np.round(p)):
        raise ValueError(f"points: expected integer positions of shape (n, 2), got {p.shape}")
    rounds = as_int("rounds", rounds, low=0)
    if not steps or any(int(s) != s or s < 1 for s in steps):
        raise ValueError(f"steps: expected positive integers, got {steps!r}")
    if isinstance(min_fraction, bool) or not isinstance(min_fraction, int | float) or not 0 < min_fraction <= 1:
        raise ValueError(f"min_fraction: expected a share in (0, 1], got {min_fraction!r}")
    moves = grid_moves(tuple(int(s) for s in steps))
    state = evaluate(p, delaunay_faces(p)) if state is None else state
    p = np.asarray(state.points, dtype=np.float64)
    frac, done, moved = 1.0, 0, 0
    while done < rounds:
        best, gain = move_gains(p, state.faces, state.values, f, moves)
        chosen = star_independent(gain, state.faces)
        idx = np.flatnonzero(chosen)
        if len(idx) == 0:
            break
        idx = idx[np.argsort(-gain[idx], kind="stable")[: max(1, int(len(idx) * frac))]]
        q = p.copy()
        q[idx] += moves[best[idx]]
        done += 1
        new = evaluate(q, state.faces)
        if progress is not None:
            progress(done / rounds)
        if new.error < state.error:
            p, state, frac, moved = np.asarray(new.points, dtype=np.float64), new, 1.0, moved + len(idx)
        else:
            frac /= 2
            if frac < min_fraction:
                break
    return Relocation(p, state, done, moved)

