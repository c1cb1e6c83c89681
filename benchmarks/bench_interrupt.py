"""What Ctrl-C in a solve run in the calling thread costs (issue 16): the per-call time of tiny marches.

A march smaller than ``THREAD_MIN_SIZE`` runs in the calling thread; its core call gets a
progress handle whose hook polls Python's signal handlers at most every 100 ms, so a tiny solve
should cost what it cost before the hook. This times, median of many calls:

* ``core``: the bare ``_core.march_isotropic`` call of a 64 x 64 march (its arguments captured
  from one ``geodesia.march``), the binding's own overhead included;
* ``march``: ``geodesia.march`` on the same 64 x 64 grid (what sampling and shapes call);
* ``long``: an iterative 64 x 64 solve of 3,000 sweeps, with the polling hook (``progress=None``)
  and without it (an explicit ``_core.Progress`` handle in the calling thread), for the cost of
  the polls themselves on a solve that makes them.

Run it once per build to compare (``PYTHONPATH=DIR`` picks another copy of the package)::

    python benchmarks/bench_interrupt.py [--repeat 2000]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import geodesia
from geodesia import _core


def _captured_call() -> dict:
    """The keyword arguments of the core call of a 64 x 64 march."""
    seen: dict = {}
    real = _core.march_isotropic

    def spy(**kw: object) -> dict:
        seen.update(kw)
        return real(**kw)

    _core.march_isotropic = spy
    try:
        geodesia.march(np.ones((64, 64)), [[10, 10]])
    finally:
        _core.march_isotropic = real
    return seen


def _median_us(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e6 * statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2000)
    args = ap.parse_args()
    kw = _captured_call()
    kw.pop("progress", None)
    cost = np.ones((64, 64))
    core_us = _median_us(lambda: _core.march_isotropic(**kw), args.repeat)
    march_us = _median_us(lambda: geodesia.march(cost, [[10, 10]]), args.repeat)
    it = dict(kw, iterative=True, tol=0.0, max_sweeps=3000)
    rng = np.random.default_rng(0)
    it["cost"] = np.ascontiguousarray(rng.uniform(1, 2, (64, 64)))
    hooked = _median_us(lambda: _core.march_isotropic(**it), 7)
    plain = _median_us(lambda: _core.march_isotropic(**it, progress=_core.Progress()), 7)
    print(f"64x64 core call      median {core_us:8.1f} us  ({args.repeat} calls)")
    print(f"64x64 geodesia.march median {march_us:8.1f} us  ({args.repeat} calls)")
    print(
        f"iterative 3000 sweeps: no progress (hook polls) {hooked / 1e3:8.2f} ms, "
        f"explicit Progress (no polls) {plain / 1e3:8.2f} ms, median of 7"
    )


if __name__ == "__main__":
    main()
