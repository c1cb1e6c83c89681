"""The tracing widget's layers: one image's binding, its waypoints and traces layers, its keys.

Sizes are fractions of the image diagonal (:func:`~napari_geodesia._display.display_sizes`),
so that markers and lines look the same on a 3,500-pixel photograph and a 64-voxel volume.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from napari.layers import Image, Points, Shapes

import geodesia as geo

from ._common import full_resolution, layer_geometry
from ._display import CURRENT, OTHER, display_sizes
from ._session import TracingSession

__all__ = ["SHORTCUTS", "Binding", "add_traces_layer", "add_waypoints_layer", "bind_keys", "remove_last", "shortcuts_tip"]

#: Keys bound on each waypoints layer (napari's key names), and what they do.
SHORTCUTS: dict[str, str] = {
    "n": "new trace",
    "Enter": "finish the trace (the next click starts a new one)",
    "Backspace": "delete the last waypoint of the current trace (the selected points, if any)",
    "Shift-s": "snapping on / off",
    "Control-z": "undo",
    "Control-Shift-z": "redo",
}


def shortcuts_tip() -> str:
    """:data:`SHORTCUTS` as one line of text (the widget's tooltip).

    Examples
    --------
    >>> shortcuts_tip().split("; ")[-1]
    'Ctrl+Shift+Z: redo'
    """

    def shown(key: str) -> str:
        return "+".join(p.upper() if len(p) == 1 else {"Control": "Ctrl"}.get(p, p) for p in key.split("-"))

    return "Keys on the waypoints layer: " + "; ".join(f"{shown(k)}: {v}" for k, v in SHORTCUTS.items())


@dataclass(eq=False)
class Binding:
    """One image layer being traced: its session, its two output layers and their sizes."""

    image: Image
    session: TracingSession
    marker: float  # waypoint size and trace width, data units (display_sizes)
    line: float
    points: Points | None = None
    shapes: Shapes | None = None
    source: Image | None = None
    rendered: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    rendered_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    shown: dict[int, geo.Path] = field(default_factory=dict)
    failed: set = field(default_factory=set)  # legs not retried until Start: failed or cancelled
    bright: bool = True
    gone: str = ""  # why the binding was dropped (its image was removed)

    @classmethod
    def of(cls, image: Image, snap: float) -> Binding:
        """A binding of ``image`` (no layers yet), sizes from its physical extent."""
        nd = image.ndim
        marker, line = display_sizes(full_resolution(image).shape[:nd], layer_geometry(image)[0])
        return cls(image, TracingSession(ndim=nd, snap=snap), marker, line, rendered=np.zeros((0, nd)))


def add_waypoints_layer(viewer: Any, b: Binding) -> Points:
    """A new, empty waypoints layer for ``b`` (its image's scale and translate)."""
    image, nd = b.image, b.image.ndim
    scale, translate = layer_geometry(image)
    return viewer.add_points(
        np.zeros((0, nd)), ndim=nd, name=f"waypoints: {image.name}", size=b.marker, face_color=CURRENT, scale=scale, translate=translate
    )


def add_traces_layer(viewer: Any, b: Binding) -> Shapes:
    """A new, empty traces layer for ``b``; its metadata says the image's grid shape."""
    image, nd = b.image, b.image.ndim
    scale, translate = layer_geometry(image)
    shapes = viewer.add_shapes(ndim=nd, name=f"traces: {image.name}", edge_color=OTHER, edge_width=b.line, scale=scale, translate=translate)
    shapes.metadata["geodesia"] = {"shape": list(full_resolution(image).shape[:nd]), "trace_ids": [], "radii": []}
    return shapes


def remove_last(s: TracingSession) -> bool:
    """Remove the last waypoint of the current trace (ValueError when there is none)."""
    if s.current is None or not len(s.waypoints()):
        raise ValueError("no waypoint to delete: the current trace is finished or empty")
    s.remove_waypoint(-1)
    return True


def bind_keys(points: Points, edit: Callable[[Callable[[TracingSession], Any]], None], toggle_snap: Callable[[], None]) -> None:
    """Bind :data:`SHORTCUTS` on a waypoints layer.

    Parameters
    ----------
    points : napari.layers.Points
        The waypoints layer (its keys work while it is the active layer).
    edit : callable
        ``edit(f)`` applies the session edit ``f(session)`` and redraws (the widget's).
    toggle_snap : callable
        Turns snapping off or back on.

    Notes
    -----
    Backspace deletes the selected points when there are some (napari's own binding),
    else the last waypoint of the current trace.
    """

    def backspace(s: TracingSession) -> Any:
        if len(points.selected_data):
            points.remove_selected()  # the layer's data event edits the session
            return False
        return remove_last(s)

    edits: dict[str, Callable[[TracingSession], Any]] = {
        "n": TracingSession.new_trace,
        "Enter": TracingSession.finish,
        "Backspace": backspace,
        "Control-z": TracingSession.undo,
        "Control-Shift-z": TracingSession.redo,
    }
    for key, f in edits.items():
        points.bind_key(key, lambda _layer, f=f: edit(f), overwrite=True)
    points.bind_key("Shift-s", lambda _layer: toggle_snap(), overwrite=True)
