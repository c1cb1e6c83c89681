"""The ``geodesia`` command line: metrics, distance maps, traces and segmentations of
images and volumes on disk, one file or many (dask.distributed), and the demo.

    geodesia demo [-o DIR]
    geodesia metric IN -o OUT --kind vesselness|intensity|gradient|background|structure-tensor
    geodesia distance IN --seeds z,y,x ... -o OUT [--labels LABELS]
    geodesia trace IN --points z,y,x z,y,x ... -o trace.swc
    geodesia segment IN --seeds seeds.csv -o labels.nii.gz
    geodesia batch 'scans/*.nii.gz' --task trace --points-from seeds/ -o out/

Exit codes: 0 success, 1 processing error (the message names the file and the cause),
2 usage error. ``--debug`` shows tracebacks.
"""

from __future__ import annotations

import sys

from ._parser import UsageError, build_parser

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
