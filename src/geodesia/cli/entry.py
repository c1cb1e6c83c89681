"""The console script's entry point (``geodesia = "geodesia.cli.entry:main"``).

The command line's imports take about 0.4 s (numpy, scipy, the readers); a Ctrl-C meanwhile
is an interruption (exit 130 with one line), not a traceback: this module catches it around
those imports and :func:`main` reports it.
"""

from __future__ import annotations

import sys

try:
    from .app import run
except KeyboardInterrupt:  # only here, the console script's own module
    run = None  # type: ignore[assignment]

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``geodesia`` command; returns the exit code.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program's name (``sys.argv[1:]`` when None).

    Returns
    -------
    int
        0 on success, 1 for a processing error, 2 for a usage error.

    Examples
    --------
    >>> from geodesia.cli import main
    >>> main(["distance", "no-such-file.png", "--seeds", "1,1", "-o", "distance.tif"])  # one line on stderr
    1
    """
    if run is None:
        print("geodesia: interrupted", file=sys.stderr)
        return 130
    return run(argv)
