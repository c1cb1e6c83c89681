"""Geodesic segmentation widget: seeds (Points or Labels) -> distance map and Voronoi labels."""

from __future__ import annotations

from typing import Any

import numpy as np
from magicgui.widgets import ComboBox, Container, FloatSpinBox, PushButton
from napari.layers import Image, Labels, Points

from ._common import (
    JobBar,
    MetricFields,
    full_resolution,
    image_choices,
    keep_choices_fresh,
    layer_geometry,
    layer_key,
    unit_name,
)
from ._jobs import scaled
from ._metrics import MetricCache, as_scalar_image
from ._segmentation import Segmentation, geodesic_segmentation

__all__ = ["SegmentationWidget", "seeds_in_image"]

_MAX_TIP = (
    "stop the fronts at this geodesic distance: the cost integrated along the path (cost x the layer's length unit, "
    "not a plain length unless the cost is 1); the status line gives the largest one reached; 0: no limit"
)


def seeds_in_image(seeds: Points | Labels, image: Image) -> np.ndarray:
    """Seed points (index coordinates of ``image``) from a Points layer, or the seed label
    image from a Labels layer on the image's grid.

    Raises
    ------
    ValueError
        No seed, seeds outside the image, or a Labels layer on another grid.
    """
    nd = image.ndim
    if isinstance(seeds, Labels):
        data = np.asarray(full_resolution(seeds))
        if data.shape != full_resolution(image).shape[:nd] or layer_geometry(seeds) != layer_geometry(image):
            raise ValueError(f"seeds: the Labels layer {seeds.name!r} must have the shape, scale and translate of {image.name!r}")
        return data
    data = np.asarray(seeds.data, dtype=float)
    if len(data) == 0:
        raise ValueError(f"seeds: the Points layer {seeds.name!r} is empty; add seed points first")
    world = np.array([seeds.data_to_world(p) for p in data])
    idx = np.array([image.world_to_data(w) for w in world])[:, -nd:]
    shape = np.asarray(full_resolution(image).shape[:nd])
    out = np.any(idx < -0.5, axis=1) | np.any(idx > shape - 0.5, axis=1)
    if out.any():
        raise ValueError(f"seeds: {int(out.sum())} point(s) lie outside {image.name!r}, e.g. {np.round(idx[out][0], 1).tolist()}")
    return np.clip(idx, 0, shape - 1)


class SegmentationWidget(Container):
    """Geodesic distance map and geodesic Voronoi labels from seeds (napari dock widget).

    The seeds are the points of a Points layer (label k for the k-th point) or the regions
    of a Labels layer (each keeps its value). Both outputs get the image's scale and
    translate. The distance is a geodesic distance, the cost integrated along the shortest
    path: cost x length, in the layer's scale units (a cost of 1 gives physical lengths);
    ``NaN`` where not reached. Multiscale images are segmented at full resolution.

    Parameters
    ----------
    napari_viewer : napari.Viewer
        The viewer (napari passes it when the widget is opened from the Plugins menu).
    """

    def __init__(self, napari_viewer: Any) -> None:
        viewer = napari_viewer
        self.viewer = viewer
        self._image = ComboBox(label="image", choices=image_choices(viewer))
        self._seeds = ComboBox(label="seeds", choices=self._seed_choices, tooltip="a Points or Labels layer")
        self.fields = MetricFields("intensity")
        self._max = FloatSpinBox(label="max geodesic distance", value=0.0, min=0.0, max=1e9, step=1.0, tooltip=_MAX_TIP)
        self._run = PushButton(text="Segment")
        self.jobs = JobBar()
        super().__init__(widgets=[self._image, self._seeds, self.fields, self._max, self._run, self.jobs])
        self._metrics = MetricCache(maxsize=1)
        self._run.changed.connect(self.run)
        self._image.changed.connect(self._name_units)
        self._name_units(self._image.value)
        keep_choices_fresh(viewer, self)
        self.result: Segmentation | None = None

    @property
    def busy(self) -> bool:
        """Whether a segmentation is running."""
        return self.jobs.busy

    def _name_units(self, layer: Any) -> None:
        """Name the quantity and its unit in the labels: cost x the layer's length unit."""
        unit = unit_name(layer) if layer is not None else ""
        self._max.label = f"max geodesic distance (cost x {unit or 'world units'})"
        self.fields.name_units(unit)

    def _seed_choices(self, _: Any = None) -> list[tuple[str, Any]]:
        return [(layer.name, layer) for layer in self.viewer.layers if isinstance(layer, Points | Labels)]

    def run(self) -> None:
        """Compute (in a worker) and show the distance map and the labels."""
        image, seeds = self._image.value, self._seeds.value
        if image is None or seeds is None:
            self.jobs.say("choose an image and a seeds layer (Points or Labels)")
            return
        try:
            spec = self.fields.spec()
            spacing, origin = layer_geometry(image)
            seed_data = seeds_in_image(seeds, image)
        except (ValueError, TypeError) as exc:
            self.jobs.say(str(exc))
            return
        data = as_scalar_image(full_resolution(image), rgb=image.rgb)
        limit = float(self._max.value) or None
        cache, layer = self._metrics, layer_key(image)

        def compute(progress: Any) -> Segmentation:
            metric = cache.get(MetricCache.key(layer, spec, spacing, origin))
            if metric is None:
                metric = cache.get_or_compute(layer, spec, data, spacing, origin, scaled(progress, 0.0, 0.5))
            return geodesic_segmentation(metric, seed_data, max_distance=limit, progress=scaled(progress, 0.5, 1.0))

        self.jobs.run(compute, done=lambda seg: self._show(image, seg), what="geodesic segmentation")

    def _show(self, image: Image, seg: Segmentation) -> None:
        self.result = seg
        scale, translate = layer_geometry(image)
        distance = np.where(np.isfinite(seg.distance), seg.distance, np.nan).astype(np.float32)
        finite = distance[np.isfinite(distance)]
        limits = (0.0, float(finite.max()) if finite.size and finite.max() > 0 else 1.0)
        names = (f"geodesic distance: {image.name}", f"geodesic regions: {image.name}")
        if names[0] in self.viewer.layers:
            layer = self.viewer.layers[names[0]]
            layer.data, layer.contrast_limits = distance, limits
        else:
            self.viewer.add_image(distance, name=names[0], scale=scale, translate=translate, colormap="magma", contrast_limits=limits, opacity=0.6, blending="additive")
        if names[1] in self.viewer.layers:
            self.viewer.layers[names[1]].data = seg.labels
        else:
            self.viewer.add_labels(seg.labels, name=names[1], scale=scale, translate=translate, opacity=0.4)
        unit = unit_name(image, "world units")
        self.jobs.say(f"{len(np.unique(seg.labels[seg.labels > 0]))} region(s), max geodesic distance {limits[1]:.4g} (cost x {unit})")
