"""Click-to-trace widget: waypoints in a Points layer, minimal paths in a Shapes layer.

The widget is a thin view over :class:`~napari_geodesia.TracingSession` (one per image
layer). Clicks in the ``waypoints`` Points layer (its *add* mode) become session edits:
adding a point appends a waypoint to the current trace, deleting or dragging points
removes or moves waypoints. The missing legs are traced in a worker thread and the
``traces`` Shapes layer is redrawn when they arrive, with the image's scale and translate.
In 3D (``ndisplay == 3``) a click is a ray: the waypoint goes to the brightest voxel of the
traced layer along it. Undo/redo replay the session's history; napari itself has no undo
outside Labels. The keys of :data:`SHORTCUTS` are bound on the waypoints layer.

Layers: the metric is computed on the full-resolution level of a multiscale image (the
level whose index coordinates napari's clicks are in). Removing the waypoints layer hides
the waypoints, not the work: it comes back, with the session, at the next *Start* or edit.
Removing the image cancels its job and drops its session (and its layers if they are
empty). Marker and line sizes are fractions of the image diagonal
(:func:`~napari_geodesia._display.display_sizes`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
from magicgui.widgets import CheckBox, ComboBox, Container, FileEdit, FloatSpinBox, PushButton
from napari.layers import Image
from napari.layers.base._base_constants import ActionType
from napari.utils.colormaps.standardize_color import transform_color

import geodesia as geo

from ._common import (
    JobBar,
    MetricFields,
    full_resolution,
    image_choices,
    keep_choices_fresh,
    layer_geometry,
    layer_key,
    same_layer,
    unit_name,
)
from ._display import CURRENT, OTHER, display_vertices
from ._io import write_swc as write_traces_layer
from ._metrics import MetricCache, as_scalar_image
from ._picking import brightest_on_ray
from ._session import TracingSession
from ._tracing_layers import SHORTCUTS, Binding, add_traces_layer, add_waypoints_layer, bind_keys, remove_last, shortcuts_tip

__all__ = ["SHORTCUTS", "TracingWidget"]

#: Legs whose crop boxes hold at most this many grid points in all (a 2D leg of ~150
#: pixels; a few milliseconds) are traced in the GUI thread, larger ones in a worker.
SYNC_VOXELS = 1 << 18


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
    units, the nodes drawn in the traces layer, as File > Save does. ``last_latency`` holds
    the seconds from the last click to the path drawn. Keys: :data:`SHORTCUTS`.
    """

    def __init__(self, napari_viewer: Any) -> None:
        viewer = napari_viewer
        self.viewer = viewer
        self._image = ComboBox(label="image", choices=image_choices(viewer), tooltip="the layer to trace (its scale is the spacing)")
        self._source = ComboBox(
            label="trace on", choices=self._source_choices, tooltip="a layer to compute the metric on (e.g. a filtered image)"
        )
        self.fields = MetricFields("vesselness")
        self._snap = FloatSpinBox(
            label="snap radius (grid cells)", value=2.0, min=0.0, max=50.0, step=0.5,
            tooltip="each click moves to the cheapest grid point within this many cells (index units); 0: off; Shift+S: on/off",
        )
        self._snap_on = 2.0  # the radius Shift+S turns snapping back on with
        self._ray = CheckBox(text="3D clicks: brightest voxel on the ray", value=True)
        self._start = PushButton(text="Start tracing / apply settings", tooltip=shortcuts_tip())
        self._new = PushButton(text="New trace", tooltip="N")
        self._undo = PushButton(text="Undo", tooltip="Ctrl+Z")
        self._redo = PushButton(text="Redo", tooltip="Ctrl+Shift+Z")
        self._delete = PushButton(text="Delete trace")
        self._file = FileEdit(label="SWC file (physical units)", mode="w", filter="*.swc", value="traces.swc")
        self._save = PushButton(text="Save SWC", tooltip="the nodes of the traces layer, as File > Save writes them")
        self.jobs = JobBar()
        edit = Container(widgets=[self._new, self._undo, self._redo, self._delete], layout="horizontal", labels=False)
        edit.margins = (0, 0, 0, 0)
        super().__init__(
            widgets=[self._image, self._source, self.fields, self._snap, self._ray, self._start, edit, self._file, self._save, self.jobs],
            tooltip=shortcuts_tip(),
        )
        self._metrics = MetricCache(maxsize=2)
        self._bindings: dict[int, Binding] = {}
        self._syncing = False
        self._dirty: set[int] = set()
        self._watched: set[int] = set()
        self._clicked_at: float | None = None
        self._job_for: Binding | None = None  # whose metric or legs the running job computes
        self.last_latency: float | None = None
        self._start.changed.connect(self.start)
        self._new.changed.connect(self.new_trace)
        self._undo.changed.connect(self.undo)
        self._redo.changed.connect(self.redo)
        self._delete.changed.connect(self.delete_trace)
        self._save.changed.connect(lambda: self.save_swc(self._file.value))
        self._snap.changed.connect(self._on_snap)
        self._image.changed.connect(lambda layer: self.fields.name_units(unit_name(layer) if layer is not None else ""))
        self.fields.name_units(unit_name(self._image.value) if self._image.value is not None else "")
        keep_choices_fresh(viewer, self)
        viewer.layers.events.removed.connect(self._on_layer_removed)

    # ---- public API (buttons, tests, scripts) -------------------------------------------

    @property
    def busy(self) -> bool:
        """Whether a metric or legs are being computed."""
        return self.jobs.busy

    @property
    def binding(self) -> Binding | None:
        """The binding of the selected image layer, if tracing started on it."""
        layer = self._image.value
        return None if layer is None else self._bindings.get(layer_key(layer))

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
            shape = full_resolution(image).shape[: image.ndim]
            if not same_layer(source, image) and (full_resolution(source).shape[: source.ndim] != shape or layer_geometry(source) != (spacing, origin)):
                raise ValueError(f"trace on: {source.name!r} must have the shape, scale and translate of {image.name!r}")
        except (ValueError, TypeError) as exc:
            self.jobs.say(str(exc))
            return
        b = self._bindings.get(layer_key(image)) or self._bind(image)
        b.source, b.bright = source, spec.bright
        self._sync_points(b)  # the waypoints layer again, if the user removed it
        self._watch(source)
        key = MetricCache.key(layer_key(source), spec, spacing, origin)
        cached = self._metrics.get(key)
        self.viewer.layers.selection.active = b.points
        b.points.mode = "add"
        if cached is not None:
            self._set_metric(b, cached, key)
            return
        data = as_scalar_image(full_resolution(source), rgb=source.rgb, chunked=True)  # dask / zarr: lazy vesselness

        def compute(progress: Callable[[float], None]) -> geo.IsotropicMetric:
            return self._metrics.get_or_compute(key[0], spec, data, spacing, origin, progress)

        self._job_for = b
        self.jobs.run(
            compute, done=lambda m: self._set_metric(b, m, key), always=lambda: self._after_job(b), what=f"{spec.name} on {source.name!r}"
        )

    def new_trace(self) -> None:
        """Start a new trace: the next clicks go to it (key N)."""
        self._edit(self.binding, TracingSession.new_trace)

    def finish_trace(self) -> None:
        """Finish the current trace: the next click starts a new one (key Enter)."""
        self._edit(self.binding, TracingSession.finish)

    def delete_last_point(self) -> None:
        """Delete the last waypoint of the current trace (key Backspace)."""
        self._edit(self.binding, remove_last)

    def toggle_snap(self) -> None:
        """Snapping off, or back on with the last radius used (keys Shift+S)."""
        self._snap.value = 0.0 if self._snap.value > 0 else self._snap_on
        self.jobs.say(f"snap radius {self._snap.value:g} grid cells" if self._snap.value else "snapping off")

    def undo(self) -> None:
        """Undo the last waypoint edit of the selected image (keys Ctrl+Z)."""
        self._edit(self.binding, TracingSession.undo)

    def redo(self) -> None:
        """Redo the last undone edit (keys Ctrl+Shift+Z)."""
        self._edit(self.binding, TracingSession.redo)

    def delete_trace(self) -> None:
        """Delete the current trace."""
        self._edit(self.binding, lambda s: s.current is not None and s.delete_trace() is None)

    def paths(self) -> list[geo.Path]:
        """The traced paths of the selected image (complete traces only)."""
        b = self.binding
        return [] if b is None else list(b.session.paths(compute=False).values())

    def save_swc(self, file: Any) -> None:
        """Write the traces of the selected image to an SWC file (physical units).

        The nodes are the vertices of its traces layer (about one per grid cell, every
        waypoint and both ends, with their radii), written by the plugin's SWC writer: the
        same file as File > Save on that layer. :meth:`paths` has the full-resolution paths.
        """
        b = self.binding
        if b is not None and self._pending(b):
            self.jobs.say("tracing: wait until the legs are traced, then save")
            return
        if b is not None and b.shapes not in self.viewer.layers:
            self._draw(b)  # the user removed the traces layer: it comes back
        if b is None or not len(b.shapes.data):
            self.jobs.say("nothing to save: trace a path first")
            return
        data, state, _ = b.shapes.as_layer_data_tuple()
        write_traces_layer(str(file), data, state)
        self.jobs.say(f"saved {len(data)} trace(s), {sum(len(d) for d in data)} nodes, to {file}")

    # ---- layers ------------------------------------------------------------------------

    def _source_choices(self, _: Any = None) -> list[tuple[str, Any]]:
        return [("(the image itself)", None), *image_choices(self.viewer)()]

    def _bind(self, image: Image) -> Binding:
        b = Binding.of(image, float(self._snap.value))
        self._add_points(b)
        b.shapes = add_traces_layer(self.viewer, b)
        self._bindings[layer_key(image)] = b
        return b

    def _add_points(self, b: Binding) -> None:
        """The waypoints layer of a binding (again, if the user removed it), its keys bound."""
        points = b.points = add_waypoints_layer(self.viewer, b)
        points.events.data.connect(lambda event: self._on_points_data(b, event))
        bind_keys(points, lambda edit: self._edit(b, edit), self.toggle_snap)
        b.rendered, b.rendered_ids = np.zeros((0, b.image.ndim)), np.zeros(0, dtype=int)

    def _watch(self, layer: Image) -> None:
        """Forget a layer's cached metrics when its data change."""
        key = layer_key(layer)
        if key not in self._watched:
            self._watched.add(key)
            layer.events.data.connect(lambda _event: self._metrics.invalidate(key))

    def _edit(self, b: Binding | None, edit: Callable[[TracingSession], Any]) -> None:
        """Apply a session edit (a button, a key) and redraw; False from it: nothing changed."""
        if b is None or self._bindings.get(layer_key(b.image)) is not b:
            return
        try:
            changed = edit(b.session)
        except (ValueError, IndexError) as exc:
            self.jobs.say(str(exc))
            return
        if changed is not False:
            self._refresh(b)

    def _on_layer_removed(self, event: Any) -> None:
        """An image removed: cancel its job, drop its session (and its layers if empty).
        A waypoints or traces layer removed: it comes back at the next Start or edit."""
        layer = event.value
        key = layer_key(layer)
        b = self._bindings.pop(key, None)
        if b is not None:
            running = self._job_for is b and self.jobs.busy
            if running:
                self.jobs.cancel()
            empty = not len(b.session.all_waypoints()[0])
            if empty:  # nothing traced: its layers go with it
                for x in (b.points, b.shapes):
                    if x in self.viewer.layers:
                        self.viewer.layers.remove(x)
            b.gone = f"{b.image.name!r} was removed" + (": its job was cancelled" if running else "") + (
                "; its empty layers too" if empty else "; its traces layer is kept (File > Save writes it)"
            )
            self.jobs.say(b.gone)
        for x in self._bindings.values():
            if same_layer(x.source, layer):
                x.source = None  # 3D clicks pick on the image itself
        if isinstance(layer, Image):
            self._metrics.invalidate(key)
            self._watched.discard(key)

    def _on_snap(self, value: float) -> None:
        if value > 0:
            self._snap_on = float(value)
        for b in self._bindings.values():
            b.session.snap = float(value)

    def _set_metric(self, b: Binding, metric: geo.IsotropicMetric, key: Any) -> None:
        if self._bindings.get(layer_key(b.image)) is not b:
            return  # its image was removed meanwhile
        b.session.set_metric(metric, key)
        b.failed.clear()
        self.jobs.say("click along a vessel to add waypoints")
        self._schedule(b)

    # ---- clicks ------------------------------------------------------------------------

    def _on_points_data(self, b: Binding, event: Any) -> None:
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

    def _pick(self, b: Binding, p: np.ndarray) -> np.ndarray:
        """In 3D view, the brightest voxel along the viewing ray through ``p``."""
        if self.viewer.dims.ndisplay != 3 or b.session.ndim != 3 or not self._ray.value:
            return p
        scene = getattr(self.viewer, "scene", None)
        camera = getattr(scene, "camera", None) or self.viewer.camera
        world = np.zeros(self.viewer.dims.ndim)
        world[list(self.viewer.dims.displayed)] = camera.view_direction
        direction = world[-3:] / np.asarray(b.points.scale[-3:])
        source = b.source or b.image
        hit = brightest_on_ray(np.asarray(full_resolution(source)), p, direction, bright=b.bright)
        return p if hit is None else hit

    # ---- drawing -----------------------------------------------------------------------

    def _refresh(self, b: Binding) -> None:
        self._sync_points(b)
        self._schedule(b)

    def _sync_points(self, b: Binding) -> None:
        """Show the session's waypoints; touch the layer only where it differs (every
        change costs napari a redraw)."""
        if b.points not in self.viewer.layers:
            self._add_points(b)
        pts, ids = b.session.all_waypoints()
        colors = transform_color([CURRENT if t == b.session.current else OTHER for t in ids]) if len(ids) else np.zeros((0, 4))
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

    def _schedule(self, b: Binding) -> None:
        """Trace the missing legs in a worker (progress bar, Cancel); draw what is ready."""
        s = b.session
        if s.metric is None:
            return
        legs = self._pending(b)
        if not legs:
            self._draw(b)
            return
        if self.jobs.busy:
            self._dirty.add(layer_key(b.image))  # traced when the running job ends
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

        self._job_for = b
        self.jobs.run(
            trace,
            done=lambda errors: self._legs_done(b, errors),
            always=lambda: self._after_job(b, legs),
            what=f"tracing {len(legs)} leg(s)",
            quiet=True,
        )

    def _legs_done(self, b: Binding, errors: list[tuple[Any, str]]) -> None:
        for key, _ in errors:
            b.failed.add(key)
        self._draw(b)
        if errors:
            self.jobs.say(errors[-1][1])

    def _after_job(self, b: Binding, legs: list[tuple[np.ndarray, np.ndarray]] | None = None) -> None:
        """After any job: trace what was clicked meanwhile. A cancelled job's legs are not
        traced again (until Start): Cancel stops them; their traces keep the old path."""
        self._job_for = None
        if self._bindings.get(layer_key(b.image)) is not b:  # its image was removed
            self._metrics.invalidate(layer_key(b.image))  # a metric that finished meanwhile
            self.jobs.say(b.gone)
        elif self.jobs.cancelled and legs:
            b.failed.update(b.session.leg_key(p, q) for p, q in legs)
            self.jobs.say(f"tracing cancelled: {len(legs)} leg(s) left untraced (Start traces them, Undo drops the waypoint)")
        again = {layer_key(b.image)} | self._dirty
        self._dirty.clear()
        for x in list(self._bindings.values()):
            if layer_key(x.image) in again and self._pending(x):
                self._schedule(x)

    def _pending(self, b: Binding) -> list:
        s = b.session
        return [] if s.metric is None else [(p, q) for p, q in s.pending_legs() if s.leg_key(p, q) not in b.failed]

    def _draw(self, b: Binding) -> None:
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
        keep = {t: display_vertices(p) for t, p in shown.items()}
        if b.shapes not in self.viewer.layers:
            b.shapes = add_traces_layer(self.viewer, b)
        meta = b.shapes.metadata.setdefault("geodesia", {})
        meta["trace_ids"] = list(shown)
        meta["radii"] = [None if p.radii is None else p.radii[keep[t]].tolist() for t, p in shown.items()]
        colors = [CURRENT if t == s.current else OTHER for t in shown]
        self._syncing = True
        try:
            b.shapes.selected_data = set()
            b.shapes.data = []
            if shown:
                b.shapes.add_paths([p.points[keep[t]] for t, p in shown.items()], edge_color=colors, edge_width=b.line)
        finally:
            self._syncing = False
        if self._clicked_at is not None and not self._pending(b):
            self.last_latency = time.perf_counter() - self._clicked_at
            self._clicked_at = None
            n = sum(len(s.waypoints(t)) for t in s.traces)
            length = sum(p.length for p in shown.values())
            unit = unit_name(b.image, "world units")
            self.jobs.say(f"{len(shown)} trace(s), {n} waypoint(s), {length:.4g} {unit} long; last path in {1000 * self.last_latency:.0f} ms")


