"""Option value types for argparse: a bad value is a usage error (exit code 2) that names
the option, before any file is read.

Each function takes the text given on the command line and returns the value, or raises
``argparse.ArgumentTypeError`` (argparse then prints ``argument --snap: ...``). Checks
that need the data (a scale wider than the image) are made by the tasks, which report
them as usage errors too (:func:`option_errors`).
"""

from __future__ import annotations

import argparse
import contextlib
import math
from collections.abc import Callable, Iterator

from ._errors import UsageError

__all__ = ["at_least", "nonnegative", "option_errors", "positive", "radius", "roi_margin", "scales"]


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def positive(text: str) -> float:
    """A finite number > 0.

    Examples
    --------
    >>> positive("2.5")
    2.5
    >>> positive("0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected a finite number > 0, got '0'
    """
    v = _number(text)
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return v


def nonnegative(text: str) -> float:
    """A number >= 0, ``inf`` included (a distance that does not stop the front).

    Examples
    --------
    >>> nonnegative("inf"), nonnegative("0")
    (inf, 0.0)
    """
    v = _number(text)
    if not v >= 0:  # NaN too
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}")
    return v


def radius(text: str) -> float:
    """A finite number >= 0 (a radius in voxels; 0 disables)."""
    v = _number(text)
    if not (math.isfinite(v) and v >= 0):
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {text!r}")
    return v


def roi_margin(text: str) -> str | float:
    """``auto``, ``none`` or a finite margin >= 0 in voxels.

    Examples
    --------
    >>> roi_margin("auto"), roi_margin("none"), roi_margin("8")
    ('auto', 'none', 8.0)
    """
    if text.strip().lower() in ("auto", "none"):
        return text.strip().lower()
    try:
        return radius(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"expected 'auto', 'none' or a margin >= 0 in voxels, got {text!r}") from None


def scales(text: str) -> str:
    """Comma-separated finite scales > 0 (kept as the text, which the metric options read).

    Examples
    --------
    >>> scales("1,2.5")
    '1,2.5'
    """
    parts = [p for p in text.replace(" ", "").split(",") if p]
    if not parts:
        raise argparse.ArgumentTypeError("expected comma-separated scales > 0, got nothing")
    for p in parts:
        try:
            positive(p)
        except argparse.ArgumentTypeError:
            raise argparse.ArgumentTypeError(f"expected comma-separated finite scales > 0, got {text!r}") from None
    return text


def at_least(low: int) -> Callable[[str], int]:
    """An integer >= ``low``.

    Examples
    --------
    >>> at_least(1)("3")
    3
    """

    def check(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer >= {low}, got {text!r}") from None
        if v < low:
            raise argparse.ArgumentTypeError(f"expected an integer >= {low}, got {text!r}")
        return v

    check.__name__ = f"integer >= {low}"
    return check


@contextlib.contextmanager
def option_errors(flags: dict[str, str]) -> Iterator[None]:
    """Report a library error about an argument an option set (``"sigma: ..."``, the
    argument's name first) as a usage error naming the option (``"--sigmas: ..."``).

    ``flags`` maps the library's argument names to the options that set them.

    Examples
    --------
    >>> with option_errors({"p": "--power"}):
    ...     raise ValueError("p: must be > 0, got -1")
    Traceback (most recent call last):
    ...
    geodesia.cli._errors.UsageError: --power: must be > 0, got -1
    """
    try:
        yield
    except UsageError:
        raise
    except (ValueError, TypeError) as exc:
        name, sep, rest = str(exc).partition(": ")
        if sep and name in flags:
            raise UsageError(f"{flags[name]}: {rest}") from None
        raise
