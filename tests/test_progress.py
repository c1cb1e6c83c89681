"""Progress reports and Ctrl-C on long solves."""

from __future__ import annotations

import _thread
import threading
import time

import numpy as np
import pytest

import geodesia
from geodesia import _core


def test_progress_callable_reaches_one():
    seen: list[float] = []
    front = geodesia.march(np.ones((300, 300)), [[150, 150]], progress=seen.append)
    assert seen and seen[-1] == 1.0
    assert all(0 <= v <= 1 for v in seen)
    assert np.isfinite(front.distance).all()


def test_progress_true_prints_to_stderr(capsys):
    geodesia.march(np.ones((50, 50)), [[25, 25]], progress=True)
    assert "100.0 %" in capsys.readouterr().err


def test_progress_iterative_counts_sweeps():
    seen: list[float] = []
    front = geodesia.march(np.ones((40, 40)), [[20, 20]], method="iterative", progress=seen.append)
    assert seen[-1] == front.sweeps


def test_progress_rejects_other_types():
    with pytest.raises(TypeError, match="progress"):
        geodesia.march(np.ones((5, 5)), [[2, 2]], progress="yes")


def test_cancel_stops_the_core():
    handle = _core.Progress()
    handle.cancel()
    n = 1 << 20  # > 65536 accepted points: the core looks at the flag
    cost = np.ones(n)
    with pytest.raises(_core.Cancelled):
        _core.march_isotropic(
            cost=cost, spacing=np.ones(1), seeds=np.zeros((1, 1)), seed_values=np.zeros(1), mask=None,
            targets=np.empty(0, np.int64), distance=np.empty(n), labels=None, state=np.empty(n, np.uint8), order=2,
            factoring=True, max_distance=np.inf, iterative=False, tol=1e-12, max_sweeps=10, bucket_width=0.0,
            progress=handle,
        )


def test_ctrl_c_interrupts_a_long_march():
    cost = np.ones((1500, 1500))
    timer = threading.Timer(0.05, _thread.interrupt_main)
    t0 = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        for _ in range(50):  # several seconds of work unless interrupted
            geodesia.march(cost, [[750, 750]])
    assert time.perf_counter() - t0 < 2.0
