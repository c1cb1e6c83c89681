"""The command line's own error: bad usage, which exits with code 2."""

from __future__ import annotations

__all__ = ["UsageError"]


class UsageError(ValueError):
    """Bad command-line usage (exit code 2)."""
