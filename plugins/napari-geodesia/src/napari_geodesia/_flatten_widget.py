"""Flatten-surface widget: a Surface layer (or a 3-D mask) -> its flat map and a checkerboard.

A thin view over :mod:`napari_geodesia._flatten`: the layer's data is copied, the mesh is
built (marching cubes for a mask) and flattened in a worker with the job bar's progress and
*Cancel* (between the steps: a parameterization is one library call), and two layers come
back: ``flattened: <name>``, the flat mesh coloured by the conformal distortion
``sigma1/sigma2`` of its faces, beside the surface, and ``checkerboard: <name>``, the
surface textured by the checkerboard of its flat coordinates (squares that stay square
where the map is conformal, with even sizes where it keeps areas).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from magicgui.widgets import CheckBox, ComboBox, Container, FloatSpinBox, PushButton, SpinBox
from napari.layers import Image, Labels, Surface

from geodesia.mesh.trimesh import TriMesh

from ._common import JobBar, full_resolution, keep_choices_fresh, layer_geometry, unit_name
from ._flatten import BOUNDARIES, METHODS, Flattening, checker_texture, flatten, mesh_from_mask, mesh_from_surface

__all__ = ["FlattenWidget"]

#: The flat map shows its edges up to this many faces (beyond, they would hide the colours).
WIREFRAME_FACES = 4000
_CLOSED_HINT = "; tick 'open a closed surface' to remove a small cap and flatten the rest"


def _camera(viewer: Any) -> Any:
    """The viewer's camera (``viewer.scene.camera`` since napari 0.9, ``viewer.camera`` before)."""
    scene = getattr(viewer, "scene", None)
    return scene.camera if scene is not None else viewer.camera


class FlattenWidget(Container):
    """Flatten a surface onto the plane and show the checkerboard of the map (dock widget).

    Parameters
    ----------
    napari_viewer : napari.Viewer
        The viewer (napari passes it when the widget is opened from the Plugins menu).

    Notes
    -----
    The layer is a Surface (flattened in world units: its ``scale`` applied), or a 3-D
    Labels or Image layer seen as a mask (Labels: the chosen label, 0 for any; Image:
    the voxels above half-way between its minimum and maximum), whose largest region's
    surface is made by marching cubes. A closed surface cannot be flattened: tick *open a
    closed surface* to remove a geodesic cap (a share of the area) around its top vertex
    along the first axis. :attr:`result` holds the last :class:`Flattening`.
    """

    def __init__(self, napari_viewer: Any) -> None:
        viewer = napari_viewer
        self.viewer = viewer
        self._layer = ComboBox(label="surface", choices=self._layer_choices, tooltip="a Surface layer, or a 3-D Labels/Image mask")
        self._region = SpinBox(label="label", value=0, min=0, max=2**31 - 1, tooltip="Labels: the region to mesh; 0: every non-zero voxel")
        self._smooth = FloatSpinBox(
            label="smooth (voxels)", value=1.0, min=0.0, max=10.0, step=0.5, tooltip="masks: Gaussian blur before marching cubes; 0: voxel staircase"
        )
        self._method = ComboBox(label="method", choices=list(METHODS), value="conformal", tooltip="conformal: no flipped face")
        self._boundary = ComboBox(label="boundary", choices=list(BOUNDARIES["conformal"]))
        self._squares = SpinBox(label="checker squares", value=16, min=1, max=256, tooltip="squares across the longer side of the flat map")
        self._open = CheckBox(text="open a closed surface", value=False)
        self._cap = FloatSpinBox(label="cap (% of area)", value=2.0, min=0.1, max=50.0, step=0.5, tooltip="the share of a closed surface removed")
        self._run = PushButton(text="Flatten")
        self.jobs = JobBar()
        self.jobs.status.native.setWordWrap(True)
        super().__init__(
            widgets=[self._layer, self._region, self._smooth, self._method, self._boundary, self._squares, self._open, self._cap, self._run, self.jobs]
        )
        self._method.changed.connect(self._on_method)
        self._layer.changed.connect(self._on_layer)
        self._open.changed.connect(self._on_open)
        self._run.changed.connect(self.run)
        keep_choices_fresh(viewer, self)
        self._on_layer(self._layer.value)
        self._on_open(self._open.value)
        self.result: Flattening | None = None

    @property
    def busy(self) -> bool:
        """Whether a flattening is running."""
        return self.jobs.busy

    def _layer_choices(self, _: Any = None) -> list[tuple[str, Any]]:
        out = []
        for layer in self.viewer.layers:
            if isinstance(layer, Surface):
                out.append((layer.name, layer))
            elif isinstance(layer, Labels | Image) and layer.ndim == 3 and not getattr(layer, "rgb", False):
                out.append((f"{layer.name} (mask)", layer))
        return out

    def _on_layer(self, layer: Any) -> None:
        self._region.visible = isinstance(layer, Labels)  # which label: for a Labels layer only
        self._smooth.visible = isinstance(layer, Labels | Image)

    def _on_open(self, value: bool) -> None:
        self._cap.enabled = bool(value)

    def _on_method(self, method: str) -> None:
        self._boundary.choices = list(BOUNDARIES[method])
        self._boundary.value = BOUNDARIES[method][0]

    def _mesh_maker(self, layer: Any) -> Any:
        """A function of no argument that builds the mesh (in the worker) from a copy of the data."""
        spacing, _ = layer_geometry(layer)
        if isinstance(layer, Surface):
            vertices, faces = np.array(layer.data[0], dtype=np.float64), np.array(layer.data[1])
            scale = spacing[-vertices.shape[1] :]
            return lambda: mesh_from_surface(vertices, faces, scale=scale)
        data, smooth = np.asarray(full_resolution(layer)), float(self._smooth.value)
        if isinstance(layer, Labels):
            label = int(self._region.value)
            return lambda: mesh_from_mask(data, spacing=spacing, label=label, smooth=smooth)
        lo, hi = float(np.min(data)), float(np.max(data))
        if not lo < hi:
            raise ValueError(f"layer {layer.name!r}: a constant image has no region to mesh (threshold: half-way from min to max)")
        return lambda: mesh_from_mask(data > 0.5 * (lo + hi), spacing=spacing, smooth=smooth)

    def run(self) -> None:
        """Build the mesh, flatten it (in a worker) and show the two layers."""
        layer = self._layer.value
        if layer is None:
            self.jobs.say("choose a Surface layer (or a 3-D Labels or Image mask)")
            return
        try:
            make = self._mesh_maker(layer)
        except (ValueError, TypeError) as exc:
            self.jobs.say(str(exc))
            return
        method, boundary, squares = str(self._method.value), str(self._boundary.value), int(self._squares.value)
        fraction = float(self._cap.value) / 100 if self._open.value else None
        screen = self._screen()

        def compute(progress: Any) -> Flattening:
            progress(0.0)
            mesh = make()
            progress(0.2)
            return flatten(
                mesh, method, boundary, squares=squares, open_fraction=fraction, facing=screen[:2], progress=lambda f: progress(0.2 + 0.8 * f)
            )

        self.jobs.run(compute, done=lambda flat: self._show(layer, flat, screen), failed=self._failed, what="flatten")

    def _failed(self, exc: Exception) -> None:
        if "closed surface" in str(exc) and not self._open.value:
            self.jobs.say(f"flatten: {exc}{_CLOSED_HINT}")

    def _put(self, name: str, data: tuple, **kwargs: Any) -> Surface:
        """Update the layer called ``name`` (keeping the user's settings) or add it."""
        if name in self.viewer.layers and isinstance(self.viewer.layers[name], Surface):
            layer = self.viewer.layers[name]
            layer.texcoords = None  # the vertex count may change: no stale coordinates meanwhile
            layer.data = data
            for key in ("texture", "texcoords", "translate", "rotate", "contrast_limits"):
                if key in kwargs:
                    setattr(layer, key, kwargs[key])
            return layer
        rotate = kwargs.pop("rotate", None)
        layer = self.viewer.add_surface(data, name=name, **kwargs)
        if rotate is not None:  # once in the viewer: a new layer is first sliced in 2-D, where a turn warns
            layer.rotate = rotate
        return layer

    def _screen(self) -> np.ndarray:
        """Rows: the screen's right, up and towards-the-camera directions (world axes).

        In a 3-D view of 3-D layers, the camera's; in 2-D, the displayed plane's (columns
        right, rows down).
        """
        camera, dims = _camera(self.viewer), self.viewer.dims
        if dims.ndisplay == 3 and dims.ndim == 3 and tuple(dims.displayed) == (0, 1, 2):
            view, up = np.asarray(camera.view_direction, dtype=float), np.asarray(camera.up_direction, dtype=float)
            return np.stack([np.cross(view, up), up, -view])
        return np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])

    def _placement(self, world: np.ndarray, flat_vertices: np.ndarray, screen: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The flat layer's rotation and translation: facing the camera, right of the surface.

        The flat map's plane (the last two axes: rows down, columns right) is turned to
        face the camera (the identity in 2-D), so that it is seen unmirrored.
        """
        right, up, toward = screen
        rotate = np.column_stack([toward, -up, right])  # det +1: a rotation
        lo, hi = world.min(axis=0), world.max(axis=0)
        centre, gap = 0.5 * (lo + hi), 0.1 * float((hi - lo).max())
        turned = flat_vertices @ rotate.T
        shift = float((world @ right).max() - centre @ right) + gap - float((turned @ right).min())
        return rotate, centre + shift * right

    def _show(self, source: Any, flat: Flattening, screen: np.ndarray) -> None:
        self.result = flat
        mesh: TriMesh = flat.mesh
        offset = np.zeros(3)
        offset[3 - min(3, source.ndim) :] = np.asarray(source.translate[-3:], dtype=np.float64)
        ones = np.ones(mesh.n_vertices)
        texture = checker_texture(flat.squares)
        self._put(
            f"checkerboard: {source.name}",
            (np.asarray(mesh.vertices), np.asarray(mesh.faces), ones),
            translate=tuple(offset),
            texture=texture,
            texcoords=flat.texcoords,
            shading="smooth",
        )
        rotate, beside = self._placement(mesh.vertices + offset, flat.flat_vertices(), screen)
        values = flat.vertex_conformal()
        top = max(1.5, float(np.quantile(values, 0.99)))
        self._put(
            f"flattened: {source.name}",
            (flat.flat_vertices(), np.asarray(mesh.faces), values),
            translate=tuple(beside),
            rotate=rotate,
            colormap="viridis",
            contrast_limits=(1.0, top),
            shading="none",
            wireframe={"visible": mesh.n_faces <= WIREFRAME_FACES, "color": (1.0, 1.0, 1.0, 0.35), "width": 1},
        )
        source.visible = False  # the checkerboard copy covers it
        try:
            self.viewer.reset_view(reset_camera_angle=False)  # both in the frame, the view kept
        except TypeError:  # napari < 0.6 would turn the camera back: leave the view alone
            pass
        self.jobs.say(f"{flat.summary(unit_name(source))}; flat map coloured by sigma1/sigma2, 1 (dark) to {top:.3g} (yellow)")
