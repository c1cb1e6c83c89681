"""How traces are drawn: sizes from the image's physical size, and the vertices kept (no Qt).

napari sizes a Points marker and a Shapes edge in the data units of the layer (a marker's
size is multiplied by the last axis' ``scale``), so a fixed size in pixels is invisible on a
3,500-pixel photograph and covers a vessel in a 64-voxel volume. Here both are a fraction
of the image's diagonal in world (physical) units, converted to the layer's data units.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

import geodesia as geo

__all__ = ["CURRENT", "LINE_FRACTION", "MARKER_FRACTION", "OTHER", "display_sizes", "display_vertices"]

#: Trace colours: the current trace and the others (the tracing widget, the SWC reader).
CURRENT, OTHER = "#ffd700", "#00e5ff"
#: Waypoint marker diameter, as a fraction of the image diagonal (world units).
MARKER_FRACTION = 0.012
#: Trace line width, as a fraction of the image diagonal (world units).
LINE_FRACTION = 0.004


def display_sizes(shape: Sequence[float], scale: Sequence[float]) -> tuple[float, float]:
    """Marker size and line width for a layer of ``shape`` grid points and ``scale``.

    Parameters
    ----------
    shape : sequence of float
        Extent of the image in grid points (index units), one per axis.
    scale : sequence of float
        The layer's ``scale`` (physical size of a grid step), one per axis.

    Returns
    -------
    marker, line : float
        :data:`MARKER_FRACTION` and :data:`LINE_FRACTION` of the diagonal ``|shape * scale|``,
        in data units of the last axis (what napari's ``size`` and ``edge_width`` take).

    Raises
    ------
    ValueError
        Shapes and scales of different lengths, or a scale or extent that is not positive.

    Examples
    --------
    >>> marker, line = display_sizes((300, 400), (1.0, 1.0))
    >>> round(marker, 6), round(line, 6)
    (6.0, 2.0)
    >>> display_sizes((300, 400), (0.5, 0.5)) == (marker, line)  # the same on screen
    True
    """
    n = np.asarray(shape, dtype=float).reshape(-1)
    s = np.abs(np.asarray(scale, dtype=float).reshape(-1))
    if n.shape != s.shape or n.size == 0:
        raise ValueError(f"shape, scale: expected one value per axis each, got {n.tolist()} and {s.tolist()}")
    if not (np.all(np.isfinite(s)) and np.all(s > 0) and np.all(np.isfinite(n)) and np.all(n > 0)):
        raise ValueError(f"shape, scale: expected positive finite values, got {n.tolist()} and {s.tolist()}")
    diagonal = float(np.linalg.norm(n * s)) / float(s[-1])
    return MARKER_FRACTION * diagonal, LINE_FRACTION * diagonal


def display_vertices(path: geo.Path, every: int = 4) -> np.ndarray:
    """Indices of the vertices of ``path`` drawn (and written to SWC).

    Every ``every``-th vertex (paths come in quarter-cell steps, so about one per grid
    cell), every waypoint and the end. Fewer vertices make napari's Shapes triangulation and
    drawing several times cheaper, and one node per cell is the usual SWC resolution.

    Examples
    --------
    >>> p = geo.Path(np.c_[np.zeros(10), np.arange(10.0)], geo.Grid((1, 10)), 9.0, None, np.array([0, 5, 9]))
    >>> display_vertices(p).tolist()
    [0, 4, 5, 8, 9]
    """
    n = len(path.points)
    return np.unique(np.concatenate([np.arange(0, n, every), path.waypoints, [n - 1]]).astype(np.int64))
