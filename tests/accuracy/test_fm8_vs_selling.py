"""The course's FM-8 (8-neighbour stencil) fails at anisotropy 50; Selling stencils do not.

FM-8 is implemented here, in the test, as the reference it is: fast marching where each of
the 8 triangles (x, y1, y2) around x proposes min_t (1-t) u1 + t u2 + |x - p(t)|_M, the
minimum taken over 401 values of t. Its stencil is not causal for strong anisotropy, so its
error does not shrink with resolution.
"""

from __future__ import annotations

import heapq

import numpy as np

import geodesia

RING = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]
T = np.linspace(0, 1, 401)


def fm8(M: np.ndarray, n: int, seed: tuple[int, int], h: float) -> np.ndarray:
    u = np.full((n, n), np.inf)
    done = np.zeros((n, n), bool)
    u[seed] = 0.0
    heap = [(0.0, seed)]

    def inside(y):
        return 0 <= y[0] < n and 0 <= y[1] < n and done[y]

    def update(x):
        best = np.inf
        for k in range(8):
            a, b = RING[k], RING[(k + 1) % 8]
            y1, y2 = (x[0] + a[0], x[1] + a[1]), (x[0] + b[0], x[1] + b[1])
            ok1, ok2 = inside(y1), inside(y2)
            if ok1 and ok2:
                p = -((1 - T)[:, None] * np.array(a) + T[:, None] * np.array(b)) * h
                val = (1 - T) * u[y1] + T * u[y2] + np.sqrt(np.einsum("ti,ij,tj->t", p, M, p))
                best = min(best, float(val.min()))
            elif ok1 or ok2:
                y, o = (y1, a) if ok1 else (y2, b)
                p = np.array(o, dtype=float) * h
                best = min(best, u[y] + float(np.sqrt(p @ M @ p)))
        return best

    while heap:
        d, x = heapq.heappop(heap)
        if done[x] or d > u[x]:
            continue
        done[x] = True
        for dz in (-1, 0, 1):
            for dy in (-1, 0, 1):
                y = (x[0] + dz, x[1] + dy)
                if (dz or dy) and 0 <= y[0] < n and 0 <= y[1] < n and not done[y]:
                    v = update(y)
                    if v < u[y]:
                        u[y] = v
                        heapq.heappush(heap, (v, y))
    return u


def test_fm8_fails_where_selling_passes_at_kappa_50():
    theta, kappa = 0.5, 50.0
    q = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    M = q @ np.diag([kappa**2, 1.0]) @ q.T / kappa
    errs = {}
    for n in (41, 81):
        h = 1.0 / (n - 1)
        seed = (n // 2, n // 2)
        idx = np.indices((n, n), dtype=float)
        dx = np.stack([(idx[k] - seed[k]) * h for k in range(2)], -1)
        exact = np.sqrt(np.einsum("...i,ij,...j->...", dx, M, dx))
        inner = np.zeros((n, n), bool)  # away from the band where wide stencils are cut
        inner[n // 4 : -(n // 4), n // 4 : -(n // 4)] = True
        selling = geodesia.march(geodesia.RiemannianMetric(np.broadcast_to(M, (n, n, 2, 2)), spacing=h), [seed])
        errs[n] = (
            np.abs(fm8(M, n, seed, h) - exact)[inner].mean(),
            np.abs(selling.distance - exact)[inner].mean(),
        )
    for e8, es in errs.values():
        assert e8 > 10 * es  # measured: 26x and 14x
    assert errs[81][0] > 0.8 * errs[41][0]  # FM-8 does not converge (0.0250 -> 0.0241)
