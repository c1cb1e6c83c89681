"""Coercion of the ``paths`` argument shared by the path writers."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..grid.path import Path


def as_paths(paths: Path | Sequence[Path]) -> list[Path]:
    """A non-empty list of :class:`~geodesia.Path`; TypeError/ValueError otherwise."""
    items = [paths] if isinstance(paths, Path) else list(paths) if isinstance(paths, Sequence) else None
    if items is None:
        raise TypeError(f"paths: expected a Path or a sequence of Paths, got {type(paths).__name__}")
    if not items:
        raise ValueError("paths: nothing to write (empty sequence)")
    for k, p in enumerate(items):
        if not isinstance(p, Path):
            raise TypeError(f"paths: item {k} is a {type(p).__name__}, not a Path")
        if len(p) == 0:
            raise ValueError(f"paths: item {k} has no points")
    return items


def xyz(points: np.ndarray) -> np.ndarray:
    """Physical (numpy order: (z,) y, x) points as (x, y, z) columns; z = 0 in 2D."""
    out = np.zeros((len(points), 3))
    rev = points[:, ::-1]
    out[:, : rev.shape[1]] = rev
    return out
