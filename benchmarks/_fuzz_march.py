"""The ``march`` section of ``fuzz_reliability.py``: random grids, costs, tensors, seeds,
masks and options, and the checks of a returned front (shape, NaN, states, walls, reached
set, and for cost arrays two Dijkstra bounds on the grid graph)."""

from __future__ import annotations

import collections

import numpy as np

CLEAN = (ValueError, TypeError)


def _dijkstra_bounds(w, spacing, corners, lo_w, hi_w, frozen=False):
    """Upper (2d-neighbour graph, edge cost = larger end cost x step) and lower (3^d
    graph, smaller end cost x step length) Dijkstra distances from seed-cell corners
    (``corners``: flat index -> (init upper, init lower)). ``w``: per-point weights for the
    upper graph (``hi_w``) and lower graph (``lo_w``); inf marks walls."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    shape, n = w.shape, w.size
    idx = np.arange(n).reshape(shape)
    out = []
    for weights, full in ((hi_w, False), (lo_w, True)):
        rows, cols, vals = [], [], []
        offs = [o for o in np.ndindex(*(3,) * len(shape)) if any(v != 1 for v in o)]
        for o in offs:
            o = np.array(o) - 1
            if not full and np.abs(o).sum() != 1:
                continue
            sl_a = tuple(slice(max(0, -k), s - max(0, k)) for k, s in zip(o, shape, strict=True))
            sl_b = tuple(slice(max(0, k), s - max(0, -k)) for k, s in zip(o, shape, strict=True))
            step = float(np.linalg.norm(o * spacing))
            wa, wb = weights[sl_a], weights[sl_b]
            c = (np.maximum(wa, wb) if not full else np.minimum(wa, wb)) * step
            ok = np.isfinite(c) & np.isfinite(wa) & np.isfinite(wb)
            if frozen:  # the corners keep their initial values: no edge into them
                ok &= ~np.isin(idx[sl_b], list(corners))
            rows.append(idx[sl_a][ok]), cols.append(idx[sl_b][ok]), vals.append(c[ok])
        k = 1 if not full else 2
        src = np.array(list(corners), dtype=np.int64)
        init = np.array([corners[i][k - 1] for i in src])
        base = init.min() if len(init) else 0.0
        rows.append(np.full(len(src), n)), cols.append(src), vals.append(init - base + 1e-300)
        g = coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n + 1, n + 1))
        out.append(dijkstra(g.tocsr(), indices=n)[:n].reshape(shape) + base)
    return out


def _random_costs(rng, shape):
    c = np.exp(rng.uniform(0, 4) * rng.standard_normal(shape))
    if rng.random() < 0.2:
        c *= 10.0 ** rng.uniform(-200, 200)
    for value, p in ((0.0, 0.03), (np.inf, 0.1), (np.nan, 0.03), (-1.0, 0.02), (1e300, 0.04), (1e-300, 0.04)):
        if rng.random() < p:
            c[rng.random(shape) < rng.uniform(0, 0.3)] = value
    return c


def _random_march_case(rng):
    from test_path_reliability import rough_tensors

    import geodesia

    d = int(rng.integers(1, 4))
    shape = tuple(int(rng.integers(1, [61, 26, 11][d - 1])) for _ in range(d))
    tensor = d > 1 and rng.random() < 0.3
    kw = {}
    if tensor:
        h = rough_tensors(rng, shape, ["gram", "needles", "constant" if d == 2 else "gram"][int(rng.integers(3))])
        if rng.random() < 0.15:
            h = h * 10.0 ** rng.uniform(-150, 160)
        if rng.random() < 0.05:
            h[tuple(rng.integers(0, s) for s in shape)] = [np.nan, -1.0][int(rng.integers(2))]
        metric = geodesia.RiemannianMetric(h, max_anisotropy=1e5)
    else:
        metric = _random_costs(rng, shape)
        if rng.random() < 0.3:
            kw["spacing"] = tuple(10.0 ** rng.uniform(-3, 3, d)) if rng.random() < 0.7 else float(rng.uniform(-1, 2))
        if rng.random() < 0.1:
            kw["bucket_width"] = float(10.0 ** rng.uniform(-3, 0))
    n_seeds = int(rng.integers(1, 5))
    span = np.array(shape, float) - 1
    seeds = rng.uniform(0, 1, (n_seeds, d)) * span
    if rng.random() < 0.5:
        seeds = np.round(seeds)
    if rng.random() < 0.1:
        seeds[0, int(rng.integers(d))] += rng.choice([-1.5, 1.5, 1e9, np.nan, np.inf]) * (1 if rng.random() < 0.5 else -1)
    if rng.random() < 0.05:
        seeds = rng.random(shape) < 0.05
    if rng.random() < 0.2:
        kw["seed_values"] = float(rng.uniform(-5, 10)) if rng.random() < 0.9 else np.nan
    if rng.random() < 0.3:
        kw["mask"] = rng.random(shape) > rng.uniform(0, 0.4)
    order = [None, 1, 2][int(rng.integers(3))]
    method = "iterative" if rng.random() < 0.2 else "fast_marching"
    kw.update(order=order, method=method, labels=bool(rng.random() < 0.3))
    if rng.random() < 0.2:
        kw["factoring"] = bool(rng.random() < 0.5)
    if rng.random() < 0.1:
        kw["max_distance"] = float(rng.uniform(0, 20))
    if rng.random() < 0.1:
        kw["targets"] = rng.uniform(-0.5, 1.05, (2, d)) * span
    if method == "iterative":
        kw["max_sweeps"] = int(rng.choice([3000, 3000, 1, 10**20]))
    return metric, seeds, kw


def _passable(metric, kw):
    from geodesia import RiemannianMetric

    ok = np.ones(metric.shape, bool) if isinstance(metric, RiemannianMetric) else np.isfinite(metric)
    return ok & kw["mask"] if "mask" in kw else ok


def _seed_corners(seeds, shape):
    out = []
    for k, s in enumerate(np.atleast_2d(np.argwhere(seeds) if np.asarray(seeds).dtype == bool else seeds)):
        lo = np.floor(s).astype(int)
        for o in np.ndindex(*(2,) * len(shape)):
            p = np.minimum(lo + o, np.array(shape) - 1)
            out.append((tuple(p), float(np.linalg.norm(p - s)), k))
    return out


def _check_front(metric, seeds, kw, f):
    """The reasons a returned front is wrong (empty: consistent)."""
    from scipy import ndimage

    from geodesia import RiemannianMetric, State

    d, st, shape = f.distance, f.state, metric.shape
    if d.shape != shape or st.shape != shape:
        return [f"shape {d.shape} for grid {shape}"]
    bad = []
    if np.isnan(d).any():
        bad.append("NaN distance")
    sv = kw.get("seed_values", 0.0)
    fin = np.isfinite(d)
    if np.any(d[fin] < sv - 1e-9 * (1 + abs(sv))) or np.any(d == -np.inf):
        bad.append(f"distance below the seed value {sv}: {d[fin].min()}")
    if np.any(st[~fin] == State.ACCEPTED):
        bad.append("ACCEPTED point with an infinite distance")
    md = kw.get("max_distance", np.inf)
    if np.any(d[fin] > md * (1 + 1e-9) + 1e-12):
        bad.append("finite distance beyond max_distance")
    passable = _passable(metric, kw)
    comp, _ = ndimage.label(passable)
    corners = [c for c in _seed_corners(seeds, shape) if passable[c[0]]]
    # the front starts from the seed-cell corners it gave a value (a corner cut off from its
    # seed by walls inside the cell may stay unreached)
    live = np.isin(comp, [comp[c[0]] for c in corners if np.isfinite(d[c[0]])]) & passable
    if np.any(fin & ~live):
        bad.append(f"{int(np.sum(fin & ~live))} points reached behind a wall")
    if f.stop == "complete" and "targets" not in kw and md == np.inf:
        if np.any(live & ~fin):
            bad.append(f"stop='complete' but {int(np.sum(live & ~fin))} connected points unreached")
        if np.any(fin & (st != State.ACCEPTED)):
            bad.append("finite distance not ACCEPTED after stop='complete'")
        exact_queue = "bucket_width" not in kw  # the untidy queue's error is documented, not bounded here
        if not isinstance(metric, RiemannianMetric) and corners and not bad and np.isfinite(sv) and exact_queue:
            bad += _check_bounds(metric, kw, f, corners, sv)
    return bad


def _check_bounds(cost, kw, f, corners, sv):
    h = np.broadcast_to(np.asarray(kw.get("spacing") or 1.0, float), (cost.ndim,))
    if not np.all(np.isfinite(cost[_passable(cost, kw)])) or cost[np.isfinite(cost)].max() > 1e250:
        return []
    w = np.where(_passable(cost, kw), cost, np.inf)
    groups = collections.defaultdict(list)
    for p, r, k in corners:
        groups[k].append((p, r))
    init = {}
    for g in groups.values():  # each seed's cell: its corners at r cells, costs between wmin and wmax
        wmax, wmin = max(w[p] for p, _ in g), min(w[p] for p, _ in g)
        for p, r in g:
            key = int(np.ravel_multi_index(p, cost.shape))
            hi0, lo0 = sv + r * np.max(h) * wmax, sv + 0.5 * r * np.min(h) * wmin
            old = init.get(key, (np.inf, np.inf))
            init[key] = (min(old[0], hi0), min(old[1], lo0))
    hi, lo = _dijkstra_bounds(w, h, init, w, w)
    d = f.distance
    fin = np.isfinite(d) & np.isfinite(hi)
    slack = 1e-9 * (1 + np.abs(hi))
    if "bucket_width" in kw:
        slack = slack + 4 * kw["bucket_width"] * np.min(w) * np.min(h) * sum(cost.shape)
    up = 1.02 if f.order == 1 else 1.5
    bad = []
    over = fin & (d - sv > up * (hi - sv) + slack)
    if np.any(over):
        cell = np.zeros(d.shape, bool)
        cell[tuple(np.array([c[0] for c in corners]).T)] = True
        k = np.unravel_index(np.argmax(np.where(over, d - up * hi, -np.inf)), d.shape)
        # the seed-cell corners keep their point-source value: bounded from them, is the rest right?
        kept = {key: (d.flat[key], v[1]) for key, v in init.items()}
        hi2 = _dijkstra_bounds(w, h, kept, w, w, frozen=True)[0]
        rest = fin & ~cell & (d - sv > up * (hi2 - sv) + slack)
        where = "seed cell: " if not np.any(rest) else ""
        bad.append(f"{where}above the upper bound at {tuple(map(int, k))}: {d[k]:.6g} > {up} x {hi[k]:.6g}")
    if np.any(d[fin] - sv < 0.5 * (lo[fin] - sv) - slack[fin]):
        k = np.argmin(d[fin] - 0.5 * lo[fin])
        bad.append(f"below the lower bound: {d[fin][k]:.6g} < 0.5 x {lo[fin][k]:.6g}")
    return bad


def case_march(rng, _tmp):
    import geodesia

    try:
        metric, seeds, kw = _random_march_case(rng)  # a RiemannianMetric checks its tensors
        f = geodesia.march(metric, seeds, **kw)
    except CLEAN as exc:
        return "error", f"{type(exc).__name__}: {str(exc)[:80]}"
    except Exception as exc:  # noqa: BLE001 - a crash for this campaign: not a documented error
        return "CRASH", f"{type(exc).__name__}: {exc}"
    bad = _check_front(metric, seeds, kw, f)
    if bad and all(x.startswith("seed cell") for x in bad):
        return "seed-cell", "; ".join(bad)
    return ("WRONG", "; ".join(bad)) if bad else ("ok", "")
