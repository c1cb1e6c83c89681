"""The codec's symbol streams: vertex positions as kd-tree counts, vertex values as
predicted residuals, connectivity as rounds of edge-flip bits, all through the range coder.

Positions: the points of a ``h x w`` grid (distinct) are coded by recursive halving of the
grid (the longer side first): a cell with ``c`` points codes how many lie in its first
half, as the signed difference to ``c // 2`` (adaptive contexts by ``min(c, 15)``; a cell
with one point codes one bit per halving, a full or an empty half codes nothing). Well
spread samples split near evenly, so most differences are 0 or +-1. The points come out in
the tree's depth-first order, which is the order the values are coded in.

Values: integers (quantised), each predicted by the median of the neighbours already coded
(in the mesh, which the decoder has built by then), else the value coded just before it; the residual is coded as a signed Exp-Golomb integer under one of
four sets of contexts, chosen by the spread (max - min) of those neighbours: 0, <= 2,
<= 6, more (or no neighbour).

Connectivity: the decoder's mesh starts as the Delaunay triangulation of the positions
(Qhull), and rounds of edge flips take it to the encoder's mesh: Lawson's flips from the
encoder's mesh to the Delaunay one, recorded (:func:`~geodesia.meshing.flips.delaunay_path`)
and played back last round first (preceded, where cocircular points let Qhull's
triangulation differ from Lawson's, by the flips from one to the other). Each round codes
one bit per flippable edge (the flips of a round share no triangle), under contexts by how
near the edge's quad is to cocircular and by whether a flip of the previous round touched
the edge.
"""

from __future__ import annotations

import numpy as np

from .. import _core
from .flips import apply_flips, convex_edges, delaunay_path, edge_keys, edge_table, incircle, select_flips
from .rangecoder import RangeDecoder, RangeEncoder, contexts
from .raster import delaunay_faces

__all__ = ["decode_connectivity", "decode_points", "decode_values", "encode_connectivity", "encode_points", "encode_values",
           "mesh_neighbours"]

_CAP = 15


def _split(r0: int, r1: int, c0: int, c1: int) -> tuple[bool, int]:
    if r1 - r0 >= c1 - c0:
        return True, (r0 + r1) // 2
    return False, (c0 + c1) // 2


def _models() -> dict[str, list]:
    return {"one": contexts(2), "diff": [contexts(24) for _ in range(_CAP + 1)]}


def encode_points(enc: RangeEncoder, points: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Code distinct grid points (their count is coded elsewhere); returns the order they
    were coded in (indices into ``points``).

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia.meshing.rangecoder import RangeDecoder, RangeEncoder
    >>> pts = np.array([[1, 2], [5, 7], [3, 3]])
    >>> enc = RangeEncoder()
    >>> order = encode_points(enc, pts, (8, 8))
    >>> back = decode_points(RangeDecoder(enc.finish()), len(pts), (8, 8))
    >>> bool((back == pts[order]).all())
    True
    """
    pts = np.ascontiguousarray(points, dtype=np.int64)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"points: expected shape (n, 2), got {pts.shape}")
    (order,) = enc.run(_core.range_points, pts, int(shape[0]), int(shape[1]))  # the loop of decode_points, in the core
    return order


def decode_points(dec: RangeDecoder, n: int, shape: tuple[int, int]) -> np.ndarray:
    """Decode ``n`` points coded by :func:`encode_points`, in their coded order."""
    models = _models()
    out: list[tuple[int, int]] = []
    stack = [(0, shape[0], 0, shape[1], n)]
    while stack:
        r0, r1, c0, c1, c = stack.pop()
        if c == 0:
            continue
        if r1 - r0 == 1 and c1 - c0 == 1:
            if c != 1:
                raise ValueError("data: corrupt position stream (two points in one pixel)")
            out.append((r0, c0))
            continue
        rows, mid = _split(r0, r1, c0, c1)
        a, b = ((r0, mid, c0, c1), (mid, r1, c0, c1)) if rows else ((r0, r1, c0, mid), (r0, r1, mid, c1))
        area1, area2 = (a[1] - a[0]) * (a[3] - a[2]), (b[1] - b[0]) * (b[3] - b[2])
        lo, hi = max(0, c - area2), min(c, area1)
        if lo == hi:
            k = lo
        elif c == 1:
            k = dec.bit(models["one"], 0 if area1 == area2 else 1)
        else:
            k = c // 2 + dec.sint(models["diff"][min(c, _CAP)])
        if not lo <= k <= hi:
            raise ValueError("data: corrupt position stream (a cell count out of range)")
        stack.append((*b, c - k))
        stack.append((*a, k))
    return np.asarray(out, dtype=np.int64).reshape(-1, 2)


_SPREADS = (0, 2, 6)  # context bounds of the spread of the coded neighbours' values


def _prediction(nbrs: list[list[int]], i: int, q: list[int], last: int) -> tuple[int, int]:
    """The median (the upper one of an even count) of the values of ``i``'s neighbours
    coded before it, else ``last``; and the residual's context: how far those values
    spread (0, <= 2, <= 6, more or none)."""
    v = sorted(q[j] for j in nbrs[i] if j < i)
    if not v:
        return last, len(_SPREADS)
    spread = v[-1] - v[0]
    return v[len(v) // 2], sum(spread > b for b in _SPREADS)


def mesh_neighbours(faces: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The CSR adjacency ``(indptr, indices)`` of a triangulation's vertices, sorted."""
    keys = edge_keys(faces, n)
    a, b = keys // n, keys % n
    src, dst = np.concatenate([a, b]), np.concatenate([b, a])
    order = np.lexsort((dst, src))
    return np.r_[0, np.cumsum(np.bincount(src, minlength=n))], dst[order]


def _lists(neighbours: tuple[np.ndarray, np.ndarray]) -> list[list[int]]:
    indptr, indices = neighbours
    ind = indices.tolist()
    ptr = indptr.tolist()
    return [ind[ptr[i] : ptr[i + 1]] for i in range(len(ptr) - 1)]


def encode_values(enc: RangeEncoder, values: np.ndarray, neighbours: tuple[np.ndarray, np.ndarray], start: int) -> None:
    """Code integer ``values`` in index order, each predicted from its coded neighbours
    (``neighbours``: the CSR adjacency ``(indptr, indices)`` of the mesh)."""
    indptr, indices = (np.ascontiguousarray(a, dtype=np.int64) for a in neighbours)
    enc.run(_core.range_values, np.ascontiguousarray(values, dtype=np.int64), indptr, indices, int(start))  # in the core


def decode_values(dec: RangeDecoder, n: int, neighbours: tuple[np.ndarray, np.ndarray], start: int) -> np.ndarray:
    """Decode ``n`` integers coded by :func:`encode_values`."""
    q = [0] * n
    nbrs = _lists(neighbours)
    probs = [contexts(24) for _ in range(len(_SPREADS) + 1)]
    last = start
    for i in range(n):
        pred, ctx = _prediction(nbrs, i, q, last)
        q[i] = pred + dec.sint(probs[ctx])
        last = q[i]
    return np.asarray(q, dtype=np.int64)


_MARGINS = (-1e-3, -1e-2, -0.05, -0.2)  # context bounds of an edge's incircle value (<= 0: Delaunay)


def _flip_contexts(points: np.ndarray, e: object, touched: np.ndarray, first: bool) -> np.ndarray:
    """Context of each edge's flip bit: its incircle bucket, whether a flip of the last
    round touched it, and whether this is the first round."""
    bucket = np.sum(incircle(points, e)[:, None] < np.asarray(_MARGINS)[None, :], axis=1)
    return bucket + (len(_MARGINS) + 1) * ((touched[e.t1] | touched[e.t2]) + 2 * first)


def _flip_rounds(points: np.ndarray, start: np.ndarray, target: np.ndarray) -> list[np.ndarray]:
    """Per round, the keys of the edges to flip: from ``start`` (a Delaunay triangulation)
    to ``target``."""
    n = len(points)
    end, path = delaunay_path(points, target)
    rounds: list[np.ndarray] = []
    want = edge_keys(end, n)
    f = start
    for _ in range(64):  # Qhull's triangulation to Lawson's: cocircular quads
        e = edge_table(f, n)
        new = np.minimum(e.c, e.d) * n + np.maximum(e.c, e.d)
        gain = np.isin(new, want).astype(np.float64) - np.isin(e.key, want)
        take = select_flips(gain, convex_edges(points, f, e) & (gain > 0), e, len(f))
        if len(take) == 0:
            break
        rounds.append(np.sort(e.key[take]))
        f = apply_flips(f, e, take)
    return rounds + path[::-1]


def encode_connectivity(enc: RangeEncoder, points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Code the triangulation ``faces`` of ``points`` as flips from their Delaunay
    triangulation; returns the mesh the decoder will build (``faces``, unless Qhull's
    triangulation could not be flipped into Lawson's)."""
    n = len(points)
    f = delaunay_faces(points)
    rounds = _flip_rounds(points, f, np.asarray(faces, dtype=np.int64))
    enc.uint(len(rounds), contexts(12))
    models = np.asarray(contexts(4 * (len(_MARGINS) + 1)), dtype=np.int32)  # adapted in place by the core
    touched = np.zeros(len(f), dtype=bool)
    for r, keys in enumerate(rounds):
        e = edge_table(f, n)
        ok = convex_edges(points, f, e)
        bits = np.isin(e.key, keys) & ok
        take = select_flips(bits.astype(np.float64), bits, e, len(f))  # (independent already)
        bits[:] = False
        bits[take] = True
        ctx = _flip_contexts(points, e, touched, r == 0)
        enc.run(_core.range_bits, models, np.ascontiguousarray(ctx[ok], dtype=np.int64), bits[ok].astype(np.int64))
        f = apply_flips(f, e, take)
        touched = np.zeros(len(f), dtype=bool)
        touched[e.t1[take]] = touched[e.t2[take]] = True
    return f


def decode_connectivity(dec: RangeDecoder, points: np.ndarray) -> np.ndarray:
    """Decode the mesh of :func:`encode_connectivity`."""
    n = len(points)
    rounds = dec.uint(contexts(12))
    if rounds > 4 * n + 64:
        raise ValueError(f"data: corrupt connectivity stream ({rounds} flip rounds for {n} vertices)")
    models = contexts(4 * (len(_MARGINS) + 1))
    f = delaunay_faces(points)
    touched = np.zeros(len(f), dtype=bool)
    for r in range(rounds):
        e = edge_table(f, n)
        ok = convex_edges(points, f, e)
        ctx = _flip_contexts(points, e, touched, r == 0)
        take = np.asarray([i for i in np.flatnonzero(ok).tolist() if dec.bit(models, int(ctx[i]))], dtype=np.int64)
        tris = np.concatenate([e.t1[take], e.t2[take]])
        if len(np.unique(tris)) != len(tris):
            raise ValueError("data: corrupt connectivity stream (two flips share a triangle)")
        f = apply_flips(f, e, take)
        touched = np.zeros(len(f), dtype=bool)
        touched[tris] = True
        if dec.overrun > 16:
            raise ValueError("data: corrupt stream (the payload ends before its symbols)")
    return f
