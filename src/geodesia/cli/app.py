"""The entry point of the ``geodesia`` command: parse, run, and map errors to exit codes."""

from __future__ import annotations

import sys
import warnings

from ._errors import UsageError
from ._parser import build_parser, join_negative_points

__all__ = ["run"]


def _warn_in_one_line(command: str) -> object:
    """A ``warnings.showwarning`` that prints ``geodesia COMMAND: warning: MESSAGE``."""

    def show(message: Warning | str, category: type[Warning], filename: str, lineno: int, file: object = None,
             line: str | None = None) -> None:  # fmt: skip
        print(f"geodesia {command}: warning: {message}", file=sys.stderr)

    return show


def run(argv: list[str] | None = None) -> int:
    """Parse ``argv`` and run its command; returns the exit code (:func:`geodesia.cli.main`).

    Examples
    --------
    >>> run(["distance", "no-such-file.png", "--seeds", "1,1", "-o", "distance.tif"])  # one line on stderr
    1
    """
    parser = build_parser()
    args = parser.parse_args(join_negative_points(sys.argv[1:] if argv is None else argv))
    try:
        with warnings.catch_warnings():
            if not args.debug:
                warnings.showwarning = _warn_in_one_line(args.command)
            return int(args.run(args) or 0)
    except UsageError as exc:
        parser.exit(2, f"geodesia {args.command}: error: {exc}\n")
    except KeyboardInterrupt:
        print(f"geodesia {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        if args.debug:
            raise
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        print(f"geodesia {args.command}: error: {msg}", file=sys.stderr)
        return 1
    return 0  # pragma: no cover - parser.exit raises
