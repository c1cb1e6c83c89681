"""Long computations as generators that report progress and can be cancelled (no Qt).

napari's ``thread_worker`` runs a generator function in a worker thread, delivers what it
yields to the GUI thread and stops it at the next ``yield`` on ``worker.quit()``. A
geodesia computation (a vesselness filter, a march) is one long call with a ``progress``
callable instead, so :func:`run_with_progress` runs that call in a helper thread and
yields its progress every few milliseconds. A :class:`threading.Event` cancels it: the
progress callable then raises :class:`~napari_geodesia._metrics.Cancelled`, which stops a
march within milliseconds and a vesselness filter at its next scale.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Generator
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures import TimeoutError as FuturesTimeout
from typing import TypeVar

from ._metrics import Cancelled

__all__ = ["Cancelled", "JobCancelled", "run_with_progress", "scaled"]

T = TypeVar("T")
Progress = Callable[[float], None]


class JobCancelled(Exception):
    """The job was cancelled (an ordinary exception, so that workers report it; not a
    RuntimeError, which superqt's workers take for a deleted Qt object and swallow)."""


def scaled(progress: Progress, lo: float, hi: float) -> Progress:
    """A progress callable that maps [0, 1] to [lo, hi] of ``progress``.

    Examples
    --------
    >>> seen = []
    >>> scaled(seen.append, 0.5, 1.0)(0.5)
    >>> seen
    [0.75]
    """
    return lambda f: progress(lo + (hi - lo) * float(f))


def run_with_progress(
    fn: Callable[[Progress], T], cancel: threading.Event, *, poll: float = 0.05
) -> Generator[float, None, T]:
    """Run ``fn(progress)`` in a helper thread and yield its progress until it returns.

    Parameters
    ----------
    fn : callable
        Takes a progress callable (fraction in [0, 1]) and returns the result.
    cancel : threading.Event
        Once set, the progress callable raises :class:`Cancelled` inside ``fn``.
    poll : float
        Seconds between two yields.

    Yields
    ------
    float
        The last fraction reported.

    Returns
    -------
    The result of ``fn`` (the generator's ``StopIteration.value``).

    Raises
    ------
    JobCancelled
        ``fn`` stopped because ``cancel`` was set (its progress callable raised
        :class:`Cancelled`). Callers that must not raise (napari workers) catch
        :class:`Cancelled` inside ``fn`` instead, as the widgets' job bar does.

    Examples
    --------
    >>> gen = run_with_progress(lambda progress: (progress(1.0), 42)[1], threading.Event())
    >>> try:
    ...     while True:
    ...         next(gen)
    ... except StopIteration as stop:
    ...     stop.value
    42
    """
    state = {"fraction": 0.0}

    def progress(fraction: float) -> None:
        if cancel.is_set():
            raise Cancelled
        state["fraction"] = float(fraction)

    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="napari-geodesia") as pool:
        future = pool.submit(fn, progress)
        try:
            while True:
                try:
                    result = future.result(timeout=poll)
                    break
                except FuturesTimeout:
                    yield state["fraction"]
                except Cancelled:
                    raise JobCancelled("cancelled") from None
        finally:
            if not future.done():
                cancel.set()  # closed early (worker.quit()): stop fn at its next report
    return result
