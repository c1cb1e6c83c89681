"""Validation of a tensor field (finite, symmetric, SPD, bounded anisotropy), as
``RiemannianMetric`` runs it on construction: the closed-form check of ``geodesia.grid.spd``
against the previous check, ``numpy.linalg.eigvalsh`` on every tensor, side by side.

    python benchmarks/bench_spd.py [--runs 7]

Each case is about a million tensors; the two checks alternate run by run, and the table gives
the medians (and the fastest run beside them). Writes ``RESULTS_spd.md`` beside this script.
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from geodesia.grid.spd import check_spd

HERE = Path(__file__).resolve().parent


def eigvalsh_check(name: str, flat: np.ndarray, lead: tuple[int, ...], max_anisotropy: float = np.inf) -> None:
    """The check before geodesia.grid.spd (riemannian.py at 3b612e5), verbatim but for names."""
    where = lambda i: tuple(int(k) for k in np.unravel_index(i, lead))
    bad = ~np.all(np.isfinite(flat), axis=(1, 2))
    if bad.any():
        raise ValueError(f"{name}: non-finite at {where(int(np.flatnonzero(bad)[0]))}")
    scale = np.abs(flat).max(axis=(1, 2))
    asym = np.abs(flat - flat.transpose(0, 2, 1)).max(axis=(1, 2)) > 1e-10 * np.maximum(scale, 1e-300)
    if asym.any():
        raise ValueError(f"{name}: not symmetric at {where(int(np.flatnonzero(asym)[0]))}")
    ev = np.linalg.eigvalsh(0.5 * (flat + flat.transpose(0, 2, 1)))
    notpd = ~(ev[:, 0] > 0)
    if notpd.any():
        raise ValueError(f"{name}: not positive definite at {where(int(np.flatnonzero(notpd)[0]))}")
    kappa = np.sqrt(ev[:, -1] / ev[:, 0])
    if (kappa > max_anisotropy).any():
        raise ValueError(f"{name}: anisotropy over {max_anisotropy:g}")


def rotated(rng: np.random.Generator, n: int, d: int, log10_kappa: float) -> np.ndarray:
    """n SPD tensors with random axes and anisotropy up to 10**log10_kappa."""
    q = np.linalg.qr(rng.normal(size=(n, d, d)))[0]
    lam = np.ones((n, d))
    lam[:, 0] = 10 ** (2 * rng.uniform(0, log10_kappa, n))
    h = q @ (lam[..., None] * np.eye(d)) @ q.transpose(0, 2, 1)
    return np.ascontiguousarray(0.5 * (h + h.transpose(0, 2, 1)))


def cases(rng: np.random.Generator) -> dict[str, tuple[np.ndarray, tuple[int, ...]]]:
    n3, n2 = (101, 101, 101), (1024, 1024)
    a = rng.normal(size=(int(np.prod(n3)), 3, 3))
    return {
        "3D 101^3, A A^T + I/2": (np.ascontiguousarray(a @ a.transpose(0, 2, 1) + 0.5 * np.eye(3)), n3),
        "3D 101^3, anisotropy up to 100": (rotated(rng, int(np.prod(n3)), 3, 2.0), n3),
        "3D 101^3, anisotropy up to 900 (near the bound 1e3)": (rotated(rng, int(np.prod(n3)), 3, np.log10(900)), n3),
        "2D 1024^2, anisotropy up to 100": (rotated(rng, int(np.prod(n2)), 2, 2.0), n2),
    }


def timed(check, flat: np.ndarray, lead: tuple[int, ...]) -> float:
    t0 = time.perf_counter()
    check("tensors", flat, lead, 1e3)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    rows = []
    for label, (flat, lead) in cases(rng).items():
        times: dict[str, list[float]] = {"eigvalsh": [], "closed form": []}
        for _ in range(args.runs):  # interleaved: both see the same load
            times["eigvalsh"].append(timed(eigvalsh_check, flat, lead))
            times["closed form"].append(timed(check_spd, flat, lead))
        med = {k: statistics.median(v) for k, v in times.items()}
        best = {k: min(v) for k, v in times.items()}
        rows.append(
            f"| {label} | {len(flat):,} | {med['eigvalsh']:.3f} ({best['eigvalsh']:.3f}) | "
            f"{med['closed form']:.3f} ({best['closed form']:.3f}) | {med['eigvalsh'] / med['closed form']:.1f} |"
        )
        print(rows[-1], flush=True)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    text = "\n".join(
        [
            "# RiemannianMetric validation: closed forms against eigvalsh",
            "",
            (
                f"`python benchmarks/bench_spd.py --runs {args.runs}`, {dt.date.today()}, numpy {np.__version__}, "
                f"Python {platform.python_version()}, {platform.machine()}, {os.cpu_count()} cores, "
                f"load average {load:.1f} at the end (a shared machine: compare the columns, not runs on other days)."
            ),
            "",
            f"Seconds per check of the whole field (max_anisotropy 1e3): median of {args.runs} runs, the two",
            "checks alternating, the fastest run in brackets. Both give the same verdict (tests/test_spd_check.py",
            "checks the verdicts, counts and messages agree on bad fields too).",
            "",
            "| field | tensors | eigvalsh, s | closed form, s | ratio |",
            "|---|---|---|---|---|",
            *rows,
            "",
        ]
    )
    (HERE / "RESULTS_spd.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
