"""Click-to-trace widget: waypoints in a Points layer, minimal paths in a Shapes layer.

The widget is a thin view over :class:`~napari_geodesia.TracingSession` (one per image
layer). Clicks in the ``waypoints`` Points layer (its *add* mode) become session edits:
adding a point appends a waypoint to the current trace, deleting or dragging points
removes or moves waypoints. The missing legs are traced in a worker thread and the
``traces`` Shapes layer is redrawn when they arrive, with the image's scale and translate.
In 3D (``ndisplay == 3``) a click is a ray: the waypoint goes to the brightest voxel of the
traced layer along it. Undo/redo (buttons, Ctrl+Z / Ctrl+Shift+Z on the waypoints layer)
replay the session's history; napari itself has no undo outside Labels.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from magicgui.widgets import CheckBox, ComboBox, Container, FileEdit, FloatSpinBox, PushButton
from napari.layers import Image, Points, Shapes
from napari.layers.base._base_constants import ActionType
from napari.utils.colormaps.standardize_color import transform_color

import geodesia as geo

from ._common import JobBar, MetricFields, image_choices, keep_choices_fresh, layer_geometry
from ._metrics import MetricCache, as_scalar_image
from ._picking import brightest_on_ray
from ._session import TracingSession

__all__ = ["TracingWidget"]

_CURRENT, _OTHER = "#ffd700", "#00e5ff"  # trace colours: the current one and the others
#: Legs whose crop boxes hold at most this many grid points in all (a 2D leg of ~150
#: pixels; a few milliseconds) are traced in the GUI thread, larger ones in a worker.
SYNC_VOXELS = 1 << 18


@dataclass(eq=False)
class _Binding:
    """One image layer being traced: its session and its two output layers."""

    image: Image
    session: TracingSession
    points: Points
    shapes: Shapes
    source: Image | None = None
    rendered: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    rendered_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    shown: dict[int, geo.Path] = field(default_factory=dict)
    failed: set = field(default_factory=set)
    bright: bool = True


class TracingWidget(Container):
    """Trace vessels and fibres by clicking waypoints (napari dock widget).

    Parameters
    ----------
    napari_viewer : napari.Viewer
        The viewer (napari passes it when the widget is opened from the Plugins menu).

    Notes
    -----
    Workflow: choose the image (and optionally another layer to trace on, e.g. a
    vesselness map), the metric and its scales, press *Start tracing*, then click along a
    vessel. *New trace* starts another centreline; *Save SWC* writes them all in physical
    units. ``last_latency`` holds the seconds from the last click to the path drawn.
    """

    def __init__(self, napari_viewer: Any) -> None:
        viewer = napari_viewer
        self.viewer = viewer
        self._image = ComboBox(label="image", choices=image_choices(viewer), tooltip="the layer to trace (its scale is the spacing)")
        self._source = ComboBox(
            label="trace on", choices=self._source_choices, tooltip="a layer to compute the metric on (e.g. a filtered image)"
        )
        self.fields = MetricFields("vesselness")
        self._snap = FloatSpinBox(label="snap radius", value=2.0, min=0.0, max=50.0, step=0.5, tooltip="grid cells; 0: off")
        self._ray = CheckBox(text="3D clicks: brightest voxel on the ray", value=True)
        self._start = PushButton(text="Start tracing / apply settings")
        self._new = PushButton(text="New trace")
        self._undo = PushButton(text="Undo")
        self._redo = PushButton(text="Redo")
        self._delete = PushButton(text="Delete trace")
        self._file = FileEdit(label="SWC file", mode="w", filter="*.swc", value="traces.swc")
        self._save = PushButton(text="Save SWC")
        self.jobs = JobBar()
        edit = Container(widgets=[self._new, self._undo, self._redo, self._delete], layout="horizontal", labels=False)
        edit.margins = (0, 0, 0, 0)
        super().__init__(
            widgets=[self._image, self._source, self.fields, self._snap, self._ray, self._start, edit, self._file, self._save, self.jobs]
        )
        self._metrics = MetricCache(maxsize=2)
        self._bindings: dict[int, _Binding] = {}
        self._syncing = False
        self._dirty: set[int] = set()
        self._watched: set[int] = set()
        self._clicked_at: float | None = None
        self.last_latency: float | None = None
        self._start.changed.connect(self.start)
        self._new.changed.connect(self.new_trace)
        self._undo.changed.connect(self.undo)
        self._redo.changed.connect(self.redo)
        self._delete.changed.connect(self.delete_trace)
        self._save.changed.connect(lambda: self.save_swc(self._file.value))
        self._snap.changed.connect(self._on_snap)
        keep_choices_fresh(viewer, self)
        viewer.layers.events.removed.connect(self._on_layer_removed)

    # ---- public API (buttons, tests, scripts) -------------------------------------------

    @property
    def busy(self) -> bool:
        """Whether a metric or legs are being computed."""
        return self.jobs.busy

    @property
    def binding(self) -> _Binding | None:
        """The binding of the selected image layer, if tracing started on it."""
        layer = self._image.value
        return None if layer is None else self._bindings.get(id(layer))

    @property
    def session(self) -> TracingSession | None:
        """The tracing session of the selected image layer."""
        b = self.binding
        return None if b is None else b.session

    def start(self) -> None:
        """Create the waypoints and traces layers (once) and (re)compute the metric."""
        image: Image | None = self._image.value
        if image is None:
            self.jobs.say("add an image or volume first")
            return
        if self.jobs.busy:
            self.jobs.say("busy: wait for the running job or cancel it")
            return
        source: Image = self._source.value or image
        try:
            spec = self.fields.spec()
            spacing, origin = layer_geometry(image)
            if source is not image and (source.data.shape[: source.ndim] != image.data.shape[: image.ndim] or layer_geometry(source) != (spacing, origin)):
                raise ValueError(f"trace on: {source.name!r} must have the shape, scale and translate of {image.name!r}")
        except (ValueError, TypeError) as exc:
            self.jobs.say(str(exc))
            return
        b = self._bindings.get(id(image)) or self._bind(image)
        b.source, b.bright = source, spec.bright
        self._watch(source)
        key = MetricCache.key(id(source), spec, spacing, origin)
        cached = self._metrics.get(key)
        self.viewer.layers.selection.active = b.points
        b.points.mode = "add"
        if cached is not None:
            self._set_metric(b, cached, key)
            return
        data = as_scalar_image(source.data, rgb=source.rgb)

        def compute(progress: Callable[[float], None]) -> geo.IsotropicMetric:
            return self._metrics.get_or_compute(id(source), spec, data, spacing, origin, progress)

        self.jobs.run(
            compute, done=lambda m: self._set_metric(b, m, key), always=lambda: self._after_job(b), what=f"{spec.name} on {source.name!r}"
        )

    def new_trace(self) -> None:
        """Start a new trace: the next clicks go to it."""
        b = self.binding
        if b is not None:
            b.session.new_trace()
            self._refresh(b)

    def undo(self) -> None:
        """Undo the last waypoint edit of the selected image."""
        b = self.binding
        if b is not None and b.session.undo():
            self._refresh(b)

    def redo(self) -> None:
        """Redo the last undone edit."""
        b = self.binding
        if b is not None and b.session.redo():
            self._refresh(b)

    def delete_trace(self) -> None:
        """Delete the current trace."""
        b = self.binding
        if b is not None and b.session.current is not None:
            b.session.delete_trace()
            self._refresh(b)

    def paths(self) -> list[geo.Path]:
        """The traced paths of the selected image (complete traces only)."""
        b = self.binding
        return [] if b is None else list(b.session.paths(compute=False).values())

    def save_swc(self, file: Any) -> None:
        """Write every trace of the selected image to an SWC file (physical units)."""
        paths = self.paths()
        if not paths:
            self.jobs.say("nothing to save: trace a path first")
            return
        geo.io.write_swc(file, paths)
        self.jobs.say(f"saved {len(paths)} trace(s) to {file}")

    # ---- layers ------------------------------------------------------------------------

    def _source_choices(self, _: Any = None) -> list[tuple[str, Any]]:
        return [("(the image itself)", None), *image_choices(self.viewer)()]

    def _bind(self, image: Image) -> _Binding:
        nd = image.ndim
        scale, translate = layer_geometry(image)
        common = {"scale": scale, "translate": translate}
        points = self.viewer.add_points(
            np.zeros((0, nd)), ndim=nd, name=f"waypoints: {image.name}", size=6, face_color=_CURRENT, **common
        )
        b = _Binding(image, TracingSession(ndim=nd, snap=float(self._snap.value)), points, self._add_shapes(image))
        b.rendered = np.zeros((0, nd))
        self._bindings[id(image)] = b
        points.events.data.connect(lambda event: self._on_points_data(b, event))
        points.bind_key("Control-z", lambda _layer: self._undo_on(b), overwrite=True)
        points.bind_key("Control-Shift-z", lambda _layer: self._redo_on(b), overwrite=True)
        return b

    def _add_shapes(self, image: Image) -> Shapes:
        """The traces layer of an image (again, if the user deleted it)."""
        nd = image.ndim
        scale, translate = layer_geometry(image)
        shapes = self.viewer.add_shapes(
            ndim=nd, name=f"traces: {image.name}", edge_color=_OTHER, edge_width=1.5, scale=scale, translate=translate
        )
        shapes.metadata["geodesia"] = {"shape": list(image.data.shape[:nd]), "trace_ids": [], "radii": []}
        return shapes

    def _watch(self, layer: Image) -> None:
        """Forget a layer's cached metrics when its data change."""
        if id(layer) not in self._watched:
            self._watched.add(id(layer))
            layer.events.data.connect(lambda _event: self._metrics.invalidate(id(layer)))

    def _undo_on(self, b: _Binding) -> None:
        if b.session.undo():
            self._refresh(b)

    def _redo_on(self, b: _Binding) -> None:
        if b.session.redo():
            self._refresh(b)

    def _on_layer_removed(self, event: Any) -> None:
        layer = event.value
        for k, b in list(self._bindings.items()):
            if layer is b.image or layer is b.points:
                del self._bindings[k]
        if isinstance(layer, Image):
            self._metrics.invalidate(id(layer))

    def _on_snap(self, value: float) -> None:
        for b in self._bindings.values():
            b.session.snap = float(value)

    def _set_metric(self, b: _Binding, metric: geo.IsotropicMetric, key: Any) -> None:
        b.session.set_metric(metric, key)
        b.failed.clear()
        self.jobs.say("click along a vessel to add waypoints")
        self._schedule(b)

    # ---- clicks ------------------------------------------------------------------------

    def _on_points_data(self, b: _Binding, event: Any) -> None:
        """Turn a Points-layer edit (add, delete, drag) into session edits."""
        action = getattr(event, "action", None)
        if self._syncing or action not in (ActionType.ADDED, ActionType.REMOVED, ActionType.CHANGED):
            return
        new = np.asarray(b.points.data, dtype=float)
        old, ids = b.rendered, b.rendered_ids
        s = b.session
        try:
            if action == ActionType.ADDED:
                self._clicked_at = time.perf_counter()
                for p in new[len(old) :]:
                    s.add_waypoint(self._pick(b, p))
            elif action == ActionType.REMOVED:
                rows = sorted({int(i) % max(len(old), 1) for i in event.data_indices}, reverse=True)
                for i in rows:  # the last first, so that the positions stay valid
                    s.remove_waypoint(self._position(ids, i), trace=int(ids[i]))
            elif len(new) == len(old):
                self._clicked_at = time.perf_counter()
                for i in np.flatnonzero(np.any(np.abs(new - old) > 1e-9, axis=1)):
                    s.move_waypoint(self._position(ids, i), new[i], trace=int(ids[i]))
        except (ValueError, IndexError) as exc:
            self._clicked_at = None
            self.jobs.say(str(exc))
        self._refresh(b)

    @staticmethod
    def _position(ids: np.ndarray, row: int) -> int:
        """Index within its trace of the waypoint shown at ``row``."""
        return int(np.count_nonzero(ids[:row] == ids[row]))

    def _pick(self, b: _Binding, p: np.ndarray) -> np.ndarray:
        """In 3D view, the brightest voxel along the viewing ray through ``p``."""
        if self.viewer.dims.ndisplay != 3 or b.session.ndim != 3 or not self._ray.value:
            return p
        scene = getattr(self.viewer, "scene", None)
        camera = getattr(scene, "camera", None) or self.viewer.camera
        world = np.zeros(self.viewer.dims.ndim)
        world[list(self.viewer.dims.displayed)] = camera.view_direction
        direction = world[-3:] / np.asarray(b.points.scale[-3:])
        source = b.source or b.image
        hit = brightest_on_ray(np.asarray(source.data), p, direction, bright=b.bright)
        return p if hit is None else hit

    # ---- drawing -----------------------------------------------------------------------

    def _refresh(self, b: _Binding) -> None:
        self._sync_points(b)
        self._schedule(b)

    def _sync_points(self, b: _Binding) -> None:
        """Show the session's waypoints; touch the layer only where it differs (every
        change costs napari a redraw)."""
        pts, ids = b.session.all_waypoints()
        colors = transform_color([_CURRENT if t == b.session.current else _OTHER for t in ids]) if len(ids) else np.zeros((0, 4))
        layer = b.points
        self._syncing = True
        try:
            if len(layer.data) != len(pts) or not np.array_equal(np.asarray(layer.data), pts):
                layer.selected_data = set()
                layer.data = pts
            if len(pts) and (layer.face_color.shape != colors.shape or not np.allclose(layer.face_color, colors)):
                layer.face_color = colors
        finally:
            self._syncing = False
        b.rendered, b.rendered_ids = pts.copy(), ids.copy()

    def _schedule(self, b: _Binding) -> None:
        """Trace the missing legs in a worker (progress bar, Cancel); draw what is ready."""
        s = b.session
        if s.metric is None:
            return
        legs = self._pending(b)
        if not legs:
            self._draw(b)
            return
        if self.jobs.busy:
            self._dirty.add(id(b.image))  # traced when the running job ends
            return
        if sum(s.leg_box_size(p, q) for p, q in legs) <= SYNC_VOXELS:
            # a few milliseconds: trace now, so the path shows in the same frame as the
            # click (a worker would cost an extra frame, and frames are the slow part)
            errors = []
            for p, q in legs:
                try:
                    s.compute_leg(p, q)
                except ValueError as exc:
                    errors.append((s.leg_key(p, q), str(exc)))
            self._legs_done(b, errors)
            return

        def trace(progress: Callable[[float], None]) -> list[tuple[Any, str]]:
            errors = []
            for i, (p, q) in enumerate(legs):
                progress(i / len(legs))  # raises once Cancel is pressed
                try:
                    # ... and during the leg's march too, which then stops within milliseconds
                    s.compute_leg(p, q, progress=lambda f, i=i: progress((i + f) / len(legs)))
                except ValueError as exc:  # unreachable or in a wall: say so, do not retry
                    errors.append((s.leg_key(p, q), str(exc)))
            return errors

        self.jobs.run(
            trace,
            done=lambda errors: self._legs_done(b, errors),
            always=lambda: self._after_job(b),
            what=f"tracing {len(legs)} leg(s)",
            quiet=True,
        )

    def _legs_done(self, b: _Binding, errors: list[tuple[Any, str]]) -> None:
        for key, _ in errors:
            b.failed.add(key)
        self._draw(b)
        if errors:
            self.jobs.say(errors[-1][1])

    def _after_job(self, b: _Binding) -> None:
        """After any job: trace what was clicked meanwhile."""
        again = {id(b.image)} | self._dirty
        self._dirty.clear()
        for x in list(self._bindings.values()):
            if id(x.image) in again and self._pending(x):
                self._schedule(x)

    def _pending(self, b: _Binding) -> list:
        s = b.session
        return [] if s.metric is None else [(p, q) for p, q in s.pending_legs() if s.leg_key(p, q) not in b.failed]

    def _draw(self, b: _Binding) -> None:
        """Redraw the traces layer from the session (keeping a trace's old path while
        its new legs are being traced)."""
        s = b.session
        shown: dict[int, geo.Path] = {}
        for t in s.traces:
            p = s.path(t, compute=False)
            if p is None and len(s.waypoints(t)) >= 2:
                p = b.shown.get(t)
            if p is not None:
                shown[t] = p
        b.shown = shown
        keep = {t: _display_vertices(p) for t, p in shown.items()}
        if b.shapes not in self.viewer.layers:
            b.shapes = self._add_shapes(b.image)
        meta = b.shapes.metadata.setdefault("geodesia", {})
        meta["trace_ids"] = list(shown)
        meta["radii"] = [None if p.radii is None else p.radii[keep[t]].tolist() for t, p in shown.items()]
        colors = [_CURRENT if t == s.current else _OTHER for t in shown]
        self._syncing = True
        try:
            b.shapes.selected_data = set()
            b.shapes.data = []
            if shown:
                b.shapes.add_paths([p.points[keep[t]] for t, p in shown.items()], edge_color=colors, edge_width=1.5)
        finally:
            self._syncing = False
        if self._clicked_at is not None and not self._pending(b):
            self.last_latency = time.perf_counter() - self._clicked_at
            self._clicked_at = None
            n = sum(len(s.waypoints(t)) for t in s.traces)
            self.jobs.say(f"{len(shown)} trace(s), {n} waypoint(s); last path in {1000 * self.last_latency:.0f} ms")


def _display_vertices(path: geo.Path, every: int = 4) -> np.ndarray:
    """Indices of the vertices drawn: every ``every``-th (paths come in quarter-cell
    steps, so about one per cell), the waypoints and the end. Fewer vertices make napari's
    Shapes triangulation and drawing several times cheaper."""
    n = len(path.points)
    return np.unique(np.concatenate([np.arange(0, n, every), path.waypoints, [n - 1]]).astype(np.int64))

