"""Mesh-image widget: a 2-D image layer -> its anisotropic geodesic mesh and P1 approximation.

A thin view over :func:`geodesia.meshing.mesh_image`: the layer's data (grey, or the mean of
an RGB picture's channels) is meshed in a worker with the job bar's progress and *Cancel*
(between the steps: sizing field, sampling and triangulation are library calls), and two
layers come back over the image, in its scale and translate: ``mesh: <name>``, a Surface
layer of the triangles coloured by the fitted grey values with the edges drawn, and
``approximation: <name>``, the P1 approximation rendered on the pixel grid. The status line
gives the vertex and triangle counts and the PSNR.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from magicgui.widgets import ComboBox, Container, PushButton, SpinBox
from napari.layers import Image, Surface

from geodesia import meshing

from ._common import JobBar, full_resolution, keep_choices_fresh
from ._metrics import as_scalar_image

__all__ = ["MeshImageWidget"]

#: The mesh layer shows its edges up to this many triangles (beyond, they hide the values).
WIREFRAME_FACES = 20000


class MeshImageWidget(Container):
    """Mesh a 2-D image with anisotropic geodesic triangles and show the approximation.

    Parameters
    ----------
    napari_viewer : napari.Viewer
        The viewer (napari passes it when the widget is opened from the Plugins menu).

    Notes
    -----
    The sizing field is :func:`geodesia.meshing.image_metric` (the image Hessian's and the
    structure tensor's blend, scaled to the vertex budget); the samples are anisotropic
    farthest points, the triangles the geodesic Delaunay ones conformed to the image's
    square, the values the L2-optimal P1 fit (:func:`geodesia.meshing.mesh_image`).
    :attr:`result` holds the last :class:`geodesia.meshing.ImageMesh`.
    """

    def __init__(self, napari_viewer: Any) -> None:
        self.viewer = napari_viewer
        self._layer = ComboBox(label="image", choices=self._layer_choices, tooltip="a 2-D image layer (RGB: its grey level)")
        self._vertices = SpinBox(label="vertices", value=2000, min=4, max=200_000, step=100, tooltip="the mesh's vertex budget")
        self._optimize = SpinBox(label="optimise rounds", value=0, min=0, max=40,
                                 tooltip="rounds of vertex relocation with L2 edge flips after the fit")
        self._run = PushButton(text="Mesh")
        self.jobs = JobBar()
        self.jobs.status.native.setWordWrap(True)
        super().__init__(widgets=[self._layer, self._vertices, self._optimize, self._run, self.jobs])
        self._run.changed.connect(self.run)
        keep_choices_fresh(self.viewer, self)
        self.result: meshing.ImageMesh | None = None

    @property
    def busy(self) -> bool:
        """Whether a meshing job is running."""
        return self.jobs.busy

    def _layer_choices(self, _: Any = None) -> list[tuple[str, Any]]:
        return [(layer.name, layer) for layer in self.viewer.layers if isinstance(layer, Image) and layer.ndim == 2]

    def run(self) -> None:
        """Mesh the chosen image (in a worker) and show the mesh and the approximation."""
        layer = self._layer.value
        if layer is None:
            self.jobs.say("choose a 2-D image layer")
            return
        try:
            data = np.asarray(as_scalar_image(full_resolution(layer), rgb=layer.rgb), dtype=np.float64)
        except (ValueError, TypeError) as exc:
            self.jobs.say(str(exc))
            return
        n, rounds = int(self._vertices.value), int(self._optimize.value)
        if n > data.size:
            self.jobs.say(f"vertices: {n} is more than the image's {data.size} pixels")
            return

        def compute(progress: Any) -> meshing.ImageMesh:
            progress(0.0)
            metric = meshing.image_metric(data, n)
            progress(0.3)
            out = meshing.mesh_image(data, n, metric=metric, optimize=rounds, progress=lambda f: progress(0.3 + 0.7 * f))
            progress(1.0)
            return out

        self.jobs.run(compute, done=lambda m: self._show(layer, data, m), what="mesh")

    def _put(self, name: str, kind: type, data: Any, **kwargs: Any) -> Any:
        """Update the layer called ``name`` (keeping the user's settings) or add it."""
        if name in self.viewer.layers and isinstance(self.viewer.layers[name], kind):
            target = self.viewer.layers[name]
            target.data = data
            for key, value in kwargs.items():
                if key in ("scale", "translate", "contrast_limits"):
                    setattr(target, key, value)
            return target
        add = self.viewer.add_surface if kind is Surface else self.viewer.add_image
        return add(data, name=name, **kwargs)

    def _show(self, source: Any, image: np.ndarray, m: meshing.ImageMesh) -> None:
        self.result = m
        geometry = {"scale": tuple(source.scale[-2:]), "translate": tuple(source.translate[-2:])}
        lo, hi = float(image.min()), float(image.max())
        limits = (lo, hi if hi > lo else lo + 1.0)
        self._put(f"approximation: {source.name}", Image, m.render().astype(np.float32), colormap="gray",
                  contrast_limits=limits, **geometry)  # fmt: skip
        self._put(
            f"mesh: {source.name}",
            Surface,
            (np.asarray(m.points), np.asarray(m.faces), np.asarray(m.values)),  # P1: a grey value per vertex
            colormap="gray",
            contrast_limits=limits,
            shading="none",
            wireframe={"visible": m.n_faces <= WIREFRAME_FACES, "color": (1.0, 0.55, 0.0, 0.6), "width": 1},
            **geometry,
        )
        peak = hi - lo or 1.0
        self.jobs.say(f"{m.n_vertices} vertices, {m.n_faces} triangles; P1 approximation PSNR {m.psnr(image, peak=peak):.2f} dB "
                      "(peak: the image's range)")  # fmt: skip
