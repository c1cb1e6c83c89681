#!/usr/bin/env python
"""Which vesselness cost keeps traces on the vessels? A grid of ``p``, ``eps`` and scales
on the HRF fundus photographs, scored against the manual vessel masks.

    python benchmarks/bench_trace_defaults.py [--pairs 40] [--pairs-3d 20] [--seed 0] [--keep] [--out ...md]
    python benchmarks/bench_trace_defaults.py --from benchmarks/RESULTS_trace_defaults.npz  # rewrite the table only

Protocol: that of ``validate_hrf.py`` (whose loading and pair sampling are reused): endpoint
pairs on the skeleton of the manual mask, 30-300 px apart along it (fixed seed), each
traced on the green channel cropped to the pair's box + 40 px. Per setting, the share of
each trace's samples (one per pixel of length) inside the manual mask, and within 2 px of
it, is reported as mean and min over all pairs of all images.

Settings: the vesselness cost ``W = (eps + V / max V)**-p`` of
:func:`geodesia.metrics.vesselness` (dark vessels) for ``p`` in {1, 2, 3}, ``eps`` in
{1e-3, 1e-2, 1e-1} and six sets of scales (:data:`SCALES`); and the plain background-removal cost
:func:`geodesia.metrics.background_removal_cost` for comparison. The vesselness filter
runs once per crop and scale set (:func:`geodesia.metrics.vesselness_filter`); the costs
for each ``p`` and ``eps`` are built from its response exactly as ``vesselness`` builds
them (checked on the first crop).
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import validate_hrf as hrf

import geodesia
from geodesia import metrics
from geodesia.metrics.radii import RADIUS_FACTOR

ROOT = Path(__file__).resolve().parents[1]
PS = (1.0, 2.0, 3.0)
EPSS = (1e-3, 1e-2, 1e-1)
#: Scale sets (sigmas, physical units: px on HRF, mm on the 3-D sample). HRF's manual masks give
#: vessel radii (distance to the background on the mask's skeleton) of 2 / 4 / 10 / 14 px
#: (10th / 50th / 90th / 99th percentile, 01_h) and 1 / 3 / 8 / 17 px (01_dr).
SCALES = (
    (1.0, 2.0, 4.0),
    (1.5, 3.0, 5.0),
    (2.0, 4.0, 8.0),
    (1.0, 2.0, 4.0, 8.0),
    (1.5, 3.0, 6.0, 12.0),
    (1.0, 2.0, 4.0, 8.0, 16.0),
    metrics.default_sigmas(3),  # the scales of radii 1, 2, 4, 8 in 3-D (radius = sqrt(2) sigma)
)
BACKGROUND = ((5.0, 1.0, 1e-2), (8.0, 1.0, 1e-2), (5.0, 2.0, 1e-2))  # (sigma, p, eps)
MARGIN = 40


def _crop(case: hrf.Case, ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lo = np.maximum(ref.min(0).astype(int) - MARGIN, 0)
    hi = np.minimum(ref.max(0).astype(int) + MARGIN + 1, case.image.shape)
    return case.image[lo[0] : hi[0], lo[1] : hi[1]], lo


def _clamped(path: geodesia.Path, metric: geodesia.IsotropicMetric) -> float:
    """Share of the path's samples at the metric's radius limit (the largest scale); NaN
    without a radius map (background removal)."""
    if path.radii is None or metric.radius_limit is None:
        return float("nan")
    return float((path.radii >= metric.radius_limit * (1 - 1e-6)).mean())


def _trace(metric: geodesia.IsotropicMetric, ends: list[np.ndarray], roi: str | None = None) -> geodesia.Path:
    """The minimal path, resampled every 1 px (0.5 in 3-D); the clamp warning silenced
    (the share is measured instead)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return geodesia.minimal_path(metric, ends, roi=roi).resample(1.0 if metric.ndim == 2 else 0.5)


def _score(case: hrf.Case, metric: geodesia.IsotropicMetric, ref: np.ndarray, lo: np.ndarray) -> tuple[float, float, float]:
    """Share of the trace's samples inside the mask, within hrf.TOLERANCE of it, and at the
    largest scale."""
    path = _trace(metric, [ref[0] - lo, ref[-1] - lo])
    ij = np.rint(path.points + lo).astype(int)
    inside = float(case.vessels[ij[:, 0], ij[:, 1]].mean())
    return inside, float((case.gap[ij[:, 0], ij[:, 1]] <= hrf.TOLERANCE).mean()), _clamped(path, metric)


def _cost(
    v: metrics.Vesselness, sigmas: tuple[float, ...], p: float, eps: float, spacing: object = None
) -> geodesia.IsotropicMetric:
    """The cost of :func:`geodesia.metrics.vesselness` (with its radius map and limit) from
    a filter's result."""
    r = v.response.astype(np.float64)
    if r.max() > 0:
        r /= r.max()
    limit = RADIUS_FACTOR[r.ndim] * max(sigmas)
    return geodesia.IsotropicMetric((eps + r) ** -p, spacing=spacing).with_radius(v.radius, limit=limit)


def _fmt(sigmas: tuple[float, ...]) -> str:
    """``(1, 2, 4)``, ``(0.707, 1.41, 2.83, 5.66)``."""
    return "(" + ", ".join(f"{x:.3g}" for x in sigmas) + ")"


def settings() -> list[str]:
    """The names of the settings, in table order."""
    names = [f"vesselness sigmas {_fmt(s)}, p={p:g}, eps={e:g}" for s, p, e in itertools.product(SCALES, PS, EPSS)]
    return names + [f"background sigma={s:g}, p={p:g}, eps={e:g}" for s, p, e in BACKGROUND]


def evaluate_pair(case: hrf.Case, ref: np.ndarray) -> list[tuple[float, float, float]]:
    """Scores of one pair under every setting, in the order of :func:`settings`."""
    crop, lo = _crop(case, ref)
    out = []
    for sig in SCALES:
        v = metrics.vesselness_filter(crop, sig, bright=False)
        out += [_score(case, _cost(v, sig, p, e), ref, lo) for p, e in itertools.product(PS, EPSS)]
    for s, p, e in BACKGROUND:
        out.append(_score(case, metrics.background_removal_cost(crop, s, bright=False, p=p, eps=e), ref, lo))
    return out


def _check_cost(case: hrf.Case, ref: np.ndarray) -> None:
    """The response-built cost is the library's (so the grid measures the library)."""
    crop, _ = _crop(case, ref)
    lib = metrics.vesselness(crop, SCALES[0], bright=False, p=2.0, eps=1e-2)
    own = _cost(metrics.vesselness_filter(crop, SCALES[0], bright=False), SCALES[0], 2.0, 1e-2)
    np.testing.assert_allclose(own.cost, lib.cost, rtol=1e-6)
    np.testing.assert_array_equal(own.radius, lib.radius)
    assert own.radius_limit == lib.radius_limit


def evaluate(n_pairs: int, seed: int) -> tuple[np.ndarray, float]:
    """Scores, shape (pairs of all images, settings, 3): inside, near, at the largest scale; and the time taken."""
    t0 = time.perf_counter()
    rows = []
    for k, name in enumerate(hrf.IMAGES):
        case = hrf.load(name)
        refs = hrf.pairs(case, n_pairs, seed)
        if k == 0:
            _check_cost(case, refs[0])
        rows += [evaluate_pair(case, ref) for ref in refs]
        print(f"{name}: {len(refs)} pairs, {time.perf_counter() - t0:.0f} s", flush=True)
    return np.asarray(rows), time.perf_counter() - t0


NOISE_3D = 0.5  # std of the Gaussian noise added to the 3-D sample (values in [0, 1])


def evaluate_3d(n_pairs: int, seed: int) -> np.ndarray:
    """The 3-D sample (bright tubes, 1.5 x 1 x 1 mm voxels, radii 2-5 mm) with Gaussian
    noise added (std :data:`NOISE_3D`, fixed seed): ``n_pairs`` pairs of points on the true
    centre lines of two different branches, traced on the whole volume under every setting
    (scales in mm). Per pair: the share inside the true vessel mask and within 1 mm of it."""
    from scipy.ndimage import distance_transform_edt

    from geodesia.data import load_vessel_tree

    tree = load_vessel_tree()
    rng = np.random.default_rng(seed)
    image = tree.image + rng.normal(0.0, NOISE_3D, tree.image.shape)
    gap = distance_transform_edt(~tree.mask, sampling=tree.spacing)
    ends = []
    for _ in range(n_pairs):
        i, j = rng.choice(len(tree.centerlines), 2, replace=False)
        ends.append([tree.centerlines[k][rng.integers(len(tree.centerlines[k]))] for k in (i, j)])

    def score(m: geodesia.IsotropicMetric) -> np.ndarray:
        rows = []
        for ab in ends:
            path = _trace(m, ab, roi="auto")
            ij = tuple(np.rint(path.points).astype(int).T)
            rows.append((tree.mask[ij].mean(), (gap[ij] <= 1.0).mean(), _clamped(path, m)))
        return np.asarray(rows)

    cols = []
    for sig in SCALES:
        v = metrics.vesselness_filter(image, sig, spacing=tree.spacing)
        cols += [score(_cost(v, sig, p, e, tree.spacing)) for p, e in itertools.product(PS, EPSS)]
    for s, p, e in BACKGROUND:
        cols.append(score(metrics.background_removal_cost(image, s, p=p, eps=e, spacing=tree.spacing)))
    return np.stack(cols, axis=1)


OLD = "vesselness sigmas (1, 2, 4), p=1, eps=0.01"  # the defaults before this benchmark
CT = ROOT.parent / "shared" / "datasets" / "peyre_volumes_3d" / "vessels.bin"


def load_ct() -> np.ndarray:
    """The 128^3 cardiac CT angiography crop of the Numerical Tours (uint8, Fortran order)."""
    raw = CT.read_bytes()
    shape = tuple(int(n) for n in np.frombuffer(raw[:6], "<u2"))
    return np.frombuffer(raw[6:], np.uint8).reshape(shape, order="F").astype(np.float64) / 255.0


def ct_names() -> list[str]:
    """The settings of :func:`evaluate_ct`."""
    flat = _fmt(metrics.default_sigmas(2))
    return [OLD, f"the 2-D default scales {flat} in 3-D", f"library defaults now ({_fmt(metrics.default_sigmas(3))})"]


def evaluate_ct(n_pairs: int, seed: int) -> tuple[list[str], np.ndarray]:
    """The real CT volume (no annotation, 1 voxel = 1 unit): ``n_pairs`` pairs of its brightest
    voxels (top 0.2 % of the volume smoothed at sigma 1, 20-60 voxels apart, fixed seed),
    traced under the old defaults, the 2-D default scales and the library's defaults
    (``from_name("vesselness")``).
    Per pair: the share of samples in contrast-filled voxels (smoothed intensity >= the
    volume's 95th percentile; a proxy, there is no manual mask), the length over the
    straight distance, and the share at the largest scale. Returns the names and the
    scores, shape (pairs, 3, 3)."""
    from scipy.ndimage import gaussian_filter

    vol = load_ct()
    smooth = gaussian_filter(vol, 1.0)
    bright = np.argwhere(smooth >= np.quantile(smooth, 0.998))
    contrast = smooth >= np.quantile(smooth, 0.95)
    rng = np.random.default_rng(seed)
    ends: list[list[np.ndarray]] = []
    while len(ends) < n_pairs:
        a, b = bright[rng.integers(len(bright), size=2)]
        if 20 <= np.linalg.norm(a - b) <= 60:
            ends.append([a.astype(np.float64), b.astype(np.float64)])
    old_sig = (1.0, 2.0, 4.0)
    flat = metrics.default_sigmas(2)
    metrics_ = (
        _cost(metrics.vesselness_filter(vol, old_sig), old_sig, 1.0, 1e-2),
        _cost(metrics.vesselness_filter(vol, flat), flat, 1.0, 1e-2),
        metrics.from_name("vesselness", vol),
    )
    costs = dict(zip(ct_names(), metrics_, strict=True))
    out = np.empty((n_pairs, len(costs), 3))
    for j, m in enumerate(costs.values()):
        for k, ab in enumerate(ends):
            path = _trace(m, ab, roi="auto")
            ij = tuple(np.rint(path.points).astype(int).T)
            out[k, j] = contrast[ij].mean(), path.length / np.linalg.norm(ab[1] - ab[0]), _clamped(path, m)
    return list(costs), out


def ct_lines(names: list[str], scores: np.ndarray, n_pairs: int) -> list[str]:
    """The CT table."""
    lines = [
        (
            f"The real CT (Numerical Tours `vessels.bin`, 128^3, no annotation): {n_pairs} pairs of its brightest voxels "
            "(top 0.2 % after smoothing at sigma 1, 20-60 voxels apart), traced on the whole volume; the share of each "
            "trace's samples in contrast-filled voxels (smoothed intensity >= the 95th percentile: a proxy), its length "
            "over the straight distance, and the share at the largest scale."
        ),
        "",
        (
            "| setting | in contrast: mean (min) | length / straight: median (max) | at the largest scale: mean "
            "| vs old default: mean diff (s.e.) | pairs better / worse |"
        ),
        "|---|---|---|---|---|---|",
    ]
    for j, name in enumerate(names):
        ins, ratio, top = scores[:, j].T
        d = ins - scores[:, 0, 0]
        se = d.std(ddof=1) / np.sqrt(len(d))
        lines.append(
            f"| {name} | {100 * ins.mean():.1f} % ({100 * ins.min():.1f} %) | {np.median(ratio):.2f} ({ratio.max():.2f}) "
            f"| {100 * top.mean():.0f} % | {100 * d.mean():+.1f} ({100 * se:.1f}) | {int((d > 1e-9).sum())} / {int((d < -1e-9).sum())} |"
        )
    return lines


def table(scores: np.ndarray, groups: dict[str, slice], near: str = "within 2 px") -> list[str]:
    """Markdown rows, one per setting, sorted by mean share inside the mask; the share at
    the largest scale (where radii clamp); the paired difference to :data:`OLD` (mean over
    pairs, its standard error, pairs better / worse)."""
    names = settings()
    base = scores[:, names.index(OLD), 0]
    lines = [
        "| setting | inside the mask: mean (min) | " + " | ".join(f"{n}: mean" for n in groups)
        + f" | {near}: mean (min) | at the largest scale: mean | vs old default: mean diff (s.e.) | pairs better / worse |",
        "|---|---|" + "---|" * len(groups) + "---|---|---|---|",
    ]  # fmt: skip
    order = np.argsort(-scores[:, :, 0].mean(0), kind="stable")
    for j in order:
        ins, close, top = scores[:, j, 0], scores[:, j, 1], scores[:, j, 2]
        d = ins - base
        each = " | ".join(f"{100 * ins[g].mean():.1f} %" for g in groups.values())
        se = d.std(ddof=1) / np.sqrt(len(d))
        clamp = "-" if np.isnan(top).all() else f"{100 * np.nanmean(top):.0f} %"
        lines.append(f"| {names[j]} | {100 * ins.mean():.1f} % ({100 * ins.min():.1f} %) | {each} "
                     f"| {100 * close.mean():.1f} % ({100 * close.min():.1f} %) | {clamp} | {100 * d.mean():+.1f} ({100 * se:.1f}) "
                     f"| {int((d > 1e-9).sum())} / {int((d < -1e-9).sum())} |")  # fmt: skip
    return lines


def summary(scores: np.ndarray, new: str, near: str = "within 2 px") -> str:
    """The old defaults against ``new`` (a name of :func:`settings`), in a sentence."""
    names = settings()
    o, n = scores[:, names.index(OLD)], scores[:, names.index(new)]
    d = n[:, 0] - o[:, 0]
    se = d.std(ddof=1) / np.sqrt(len(d))

    def pct(x: np.ndarray) -> str:
        return f"{100 * x.mean():.1f} % (min {100 * x.min():.1f} %)"

    return (
        f"inside the mask {pct(n[:, 0])}, was {pct(o[:, 0])}; {near} {pct(n[:, 1])}, was {pct(o[:, 1])}; "
        f"at the largest scale {100 * np.nanmean(n[:, 2]):.0f} %, was {100 * np.nanmean(o[:, 2]):.0f} %; "
        f"paired difference {100 * d.mean():+.1f} points (s.e. {100 * se:.1f}), {int((d > 1e-9).sum())} pairs better, "
        f"{int((d < -1e-9).sum())} worse"
    )


def write(out: Path, args: argparse.Namespace, hrf_scores: np.ndarray, tree_scores: np.ndarray, seconds: float) -> list[str]:
    """The results file: the summary, both tables and the defaults the library now has."""
    entry = metrics.METRIC_KINDS["vesselness"].options
    radii = _fmt(metrics.DEFAULT_RADII)
    new = {nd: f"vesselness sigmas {_fmt(metrics.default_sigmas(nd))}, p={entry['p']:g}, eps={entry['eps']:g}" for nd in (2, 3)}
    head = [
        (
            f"**Defaults chosen** (library, CLI, napari plugin): the scales of vessel radii {radii} (physical units; "
            f"`metrics.DEFAULT_RADII`, sigma = radius / RADIUS_FACTOR[ndim]): 2-D {_fmt(metrics.default_sigmas(2))}, "
            f"3-D {_fmt(metrics.default_sigmas(3))}; p={entry['p']:g}, eps={entry['eps']:g}. Before: {OLD} in 2-D and 3-D."
        ),
        "",
        f"* HRF, {len(hrf_scores)} pairs, {new[2]}: {summary(hrf_scores, new[2])}.",
        f"* 3-D sample, {len(tree_scores)} pairs, {new[3]}: {summary(tree_scores, new[3], 'within 1 mm')}.",
        "",
    ]
    n = len(hrf_scores) // len(hrf.IMAGES)
    groups = {name: slice(k * n, (k + 1) * n) for k, name in enumerate(hrf.IMAGES)}
    lines = [
        "# Tracing defaults: which cost keeps traces on the vessels",
        "",
        *head,
        (
            f"`python benchmarks/bench_trace_defaults.py --pairs {args.pairs} --pairs-3d {args.pairs_3d} --ct-pairs {args.ct_pairs} "
            f"--seed {args.seed}` "
            f"({seconds:.0f} s on a shared 2-core machine). "
            "HRF fundus photographs, green channel, dark vessels: the protocol of `validate_hrf.py` "
            f"({n} endpoint pairs per image on the skeleton of the manual mask, 30-300 px apart, crop = box + 40 px); "
            "the share of each trace's samples (one per px of length) inside the manual mask, over all pairs of both images, "
            "and the share where the radius reads the largest scale (the clamp `minimal_path` warns about). "
            "Vesselness: `W = (eps + V / max V)**-p`, sigmas in px (2-D: radius = sigma); "
            "background: `background_removal_cost(sigma, p, eps)`."
        ),
        "",
        *table(hrf_scores, groups),
        "",
        (
            f"The 3-D sample (`geodesia.data.load_vessel_tree`, 1.5 x 1 x 1 mm voxels, radii 2-5 mm, values in [0, 1]) with "
            f"Gaussian noise of std {NOISE_3D:g} added: {len(tree_scores)} pairs of points on the true centre lines of two "
            "different branches, traced on the whole volume (sigmas in mm, 3-D: radius = sqrt(2) sigma); the share inside "
            "the true vessel mask (and within 1 mm of it)."
        ),
        "",
        *table(tree_scores, {"tree": slice(None)}, near="within 1 mm"),
        "",
        (
            f"Library defaults now (`geodesia.metrics.vesselness`, `METRIC_KINDS['vesselness']`, CLI, napari plugin): "
            f"sigmas {_fmt(metrics.default_sigmas(2))} in 2-D, {_fmt(metrics.default_sigmas(3))} in 3-D "
            f"(`default_sigmas`), p={entry['p']:g}, eps={entry['eps']:g}."
        ),
    ]
    out.write_text("\n".join(lines) + "\n")
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=40, help="endpoint pairs per HRF image")
    ap.add_argument("--pairs-3d", type=int, default=20, help="endpoint pairs on the 3-D sample")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "RESULTS_trace_defaults.md"))
    ap.add_argument("--keep", action="store_true", help="also save the raw scores and the seconds next to --out (.npz)")
    ap.add_argument("--ct-pairs", type=int, default=0, help="also trace pairs on the real CT (old defaults and the library's)")
    ap.add_argument("--from", dest="saved", help="write the results file from the scores --keep saved (no tracing)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    if args.saved:
        with np.load(args.saved) as z:
            scores, tree, seconds = z["hrf"], z["tree"], float(z["seconds"])
            args.pairs, args.pairs_3d, args.seed, args.ct_pairs = (int(z[k]) for k in ("pairs", "pairs_3d", "seed", "ct_pairs"))
            ct = z["ct"] if args.ct_pairs else None
    else:
        if not hrf.HRF.is_dir():
            raise SystemExit(f"needs the HRF images in {hrf.HRF}")
        t0 = time.perf_counter()
        scores, _ = evaluate(args.pairs, args.seed)
        if args.keep:  # the HRF scores first: the 3-D part comes after minutes of tracing
            np.save(out.with_suffix(".hrf.npy"), scores)
        tree = evaluate_3d(args.pairs_3d, args.seed)
        ct = evaluate_ct(args.ct_pairs, args.seed)[1] if args.ct_pairs else None
        seconds = time.perf_counter() - t0
        if args.keep:
            extra = {} if ct is None else {"ct": ct}
            np.savez(out.with_suffix(".npz"), hrf=scores, tree=tree, seconds=seconds, pairs=args.pairs,
                     pairs_3d=args.pairs_3d, seed=args.seed, ct_pairs=args.ct_pairs, **extra)  # fmt: skip
    lines = write(out, args, scores, tree, seconds)
    if ct is not None:
        lines += ["", *ct_lines(ct_names(), ct, args.ct_pairs)]
        out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
