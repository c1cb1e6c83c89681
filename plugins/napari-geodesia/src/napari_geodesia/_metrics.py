"""Metric choices offered by the widgets, and a small cache of computed metrics.

Pure Python (no napari, no Qt): a :class:`MetricSpec` names a metric kind of
:func:`geodesia.metrics.from_name` (the table the command line uses too, so a name means
the same in both) and its parameters; :class:`MetricCache` keeps the last few metrics per
(layer, parameters, geometry), because vesselness on a 256^3 volume takes tens of seconds
and a user clicks many times on the same image.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass
from typing import cast

import numpy as np

import geodesia as geo
from geodesia import metrics
from geodesia.io.chunked import is_chunked_array

__all__ = [
    "CALIBRATION_BOXES", "KIND_BY_LABEL", "METRIC_NAMES", "Cancelled", "MetricCache", "MetricSpec", "as_scalar_image", "is_chunked",
    "parse_sigmas",
]  # fmt: skip

#: Sample boxes a lazy vesselness is calibrated on (its gamma and vmax: the costs then do not
#: depend on which leg is traced first).
CALIBRATION_BOXES = 8

#: Display labels of the kinds of :data:`geodesia.metrics.METRIC_KINDS` whose label is not their key.
_LABELS: dict[str, str] = {"background": "background removal"}
#: Kinds of the table the widgets leave out: "image" (the raw values as the cost) and the
#: Riemannian ones (the tracing session and the segmentation take isotropic costs).
_LEFT_OUT = ("image",)

#: The kind (key of :data:`geodesia.metrics.METRIC_KINDS`) behind each label the widgets offer.
KIND_BY_LABEL: dict[str, str] = {
    _LABELS.get(k, k): k for k, entry in metrics.METRIC_KINDS.items() if not entry.riemannian and k not in _LEFT_OUT
}
#: Metric names (display labels) offered by the widgets, in the table's order (cheapest first).
METRIC_NAMES: tuple[str, ...] = tuple(KIND_BY_LABEL)


class Cancelled(KeyboardInterrupt):
    """Raised from a progress callback to stop a long computation.

    It derives from :class:`KeyboardInterrupt` on purpose: :func:`geodesia.march` turns a
    KeyboardInterrupt raised while it waits for the core into a prompt cancellation of the
    solve, and vesselness stops at the next scale.
    """


def parse_sigmas(text: str | Sequence[float]) -> tuple[float, ...]:
    """Scales from ``"1, 2, 4"`` (or a sequence), as positive floats.

    Examples
    --------
    >>> parse_sigmas("1, 2.5 4")
    (1.0, 2.5, 4.0)
    """
    if isinstance(text, str):
        parts = [s for s in text.replace(",", " ").replace(";", " ").split() if s]
    else:
        parts = list(text)
    try:
        out = tuple(float(s) for s in parts)
    except ValueError:
        raise ValueError(f"sigmas: expected numbers such as '1, 2, 4', got {text!r}") from None
    if not out or not all(np.isfinite(s) and s > 0 for s in out):
        raise ValueError(f"sigmas: expected one or more positive scales, got {text!r}")
    return out


def as_scalar_image(data: object, *, rgb: bool = False, chunked: bool = False) -> np.ndarray:
    """A layer's data as a float array the metric builders accept.

    RGB(A) pictures become grey (mean of the colour channels); multiscale data are
    refused with a clear message. With ``chunked``, a dask or zarr array (a volume that
    may not fit in memory) is returned as it is, unread: :meth:`MetricSpec.compute` then
    builds the lazy vesselness on it.

    Examples
    --------
    >>> as_scalar_image(np.zeros((4, 5, 3), np.uint8), rgb=True).shape
    (4, 5)
    """
    if isinstance(data, list | tuple):
        raise TypeError("image: multiscale layers are not supported; add the full-resolution level as its own layer")
    if chunked and is_chunked(data) and not rgb:
        if len(data.shape) not in (2, 3):  # type: ignore[attr-defined]
            shape = data.shape  # type: ignore[attr-defined]
            raise ValueError(f"image: geodesia traces on 2D images and 3D volumes, got an array of shape {shape}")
        return getattr(data, "__wrapped__", data)  # type: ignore[no-any-return]
    arr = np.asarray(data)
    if rgb:
        arr = arr[..., :3].astype(np.float32).mean(axis=-1)
    if arr.ndim not in (2, 3):
        raise ValueError(f"image: geodesia traces on 2D images and 3D volumes, got an array of shape {arr.shape}")
    if not np.issubdtype(arr.dtype, np.floating):
        arr = arr.astype(np.float32)
    return arr


def is_chunked(data: object) -> bool:
    """Whether a layer's data is a chunked array (dask, zarr) that slices without loading.

    Examples
    --------
    >>> is_chunked(np.zeros((4, 4)))
    False
    """
    return is_chunked_array(getattr(data, "__wrapped__", data))  # napari hands plugins proxies of its layers' data


@dataclass(frozen=True)
class MetricSpec:
    """A geodesia metric builder and its parameters (hashable: it keys the caches).

    Attributes
    ----------
    name : str
        One of :data:`METRIC_NAMES`, the label of a kind of
        :func:`geodesia.metrics.from_name` (:data:`KIND_BY_LABEL`): "gradient" avoids edges
        (fronts stop at them: segmentation), "edges" follows them (paths trace contours).
    sigmas : tuple of float or None
        Scales in physical units (vesselness: the radii range; background removal uses the
        largest, gradient and edges the first one). ``None`` (or an empty text) for the
        kind's defaults: vesselness the scales of vessel radii 1 to 8
        (:func:`geodesia.metrics.default_sigmas`: 1, 2, 4, 8 in 2-D, divided by sqrt(2) in
        3-D), the others ``sigma=1``.
    bright : bool
        Structures are brighter than their surroundings (angiography, fluorescence).
    p : float or None
        Exponent of the cost: larger values keep paths closer to the structure; ``None``
        for the kind's default (:data:`geodesia.metrics.METRIC_KINDS`).
    eps : float or None
        Floor of the cost, ``None`` for the kind's default.

    The defaults are the table's (:data:`geodesia.metrics.METRIC_KINDS`), as on the command
    line: vesselness with its default scales.
    """

    name: str = "vesselness"
    sigmas: tuple[float, ...] | None = None
    bright: bool = True
    p: float | None = None
    eps: float | None = None

    def __post_init__(self) -> None:
        if self.name not in METRIC_NAMES:
            raise ValueError(f"metric: expected one of {list(METRIC_NAMES)}, got {self.name!r}")
        empty = self.sigmas is None or (isinstance(self.sigmas, str) and not self.sigmas.strip())
        object.__setattr__(self, "sigmas", None if empty else parse_sigmas(self.sigmas))
        if self.p is not None and not (np.isfinite(self.p) and self.p > 0):
            raise ValueError(f"p: expected a positive exponent, got {self.p!r}")

    def compute(
        self,
        image: np.ndarray,
        spacing: Sequence[float],
        origin: Sequence[float] | None = None,
        progress: Callable[[float], None] | None = None,
    ) -> geo.IsotropicMetric | metrics.LazyVesselness:
        """Build the metric on ``image`` with the layer's physical geometry.

        Parameters
        ----------
        image : ndarray, or a dask / zarr array
            2D or 3D, numpy axis order. A chunked array gets the lazy vesselness
            (:class:`geodesia.metrics.LazyVesselness`: only the boxes around the traced legs
            are read and filtered), calibrated on :data:`CALIBRATION_BOXES` sample boxes
            (:meth:`~geodesia.metrics.LazyVesselness.calibrate`); for the other kinds the
            data are loaded into memory.
        spacing, origin : sequence of float
            Physical voxel size and position of index 0 (the layer's scale and translate).
        progress : callable, optional
            Called with a fraction in [0, 1]; it may raise :class:`Cancelled` to stop.

        Returns
        -------
        geodesia.IsotropicMetric or geodesia.metrics.LazyVesselness
            Carrying the spacing and origin (and radii for vesselness).
        """
        spc = tuple(float(s) for s in spacing)
        org = None if origin is None else tuple(float(o) for o in origin)
        kind, options = self.options()
        if is_chunked(image):
            if kind == "vesselness":
                given = {k: v for k, v in options.items() if v is not None}
                lazy = metrics.vesselness(image, spacing=spc, origin=org, lazy=True, **given)
                if progress:
                    progress(0.0)
                lazy.calibrate(samples=CALIBRATION_BOXES)  # the same costs whichever leg is clicked first
                return lazy
            image = np.asarray(image, dtype=np.float32)  # the other kinds: loaded (small dask layers)
        if progress:
            progress(0.0)
        # the widgets offer isotropic kinds only
        return cast(geo.IsotropicMetric, metrics.from_name(kind, image, spacing=spc, origin=org, progress=progress, **options))

    def options(self) -> tuple[str, dict[str, object]]:
        """The kind and the options of :func:`geodesia.metrics.from_name` this spec means.

        Examples
        --------
        >>> MetricSpec("background removal", sigmas=(1, 3), bright=False).options()
        ('background', {'sigma': 3.0, 'bright': False, 'p': None, 'eps': None})
        >>> MetricSpec().options()  # the table's defaults (from_name fills them in)
        ('vesselness', {'sigmas': None, 'bright': True, 'p': None, 'eps': None})
        """
        kind = KIND_BY_LABEL[self.name]
        fields = {
            "sigmas": self.sigmas,
            "sigma": None if self.sigmas is None else max(self.sigmas) if kind == "background" else self.sigmas[0],
            "bright": self.bright,
            "p": None if self.p is None else float(self.p),
            "eps": None if self.eps is None else float(self.eps),
        }
        return kind, {k: fields[k] for k in metrics.METRIC_KINDS[kind].options if k in fields}


class MetricCache:
    """The last ``maxsize`` metrics, keyed by (layer key, spec, spacing, origin).

    Thread-safe: workers put, the GUI thread gets.

    Examples
    --------
    >>> cache = MetricCache(maxsize=1)
    >>> spec = MetricSpec("intensity")
    >>> m = cache.get_or_compute("img", spec, np.ones((8, 8)), (1.0, 1.0))
    >>> cache.get_or_compute("img", spec, np.ones((8, 8)), (1.0, 1.0)) is m
    True
    """

    def __init__(self, maxsize: int = 2) -> None:
        if maxsize < 1:
            raise ValueError(f"maxsize: expected >= 1, got {maxsize}")
        self.maxsize = int(maxsize)
        self._items: OrderedDict[Hashable, geo.IsotropicMetric] = OrderedDict()
        self._lock = threading.Lock()
        self.computed = 0  # how many metrics were built (tests and status lines read it)

    @staticmethod
    def key(layer_key: Hashable, spec: MetricSpec, spacing: Sequence[float], origin: Sequence[float] | None) -> Hashable:
        """The cache key of a metric."""
        org = None if origin is None else tuple(float(o) for o in origin)
        return (layer_key, spec, tuple(float(s) for s in spacing), org)

    def get(self, key: Hashable) -> geo.IsotropicMetric | None:
        """The cached metric, or None."""
        with self._lock:
            m = self._items.get(key)
            if m is not None:
                self._items.move_to_end(key)
            return m

    def put(self, key: Hashable, metric: geo.IsotropicMetric) -> None:
        """Store a metric, dropping the least recently used beyond ``maxsize``."""
        with self._lock:
            self._items[key] = metric
            self._items.move_to_end(key)
            while len(self._items) > self.maxsize:
                self._items.popitem(last=False)

    def invalidate(self, layer_key: Hashable) -> None:
        """Forget every metric of a layer (its data changed)."""
        with self._lock:
            for k in [k for k in self._items if k[0] == layer_key]:
                del self._items[k]

    def get_or_compute(
        self,
        layer_key: Hashable,
        spec: MetricSpec,
        image: np.ndarray,
        spacing: Sequence[float],
        origin: Sequence[float] | None = None,
        progress: Callable[[float], None] | None = None,
    ) -> geo.IsotropicMetric:
        """The cached metric, computed (in the calling thread) when missing."""
        key = self.key(layer_key, spec, spacing, origin)
        m = self.get(key)
        if m is None:
            m = spec.compute(image, spacing, origin, progress)
            self.computed += 1
            self.put(key, m)
        return m
