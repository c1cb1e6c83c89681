"""Edge flips of planar triangulations, vectorised: data-dependent triangulations.

A flip replaces the diagonal ``ab`` of the convex quad ``(a, b, c) + (b, a, d)`` by ``cd``.
Each round computes the gain of every flippable edge at once, keeps a set of edges that
share no triangle (each triangle votes for its best edge; an edge both its triangles chose
is flipped), and flips them together; rounds go on until no edge gains. The order is fixed
by the gains and the edge keys, so the result is a deterministic function of the input.

Two gains:

- ``tv_flips``: the total variation of the P1 function (``sum area * |grad|``), which
  depends on the vertex values only, so a decoder re-derives it (Dyn, Levin and Rippa's
  data-dependent triangulations): across a step edge the diagonal that follows the edge
  has the smaller variation.
- ``l2_flips``: the L2 error of the P1 function against an image (the encoder's, or a
  mesh optimisation's criterion).

And Lawson's flips towards the Delaunay triangulation (``delaunay_path``), which reach it
from any triangulation: recorded, they are the way back from the Delaunay triangulation to
the one they started from (the codec's connectivity).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import _core
from .._validate import as_int
from .raster import as_mesh_grid, signed_areas

__all__ = [
    "EdgeTable",
    "apply_flips",
    "convex_edges",
    "delaunay_path",
    "edge_keys",
    "edge_table",
    "flip_edges",
    "incircle",
    "l2_flips",
    "l2_gains",
    "select_flips",
    "tv_flips",
]  # fmt: skip


class EdgeTable:
    """The interior edges of a triangulation: for edge ``e``, ``(a, b)`` in triangle
    ``t1 = (a, b, c)`` and ``(b, a)`` in ``t2 = (b, a, d)``."""

    __slots__ = ("a", "b", "c", "d", "key", "t1", "t2")

    def __init__(self, **arrays: np.ndarray) -> None:
        for k, v in arrays.items():
            setattr(self, k, v)

    def __len__(self) -> int:
        return len(self.a)

    def __repr__(self) -> str:
        return f"EdgeTable({len(self)} interior edges)"


def edge_table(faces: np.ndarray, n_vertices: int) -> EdgeTable:
    """The interior edges of counter-clockwise ``faces`` (each shared by two triangles)."""
    f = np.asarray(faces, dtype=np.int64)
    m = len(f)
    a = f.ravel()
    b = f[:, [1, 2, 0]].ravel()
    c = f[:, [2, 0, 1]].ravel()
    t = np.repeat(np.arange(m), 3)
    key = np.minimum(a, b) * n_vertices + np.maximum(a, b)
    order = np.argsort(key, kind="stable")
    ks = key[order]
    pair = np.flatnonzero(ks[1:] == ks[:-1])
    i, j = order[pair], order[pair + 1]
    return EdgeTable(a=a[i], b=b[i], c=c[i], d=c[j], t1=t[i], t2=t[j], key=ks[pair])


def convex_edges(points: np.ndarray, faces: np.ndarray, e: EdgeTable) -> np.ndarray:
    """Which interior edges can be flipped: both new triangles counter-clockwise."""
    new1 = np.stack([e.c, e.a, e.d], axis=1)
    new2 = np.stack([e.d, e.b, e.c], axis=1)
    scale = np.abs(signed_areas(points, faces[e.t1])) + np.abs(signed_areas(points, faces[e.t2]))
    return (signed_areas(points, new1) > 1e-9 * scale) & (signed_areas(points, new2) > 1e-9 * scale)


def select_flips(gain: np.ndarray, ok: np.ndarray, e: EdgeTable, n_faces: int) -> np.ndarray:
    """Edges (indices) to flip together: among ``ok`` edges, each triangle votes for its
    best one (largest gain, ties by key); an edge both its triangles chose is taken."""
    cand = np.flatnonzero(ok)
    cand = cand[np.lexsort((e.key[cand], -gain[cand]))]
    rank = np.arange(len(cand))
    best = np.full(n_faces, len(cand), dtype=np.int64)
    np.minimum.at(best, np.concatenate([e.t1[cand], e.t2[cand]]), np.concatenate([rank, rank]))
    return cand[(best[e.t1[cand]] == rank) & (best[e.t2[cand]] == rank)]


def apply_flips(faces: np.ndarray, e: EdgeTable, take: np.ndarray) -> np.ndarray:
    """The faces with edges ``take`` (sharing no triangle) flipped."""
    f = np.array(faces, dtype=np.int64)
    f[e.t1[take]] = np.stack([e.c[take], e.a[take], e.d[take]], axis=1)
    f[e.t2[take]] = np.stack([e.d[take], e.b[take], e.c[take]], axis=1)
    return f


def flip_edges(points: object, faces: object, gain: Callable[[np.ndarray, EdgeTable, np.ndarray], np.ndarray], *,
               max_rounds: int = 100, tol: float = 1e-9) -> np.ndarray:  # fmt: skip
    """Flip edges of a counter-clockwise triangulation while ``gain(faces, edges, ok)`` is
    positive (above ``tol`` times its largest value); returns the new faces.

    ``gain`` returns one number per interior edge: how much the flip lowers the energy
    (needed only where ``ok``: the flippable edges). Only flips that keep both new
    triangles counter-clockwise (a convex quad) are made.
    """
    p = np.asarray(points, dtype=np.float64)
    f = np.array(faces, dtype=np.int64)
    for _ in range(max_rounds):
        e = edge_table(f, len(p))
        if len(e) == 0:
            break
        ok = convex_edges(p, f, e)
        g = np.where(ok, np.asarray(gain(f, e, ok), dtype=np.float64), 0.0)
        ok &= g > tol * max(float(np.abs(g).max(initial=0.0)), 1e-300)
        if not ok.any():
            break
        f = apply_flips(f, e, select_flips(g, ok, e, len(f)))
    return f


def _tv(p: np.ndarray, v: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """``area * |grad|`` of the linear function on each triangle (twice, unsigned)."""
    p0, p1, p2 = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
    dv1, dv2 = v[tri[:, 1]] - v[tri[:, 0]], v[tri[:, 2]] - v[tri[:, 0]]
    e1, e2 = p1 - p0, p2 - p0
    gx = dv1 * e2[:, 1] - dv2 * e1[:, 1]
    gy = dv2 * e1[:, 0] - dv1 * e2[:, 0]
    return np.hypot(gx, gy)


def tv_flips(points: object, faces: object, values: object, **kwargs: object) -> np.ndarray:
    """The data-dependent triangulation: flips that lower the total variation of the P1
    function of ``values``.

    Examples
    --------
    >>> import numpy as np
    >>> pts = np.array([[0, 0], [0, 4], [4, 0], [4, 4]], dtype=float)
    >>> v = np.array([9.0, 9.0, 0.0, 9.0])                    # one dark corner
    >>> f = tv_flips(pts, [[0, 2, 1], [1, 2, 3]], v)          # the diagonal 1-2 touched it
    >>> sorted(sorted(t) for t in f.tolist())
    [[0, 1, 3], [0, 2, 3]]
    """
    p = np.asarray(points, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    if set(kwargs) <= {"max_rounds", "tol"}:  # the rounds of flip_edges in the core, same faces
        return _core_flips(p, faces, v, None, **kwargs)

    def gain(f: np.ndarray, e: EdgeTable, ok: np.ndarray) -> np.ndarray:
        old = _tv(p, v, f[e.t1]) + _tv(p, v, f[e.t2])
        new = _tv(p, v, np.stack([e.c, e.a, e.d], 1)) + _tv(p, v, np.stack([e.d, e.b, e.c], 1))
        return old - new

    return flip_edges(p, faces, gain, **kwargs)


def _tri_errors(p: np.ndarray, v: np.ndarray, tri: np.ndarray, image: np.ndarray) -> np.ndarray:
    """The squared error of the P1 function on each triangle's own pixels (a pixel on a
    shared side counts in both), in the core (the pixels of :func:`scan_pixels`)."""
    pts, faces, _ = as_mesh_grid(p, tri, image.shape)
    values = np.ascontiguousarray(v, dtype=np.float64)
    if values.shape != (len(pts),):
        raise ValueError(f"values: expected one value per point ({len(pts)}), got shape {values.shape}")
    err = np.empty(len(faces))
    _core.raster_errors(pts, faces, values, np.ascontiguousarray(image, dtype=np.float64), err)
    return err


def l2_flips(points: object, faces: object, values: object, image: object, **kwargs: object) -> np.ndarray:
    """Flips that lower the L2 error of the P1 function of ``values`` against ``image``
    (values held fixed).

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((5, 5)); img[np.triu_indices(5)] = 9.0  # bright above the diagonal
    >>> pts = np.array([[0, 0], [0, 4], [4, 0], [4, 4]], dtype=float)
    >>> f = l2_flips(pts, [[0, 2, 1], [1, 2, 3]], [9.0, 9.0, 0.0, 9.0], img)
    >>> sorted(sorted(t) for t in f.tolist())                   # the diagonal 0-3 follows the edge
    [[0, 1, 3], [0, 2, 3]]
    """
    p = np.asarray(points, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    img = np.asarray(image, dtype=np.float64)
    if set(kwargs) <= {"max_rounds", "tol"}:  # the rounds of flip_edges in the core, same faces
        return _core_flips(p, faces, v, img, **kwargs)
    return flip_edges(p, faces, lambda f, e, ok: l2_gains(p, f, e, v, img, ok), **kwargs)


def _core_flips(points: np.ndarray, faces: object, values: np.ndarray, image: np.ndarray | None, *, max_rounds: int = 100,
                tol: float = 1e-9) -> np.ndarray:  # fmt: skip
    """:func:`flip_edges` with the TV gain (``image`` None) or the L2 one, in the core."""
    p, f, _ = as_mesh_grid(points, faces, (1, 1) if image is None else image.shape)
    v = np.ascontiguousarray(values, dtype=np.float64)
    if v.shape != (len(p),):
        raise ValueError(f"values: expected one value per point ({len(p)}), got shape {v.shape}")
    if image is not None and image.ndim != 2:
        raise ValueError(f"image: expected a 2-D array, got shape {image.shape}")
    rounds = as_int("max_rounds", max_rounds, low=0, high=2**31 - 1)
    img = None if image is None else np.ascontiguousarray(image)
    return _core.mesh_flips(p, f, v, img, rounds, float(tol))


def l2_gains(points: np.ndarray, faces: np.ndarray, e: EdgeTable, values: np.ndarray, image: np.ndarray,
             subset: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
    """How much flipping each interior edge lowers the squared error of the P1 function
    of ``values`` against ``image`` (on the two triangles' pixels); only the edges of
    the boolean mask ``subset`` are computed (0 elsewhere)."""
    idx = np.arange(len(e)) if subset is None else np.flatnonzero(subset)
    out = np.zeros(len(e))
    if len(idx) == 0:
        return out
    t1, t2 = e.t1[idx], e.t2[idx]
    tris = np.unique(np.concatenate([t1, t2]))
    err = np.zeros(len(faces))
    err[tris] = _tri_errors(points, values, faces[tris], image)
    a, b, c, d = e.a[idx], e.b[idx], e.c[idx], e.d[idx]
    new = _tri_errors(points, values, np.concatenate([np.stack([c, a, d], 1), np.stack([d, b, c], 1)]), image)
    out[idx] = err[t1] + err[t2] - new[: len(idx)] - new[len(idx) :]
    return out


def incircle(points: np.ndarray, e: EdgeTable) -> np.ndarray:
    """How far ``d`` lies inside the circumcircle of ``(a, b, c)`` for each interior edge,
    relative to the quad's size (> 0: the edge is not locally Delaunay)."""
    p = np.asarray(points, dtype=np.float64)
    a, b, c = p[e.a] - p[e.d], p[e.b] - p[e.d], p[e.c] - p[e.d]
    det = (
        (a * a).sum(1) * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
        - (b * b).sum(1) * (a[:, 0] * c[:, 1] - a[:, 1] * c[:, 0])
        + (c * c).sum(1) * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
    )
    size = np.maximum((a * a).sum(1), (c * c).sum(1))
    return det / np.maximum(size, 1e-300) ** 2


def edge_keys(faces: np.ndarray, n_vertices: int) -> np.ndarray:
    """The sorted keys ``min * n + max`` of every edge of ``faces``."""
    t = np.sort(np.asarray(faces, dtype=np.int64), axis=1)
    return np.unique(np.concatenate([t[:, 0] * n_vertices + t[:, 1], t[:, 1] * n_vertices + t[:, 2],
                                     t[:, 0] * n_vertices + t[:, 2]]))  # fmt: skip


def delaunay_path(points: object, faces: object, *, max_rounds: int = 1000) -> tuple[np.ndarray, list[np.ndarray]]:
    """Lawson's flips from ``faces`` to a Delaunay triangulation, in rounds of edges that
    share no triangle: returns the Delaunay faces and, per round, the keys of the edges the
    round created (flipping those back, last round first, returns to ``faces``).

    Examples
    --------
    >>> import numpy as np
    >>> pts = np.array([[0, 0], [0, 4], [4, 0], [4, 5]], dtype=float)
    >>> end, path = delaunay_path(pts, [[0, 3, 1], [0, 2, 3]])     # the long diagonal 0-3
    >>> [k.tolist() for k in path], sorted(sorted(t) for t in end.tolist())
    ([[6]], [[0, 1, 2], [1, 2, 3]])
    """
    p = np.asarray(points, dtype=np.float64)
    f = np.array(faces, dtype=np.int64)
    n = len(p)
    path: list[np.ndarray] = []
    for _ in range(max_rounds):
        e = edge_table(f, n)
        g = incircle(p, e)
        ok = convex_edges(p, f, e) & (g > 1e-12)
        if not ok.any():
            return f, path
        take = select_flips(g, ok, e, len(f))
        path.append(np.sort(np.minimum(e.c[take], e.d[take]) * n + np.maximum(e.c[take], e.d[take])))
        f = apply_flips(f, e, take)
    raise RuntimeError(f"delaunay_path: no Delaunay triangulation after {max_rounds} rounds")
