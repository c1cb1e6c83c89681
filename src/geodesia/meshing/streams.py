"""The codec's symbol streams: vertex positions as kd-tree counts, vertex values as
predicted residuals, connectivity as rounds of edge-flip bits, all through the range coder.

Positions: the points of a ``h x w`` grid (distinct) are coded by recursive halving of the
grid (the longer side first): a cell with ``c`` points codes how many lie in its first
half, as the signed difference to ``c // 2`` (adaptive contexts by ``min(c, 15)``; a cell
with one point codes one bit per halving, a full or an empty half codes nothing). Well
spread samples split near evenly, so most differences are 0 or +-1. The points come out in
the tree's depth-first order, which is the order the values are coded in.

Values: integers (quantised), each predicted by the median of the neighbours already coded
(in the Delaunay graph of the positions, which the decoder builds first), else the value
coded just before it; the residual is coded as a signed Exp-Golomb integer under one of
four sets of contexts, chosen by the spread (max - min) of those neighbours: 0, <= 2,
<= 6, more (or no neighbour).

Connectivity: the decoder's mesh starts as the Delaunay triangulation of the positions,
flipped by the data-dependent (total variation) rule; then come ``rounds`` rounds of
flips chosen by the encoder to lower the L2 error, one bit per flippable edge per round
(an independent set of edges; contexts by the variation of the values across the quad and
by whether a flip of the previous round touched the edge).
"""

from __future__ import annotations

import numpy as np

from .. import _core
from .flips import EdgeTable, apply_flips, convex_edges, edge_table
from .rangecoder import RangeDecoder, RangeEncoder, contexts
from .raster import as_mesh_grid

__all__ = ["decode_flips", "decode_points", "decode_values", "encode_flips", "encode_points", "encode_values"]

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


def _lists(neighbours: tuple[np.ndarray, np.ndarray]) -> list[list[int]]:
    indptr, indices = neighbours
    ind = indices.tolist()
    ptr = indptr.tolist()
    return [ind[ptr[i] : ptr[i + 1]] for i in range(len(ptr) - 1)]


def encode_values(enc: RangeEncoder, values: np.ndarray, neighbours: tuple[np.ndarray, np.ndarray], start: int) -> None:
    """Code integer ``values`` in index order, each predicted from its coded neighbours
    (``neighbours``: the CSR adjacency ``(indptr, indices)`` of the Delaunay graph)."""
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


def _flip_contexts(e: EdgeTable, values: np.ndarray, step: float, touched: np.ndarray) -> np.ndarray:
    """Context of each edge's flip bit: how much the values vary across the quad (0, 1,
    2+ steps) and, after the first round, whether a flip of the last round touched it."""
    dv = np.maximum(np.abs(values[e.a] - values[e.b]), np.abs(values[e.c] - values[e.d])) / step
    bucket = np.minimum(np.round(dv).astype(np.int64), 3) - 1
    return np.maximum(bucket, 0) + 3 * (touched[e.t1] | touched[e.t2])


def _flip_round(points: np.ndarray, faces: np.ndarray, values: np.ndarray) -> tuple[EdgeTable, np.ndarray]:
    """The interior edges and which of them carry a flip bit: convex quads whose four
    values are not all equal (a flip there changes nothing)."""
    e = edge_table(faces, len(points))
    same = (values[e.a] == values[e.b]) & (values[e.a] == values[e.c]) & (values[e.a] == values[e.d])
    return e, convex_edges(points, faces, e) & ~same


def encode_flips(enc: RangeEncoder, points: np.ndarray, faces: np.ndarray, values: np.ndarray, step: float,
                 image: np.ndarray, rounds: int) -> np.ndarray:  # fmt: skip
    """Code up to ``rounds`` rounds of the flips that lower the L2 error against ``image``
    (values fixed): per round, one bit per flippable edge; returns the flipped faces."""
    enc.uint(rounds, contexts(4))
    p, f, _ = as_mesh_grid(points, faces, np.shape(image))
    v = np.ascontiguousarray(values, dtype=np.float64)
    (faces,) = enc.run(_core.range_flips, p, f, v, float(step), np.ascontiguousarray(image, dtype=np.float64), int(rounds))
    return faces  # the rounds in the core: the same bits and faces as the decoder's loop reads


def decode_flips(dec: RangeDecoder, points: np.ndarray, faces: np.ndarray, values: np.ndarray, step: float) -> np.ndarray:
    """Decode and apply the flips of :func:`encode_flips`."""
    rounds = dec.uint(contexts(4))
    if rounds > 64:
        raise ValueError(f"data: corrupt connectivity stream ({rounds} flip rounds)")
    models = contexts(6)
    touched = np.zeros(len(faces), dtype=bool)
    for _ in range(rounds):
        e, ok = _flip_round(points, faces, values)
        ctx = _flip_contexts(e, values, step, touched)
        take = np.asarray([i for i in np.flatnonzero(ok).tolist() if dec.bit(models, int(ctx[i]))], dtype=np.int64)
        tris = np.concatenate([e.t1[take], e.t2[take]])
        if len(np.unique(tris)) != len(tris):
            raise ValueError("data: corrupt connectivity stream (two flips share a triangle)")
        faces = apply_flips(faces, e, take)
        touched = np.zeros(len(faces), dtype=bool)
        touched[tris] = True
    return faces
