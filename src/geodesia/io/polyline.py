"""Paths as CSV tables and as VTK PolyData (``.vtp``, through pyvista)."""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Sequence

import numpy as np

from ..grid.path import Path
from ._atomic import atomic_path, write_text
from ._paths import as_paths, xyz

__all__ = ["write_csv", "write_vtp"]


def write_csv(file: str | os.PathLike[str], paths: Path | Sequence[Path]) -> None:
    """Write paths to a CSV table (atomically), one row per vertex.

    Columns: ``path`` (0-based path number), ``vertex``, index coordinates ``i0, i1[, i2]``
    (numpy axis order), physical ``x, y, z`` (x the last axis; z 0 for 2D), ``radius``
    (empty when unknown) and ``waypoint`` (1 at the points the path was asked through).

    Examples
    --------
    >>> import numpy as np, geodesia, tempfile, os
    >>> p = geodesia.minimal_path(np.ones((5, 9)), [[2, 1], [2, 7]])
    >>> f = os.path.join(tempfile.mkdtemp(), "trace.csv")
    >>> write_csv(f, p)
    >>> open(f).readline().strip()
    'path,vertex,i0,i1,x,y,z,radius,waypoint'
    """
    items = as_paths(paths)
    ndim = items[0].points.shape[1]
    if any(p.points.shape[1] != ndim for p in items):
        raise ValueError("paths: all paths must have the same number of dimensions")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["path", "vertex", *[f"i{k}" for k in range(ndim)], "x", "y", "z", "radius", "waypoint"])
    for n, p in enumerate(items):
        pts = xyz(p.physical_points)
        way = np.zeros(len(p), dtype=int)
        way[p.waypoints] = 1
        for v in range(len(p)):
            r = "" if p.radii is None else f"{p.radii[v]:.9g}"
            w.writerow([n, v, *[f"{c:.9g}" for c in p.points[v]], *[f"{c:.9g}" for c in pts[v]], r, way[v]])
    write_text(file, buf.getvalue())


def write_vtp(file: str | os.PathLike[str], paths: Path | Sequence[Path]) -> None:
    """Write paths as VTK PolyData lines (``.vtp``, atomically) with pyvista.

    Points are physical (x, y, z); point data ``radius`` (when known) and ``path``.
    Needs the optional dependency pyvista (``pip install pyvista``).

    Examples
    --------
    >>> import numpy as np, geodesia, tempfile, os
    >>> p = geodesia.minimal_path(np.ones((5, 9)), [[2, 1], [2, 7]])
    >>> write_vtp(os.path.join(tempfile.mkdtemp(), "trace.vtp"), p)  # doctest: +SKIP
    """
    try:
        import pyvista as pv
    except ImportError:
        raise ImportError("write_vtp needs pyvista: pip install pyvista") from None
    items = as_paths(paths)
    pts = np.vstack([xyz(p.physical_points) for p in items])
    cells, start = [], 0
    for p in items:
        cells.append(np.concatenate([[len(p)], np.arange(start, start + len(p))]))
        start += len(p)
    poly = pv.PolyData(pts, lines=np.concatenate(cells))
    poly.point_data["path"] = np.concatenate([np.full(len(p), n) for n, p in enumerate(items)])
    if all(p.radii is not None for p in items):
        poly.point_data["radius"] = np.concatenate([p.radii for p in items])
    with atomic_path(file, ".vtp") as tmp:
        poly.save(str(tmp))
