"""Running a solve: the options of a march, checked once, and the thread that runs it.

:class:`MarchOptions` holds what every march takes whatever its domain (order, labels,
stopping rules, method, progress), validated when it is made; the grid and mesh backends
receive it and check only what is theirs (seeds, targets, masks). :func:`run_solve` runs a
core call in a worker thread when it is big or reports progress, so that Ctrl-C and a
progress callable that raises stop it within milliseconds; a smaller call runs in the calling
thread (a thread start costs 1-3 ms, too much for the many tiny marches of sampling and
shapes), where the core's own poll (src/cpp/bindings_common.hpp, ``released``) runs Python's
signal handlers every 100 ms and so turns Ctrl-C into KeyboardInterrupt.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures import TimeoutError as FuturesTimeout
from dataclasses import dataclass

import numpy as np

from . import _core

__all__ = ["METHODS", "THREAD_MIN_SIZE", "MarchOptions", "run_solve"]

METHODS = ("fast_marching", "iterative")
THREAD_MIN_SIZE = 1 << 20  # solves this large run in a worker thread (smaller: the core polls Ctrl-C)
Progress = bool | Callable[[float], None] | None


def _digits(value: object) -> str:
    """A huge integer named by its size ("an integer of 401 digits"), not printed whole."""
    return f"an integer of {len(str(abs(value)))} digits" if isinstance(value, int) else repr(value)


def _max_distance(value: object) -> float:
    if isinstance(value, str | bytes | bool) or not np.isscalar(value):
        raise TypeError(f"max_distance: expected a number, got {type(value).__name__}")
    try:
        out = float(value)  # type: ignore[arg-type]
    except OverflowError:
        raise ValueError(f"max_distance: {_digits(value)} does not fit a float64; use math.inf for no limit") from None
    except (TypeError, ValueError):
        raise TypeError(f"max_distance: expected a number, got {type(value).__name__}") from None
    if math.isnan(out) or out < 0:
        raise ValueError(f"max_distance: expected a number >= 0, got {out}")
    return out


def _bucket_width(value: object) -> float | None:
    if value is None:
        return None
    try:
        out = float(value)  # type: ignore[arg-type]
    except OverflowError:
        raise ValueError(f"bucket_width: expected a finite number > 0, got {_digits(value)} (beyond float64)") from None
    except (TypeError, ValueError):
        raise TypeError(f"bucket_width: expected a number, got {type(value).__name__}") from None
    if not (math.isfinite(out) and out > 0):
        raise ValueError(f"bucket_width: expected a finite number > 0, got {out}")
    return out


@dataclass(frozen=True)
class MarchOptions:
    """The options of :func:`geodesia.march` that do not depend on the domain, checked.

    ``order=None`` means the domain's default (2 on grids, 1 on meshes). See
    :func:`geodesia.march` for the meaning of each field.

    Examples
    --------
    >>> MarchOptions(max_distance=3).max_distance
    3.0
    >>> MarchOptions(method="sweeps")
    Traceback (most recent call last):
    ...
    ValueError: method: expected one of ('fast_marching', 'iterative'), got 'sweeps'
    """

    order: int | None = None
    labels: bool = False
    max_distance: float = math.inf
    factoring: bool | None = None
    method: str = "fast_marching"
    tol: float = 1e-12
    max_sweeps: int = 1_000
    bucket_width: float | None = None
    progress: Progress = None

    def __post_init__(self) -> None:
        if self.order is not None and (isinstance(self.order, bool) or self.order not in (1, 2)):
            raise ValueError(f"order: expected 1 or 2, got {self.order!r}")
        if not isinstance(self.labels, bool | np.bool_):
            raise TypeError(f"labels: expected a bool, got {type(self.labels).__name__}")
        if self.factoring is not None and not isinstance(self.factoring, bool | np.bool_):
            raise TypeError(f"factoring: expected a bool or None, got {type(self.factoring).__name__}")
        if self.method not in METHODS:
            raise ValueError(f"method: expected one of {METHODS}, got {self.method!r}")
        if isinstance(self.tol, bool) or not (isinstance(self.tol, int | float | np.floating) and self.tol >= 0):
            raise ValueError(f"tol: expected a number >= 0, got {self.tol!r}")
        try:
            float(self.tol)
        except OverflowError:
            raise ValueError(f"tol: expected a number >= 0 that fits a float64, got {_digits(self.tol)}") from None
        sweeps = self.max_sweeps
        if isinstance(sweeps, bool) or not isinstance(sweeps, int | np.integer) or not 1 <= sweeps < 2**31:
            raise ValueError(f"max_sweeps: expected an integer in [1, 2**31), got {sweeps!r}")
        p = self.progress
        if p is not None and not isinstance(p, bool) and not callable(p):
            raise TypeError(f"progress: expected a bool or a callable, got {type(p).__name__}")
        object.__setattr__(self, "labels", bool(self.labels))
        object.__setattr__(self, "factoring", None if self.factoring is None else bool(self.factoring))
        object.__setattr__(self, "max_distance", _max_distance(self.max_distance))
        object.__setattr__(self, "tol", float(self.tol))
        object.__setattr__(self, "max_sweeps", int(sweeps))
        object.__setattr__(self, "bucket_width", _bucket_width(self.bucket_width))

    @property
    def iterative(self) -> bool:
        """True for the Gauss-Seidel scheme."""
        return self.method == "iterative"


def _print_progress(value: float, method: str) -> None:
    text = f"{100 * value:5.1f} %" if method == "fast_marching" else f"{int(value)} sweeps"
    print(f"\rgeodesia.march: {text}", end="", file=sys.stderr, flush=True)


def run_solve(solve: Callable[..., dict], progress: Progress, method: str, *, big: bool) -> dict:
    """Run ``solve(progress=handle)`` (a core march returning its info dict).

    In a worker thread when ``big`` or when ``progress`` is set: the waiting thread wakes
    ten times a second to report progress and to turn Ctrl-C, or an exception raised by
    the progress callable, into a cancellation that the core honours within a few
    milliseconds; the exception then propagates. Otherwise in the calling thread with
    ``progress=None``: the binding then gives the core a handle that polls for Ctrl-C.
    """
    if not big and not progress:
        return solve(progress=None)
    handle = _core.Progress()
    report = (lambda v: _print_progress(v, method)) if progress is True else (progress or None)
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="geodesia-march") as pool:
        future = pool.submit(solve, progress=handle)
        try:
            while True:
                try:
                    info = future.result(timeout=0.1)
                    break
                except FuturesTimeout:
                    if report:
                        total = handle.total
                        report(handle.done / total if total else float(handle.done))
        except BaseException:  # Ctrl-C, or the progress callable raised: stop the core first
            handle.cancel()
            try:
                future.result()
            except _core.Cancelled:
                pass
            raise
    if report:
        report(1.0 if method == "fast_marching" else float(info["sweeps"]))
        if progress is True:
            print(file=sys.stderr)
    return info
