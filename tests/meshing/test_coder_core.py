"""The core's range-coded streams (src/cpp/rangecoder.hpp) against the Python coder they
replaced in the encoder (kept here as the reference, on RangeEncoder's own bit and sint):
the same bytes, the same order, and the Python decoders read them back."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import Delaunay

from geodesia import _core
from geodesia.meshing.rangecoder import RangeDecoder, RangeEncoder, contexts
from geodesia.meshing.streams import decode_points, decode_values, encode_points, encode_values


def _points_reference(enc: RangeEncoder, pts: np.ndarray, shape: tuple[int, int]) -> list[int]:
    models = {"one": contexts(2), "diff": [contexts(24) for _ in range(16)]}
    out: list[int] = []
    stack = [(0, shape[0], 0, shape[1], np.arange(len(pts)))]
    while stack:
        r0, r1, c0, c1, idx = stack.pop()
        c = len(idx)
        if c == 0:
            continue
        if r1 - r0 == 1 and c1 - c0 == 1:
            out.append(int(idx[0]))
            continue
        rows = r1 - r0 >= c1 - c0
        mid = (r0 + r1) // 2 if rows else (c0 + c1) // 2
        first = (pts[idx, 0] if rows else pts[idx, 1]) < mid
        a, b = ((r0, mid, c0, c1), (mid, r1, c0, c1)) if rows else ((r0, r1, c0, mid), (r0, r1, mid, c1))
        k = int(first.sum())
        area1, area2 = (a[1] - a[0]) * (a[3] - a[2]), (b[1] - b[0]) * (b[3] - b[2])
        if max(0, c - area2) != min(c, area1):
            if c == 1:
                enc.bit(models["one"], 0 if area1 == area2 else 1, k)
            else:
                enc.sint(k - c // 2, models["diff"][min(c, 15)])
        stack.append((*b, idx[~first]))
        stack.append((*a, idx[first]))
    return out


def _values_reference(enc: RangeEncoder, q: list[int], indptr: np.ndarray, indices: np.ndarray, start: int) -> None:
    probs = [contexts(24) for _ in range(4)]
    last = start
    for i in range(len(q)):
        v = sorted(q[j] for j in indices[indptr[i] : indptr[i + 1]] if j < i)
        pred, ctx = (last, 3) if not v else (v[len(v) // 2], sum(v[-1] - v[0] > b for b in (0, 2, 6)))
        enc.sint(q[i] - pred, probs[ctx])
        last = q[i]


@pytest.mark.parametrize(("n", "shape"), [(1, (1, 1)), (40, (16, 23)), (300, (64, 64)), (500, (37, 200))])
def test_points_match_the_python_coder(n, shape):
    rng = np.random.default_rng(n)
    flat = rng.choice(shape[0] * shape[1], size=n, replace=False)
    pts = np.c_[flat // shape[1], flat % shape[1]]
    ref, got = RangeEncoder(), RangeEncoder()
    ref.bit(contexts(1), 0, 1)  # a state that is not the initial one
    got.bit(contexts(1), 0, 1)
    order_ref = _points_reference(ref, pts, shape)
    order = encode_points(got, pts, shape)
    assert order.tolist() == order_ref
    data = got.finish()
    assert data == ref.finish()
    dec = RangeDecoder(data)
    dec.bit(contexts(1), 0)
    np.testing.assert_array_equal(decode_points(dec, n, shape), pts[order])


def test_values_and_bits_match_the_python_coder():
    rng = np.random.default_rng(3)
    pts = rng.uniform(0, 100, (200, 2))
    indptr, indices = Delaunay(pts).vertex_neighbor_vertices
    q = rng.integers(-40, 300, 200)
    ref, got = RangeEncoder(), RangeEncoder()
    _values_reference(ref, q.tolist(), indptr, indices, 7)
    encode_values(got, q, (indptr, indices), 7)
    ctx, bits = rng.integers(0, 6, 500), rng.integers(0, 2, 500)
    models = contexts(6)
    for c, b in zip(ctx.tolist(), bits.tolist(), strict=True):
        ref.bit(models, c, b)
    probs = np.full(6, 1024, dtype=np.int32)
    assert got.run(_core.range_bits, probs, ctx, bits) == ()
    assert probs.tolist() == models
    data = got.finish()
    assert data == ref.finish()
    np.testing.assert_array_equal(decode_values(RangeDecoder(data), 200, (indptr, indices), 7), q)


def _state() -> tuple[int, int, int, int]:
    e = RangeEncoder()
    return e.low, e.range, e.cache, e.cache_size


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: _core.range_points(*_state(), np.array([[1, 1], [1, 1]]), 4, 4), "points must be distinct"),
        (lambda: _core.range_points(*_state(), np.array([[4, 1]]), 4, 4), "points must lie in the grid"),
        (lambda: _core.range_points(*_state(), np.array([[-1, 1]]), 4, 4), "points must lie in the grid"),
        (lambda: _core.range_points(*_state(), np.zeros((2, 3), dtype=np.int64), 4, 4), "points must have shape"),
        (lambda: _core.range_points(*_state(), np.zeros((1, 2), dtype=np.int64), 0, 4), "shape must be"),
        (lambda: _core.range_points(0, 0, 0, 1, np.zeros((1, 2), dtype=np.int64), 4, 4), "not a range coder state"),
        (lambda: _core.range_bits(*_state(), np.full(2, 1024, dtype=np.int32), np.array([2]), np.array([1])), "ctx index"),
        (lambda: _core.range_bits(*_state(), np.zeros(2, dtype=np.int32), np.array([0]), np.array([1])), "probs must be"),
        (lambda: _core.range_bits(*_state(), np.full(2, 1024, dtype=np.int32), np.array([0]), np.array([1, 0])), "one length"),
        (lambda: _core.range_values(*_state(), np.zeros(3, dtype=np.int64), np.array([0, 1, 1]), np.array([0]), 0), "indptr"),
        (lambda: _core.range_values(*_state(), np.zeros(2, dtype=np.int64), np.array([0, 2, 1]), np.array([0]), 0), "indptr"),
        (lambda: _core.range_values(*_state(), np.zeros(2, dtype=np.int64), np.array([0, 1, 1]), np.array([5]), 0), "indices"),
        (lambda: _core.range_values(*_state(), np.array([2**41, 0]), np.array([0, 0, 0]), np.zeros(0, dtype=np.int64), 0),
         "values must lie within"),
    ],
)  # fmt: skip
def test_the_core_checks_its_arguments(call, message):
    with pytest.raises(ValueError, match=message):
        call()
