"""The entry point of the ``geodesia`` command: parse, run, and map errors to exit codes."""

from __future__ import annotations

import sys

from ._errors import UsageError
from ._parser import build_parser

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``geodesia`` command; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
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
