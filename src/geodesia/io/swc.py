"""SWC files: the 7-column neuron/vessel tree format ``n T x y z R parent``.

Positions and radii are physical units (the grid's spacing and origin applied); ``x`` is
the last numpy axis (columns), ``y`` the one before, ``z`` the first axis of a volume (0 for
2D images). Node ids start at 1, roots have parent -1 and parents come before children.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np

from ..grid.path import Path
from ._atomic import write_text
from ._paths import as_paths, xyz

__all__ = ["read_swc", "write_swc"]

_TYPES = {"undefined": 0, "soma": 1, "axon": 2, "dendrite": 3, "apical": 4}


def write_swc(
    file: str | os.PathLike[str],
    paths: Path | Sequence[Path],
    *,
    structure: int | str = 3,
    radius: float = 1.0,
    tree: bool = True,
    tolerance: float | None = None,
) -> np.ndarray:
    """Write paths to an SWC file (atomically) and return the table written.

    Parameters
    ----------
    file : path-like
        Destination (``.swc``).
    paths : Path or sequence of Path
        Traced paths, e.g. from :func:`geodesia.minimal_path`.
    structure : int or str
        SWC type of every node: 0 undefined, 1 soma, 2 axon, 3 dendrite (default),
        4 apical, or any integer a viewer knows (vessels are often 0 or 3).
    radius : float
        Radius for paths without :attr:`Path.radii` (physical units).
    tree : bool
        Join paths into a tree: a path whose first point lies within ``tolerance`` of a
        node of an earlier path becomes a branch of it (parent: that node). Otherwise, and
        with ``tree=False``, every path is its own root (a forest).
    tolerance : float, optional
        Branching distance in physical units; default the largest grid spacing.

    Returns
    -------
    ndarray, shape (n, 7)
        The rows written: id, type, x, y, z, radius, parent.

    Examples
    --------
    >>> import numpy as np, geodesia, tempfile, os
    >>> cost = np.ones((20, 20))
    >>> main = geodesia.minimal_path(cost, [[2, 2], [2, 17]])
    >>> branch = geodesia.minimal_path(cost, [[2, 10], [15, 10]])
    >>> f = os.path.join(tempfile.mkdtemp(), "trace.swc")
    >>> rows = write_swc(f, [main, branch])
    >>> int((rows[:, 6] == -1).sum())   # one root: the branch hangs on the main path
    1
    """
    items = as_paths(paths)
    if isinstance(structure, str):
        if structure not in _TYPES:
            raise ValueError(f"structure: expected one of {sorted(_TYPES)} or an integer, got {structure!r}")
        structure = _TYPES[structure]
    if isinstance(structure, bool) or not isinstance(structure, int | np.integer):
        raise TypeError(f"structure: expected an int or a name, got {type(structure).__name__}")
    if not (np.isfinite(radius) and radius >= 0):
        raise ValueError(f"radius: expected a finite value >= 0, got {radius!r}")
    tol = max(max(p.grid.spacing) for p in items) if tolerance is None else float(tolerance)
    if not (np.isfinite(tol) and tol >= 0):
        raise ValueError(f"tolerance: expected a finite value >= 0, got {tolerance!r}")
    rows: list[np.ndarray] = []
    done_xyz = np.zeros((0, 3))
    for p in items:
        pts = xyz(p.physical_points)
        r = np.full(len(pts), float(radius)) if p.radii is None else np.asarray(p.radii, dtype=float)
        first = len(done_xyz) + 1
        ids = np.arange(first, first + len(pts))
        parent = ids - 1
        parent[0] = -1
        if tree and len(done_xyz):
            d = np.linalg.norm(done_xyz - pts[0], axis=1)
            k = int(np.argmin(d))
            if d[k] <= tol:
                parent[0] = k + 1
        rows.append(np.column_stack([ids, np.full(len(pts), structure), pts, r, parent]))
        done_xyz = np.vstack([done_xyz, pts])
    table = np.vstack(rows)
    lines = ["# SWC written by geodesia: n T x y z R parent (physical units)"]
    for row in table:
        lines.append(
            f"{int(row[0])} {int(row[1])} {row[2]:.6g} {row[3]:.6g} {row[4]:.6g} {row[5]:.6g} {int(row[6])}"
        )
    write_text(file, "\n".join(lines) + "\n")
    return table


def read_swc(file: str | os.PathLike[str]) -> np.ndarray:
    """Read an SWC file into an (n, 7) float array (id, type, x, y, z, radius, parent).

    Comment lines (``#``) and blank lines are skipped; a malformed line raises ValueError
    naming the file and line number; parents must refer to earlier ids (or be -1).

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "a.swc")
    >>> _ = open(f, "w").write("# tree\\n1 1 0 0 0 2 -1\\n2 3 1 0 0 1 1\\n")
    >>> read_swc(f)[:, 6].tolist()
    [-1.0, 1.0]
    """
    rows = []
    with open(file, encoding="utf-8") as fh:
        for no, line in enumerate(fh, 1):
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            parts = s.split()
            try:
                if len(parts) != 7:
                    raise ValueError(f"expected 7 columns, got {len(parts)}")
                rows.append([float(x) for x in parts])
            except ValueError as exc:
                raise ValueError(f"{file}: line {no}: {exc}") from None
    table = np.array(rows, dtype=float).reshape(-1, 7)
    seen: set[int] = set()
    for no, row in enumerate(table):
        parent = int(row[6])
        if parent != -1 and parent not in seen:
            raise ValueError(f"{file}: node {int(row[0])} has parent {parent}, which does not come before it")
        seen.add(int(row[0]))
    return table
