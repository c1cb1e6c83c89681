"""Metrics by name: the one table of metric kinds that the command line and the napari
plugin offer, and :func:`from_name`, which builds a metric from a kind and its options.

Each name has one meaning, whoever asks for it (options and their defaults in brackets):

* ``"intensity"``: cheap where the values are near a target,
  :func:`~geodesia.metrics.intensity_cost` (``target=None``: the max if ``bright``, else
  the min; ``bright=True``, ``p=1``, ``eps=1e-3``);
* ``"gradient"``: **edge-avoiding**, fronts stop at edges (region segmentation),
  :func:`~geodesia.metrics.gradient_cost` with exponent ``+p`` (``sigma=1``, ``p=1``,
  ``eps=1e-2``);
* ``"edges"``: **edge-following**, paths trace contours (live-wire), ``gradient_cost``
  with exponent ``-p`` (``sigma=1``, ``p=1``, ``eps=1e-2``);
* ``"background"``: the course's background removal, cheap on thin structures,
  :func:`~geodesia.metrics.background_removal_cost` (``sigma=1``, ``bright=True``,
  ``p=1``, ``eps=1e-2``);
* ``"vesselness"``: multiscale Frangi vesselness with the radius attached,
  :func:`~geodesia.metrics.vesselness` (``sigmas=None``: the scales of vessel radii 1 to 8,
  :func:`~geodesia.metrics.default_sigmas`; ``bright=True``, ``p=1``, ``eps=1e-2``);
* ``"structure-tensor"``: Riemannian, cheap along the local orientation,
  :func:`~geodesia.metrics.structure_tensor_metric` (``sigma=1``, ``rho=3``,
  ``alpha=10``);
* ``"image"``: the image's values are the cost (no options).

Scales are physical; ``p`` is always a positive exponent (the kind, not its sign, says
whether edges are avoided or followed).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .._validate import as_positive
from ..grid.metric import IsotropicMetric
from ..grid.riemannian import RiemannianMetric
from ._filters import check_progress
from .image import background_removal_cost, gradient_cost, intensity_cost
from .orientation import structure_tensor_metric
from .vessels import vesselness

__all__ = ["METRIC_KINDS", "MetricKind", "from_name"]

Metric = IsotropicMetric | RiemannianMetric
Progress = Callable[[float], None] | None


@dataclass(frozen=True)
class MetricKind:
    """One entry of :data:`METRIC_KINDS`.

    Attributes
    ----------
    name : str
        The key (``"gradient"``).
    summary : str
        What the metric does, in a line (help texts and tooltips show it).
    options : mapping of str to object
        The options the kind takes and their defaults; :func:`from_name` refuses others.
    build : callable
        ``build(image, spacing, origin, progress, **options)``, all options given.
    riemannian : bool
        The kind builds a :class:`~geodesia.metrics.RiemannianMetric` (else an
        :class:`~geodesia.metrics.IsotropicMetric`).
    reports_progress : bool
        ``build`` reports its progress itself (else :func:`from_name` reports 1.0 at the end).
    """

    name: str
    summary: str
    options: Mapping[str, object]
    build: Callable[..., Metric] = field(repr=False)
    riemannian: bool = False
    reports_progress: bool = False


def _exponent(kind: str, p: object) -> float:
    try:
        return as_positive("p", p)
    except ValueError:
        hint = "; kind 'edges' follows edges" if kind == "gradient" else ""
        raise ValueError(f"p: {kind!r} takes a positive exponent, got {p!r}{hint}") from None


def _bright(value: object) -> bool:
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"bright: expected a bool, got {type(value).__name__}")
    return bool(value)


# The builders: (image, spacing, origin, progress, **every option of the kind).
Geometry = object


def _intensity(
    image: object, spacing: Geometry, origin: Geometry, progress: Progress, *,
    target: float | str | None, bright: bool, p: float, eps: float,
) -> Metric:  # fmt: skip
    c = ("max" if _bright(bright) else "min") if target is None else target
    return intensity_cost(image, c, p=_exponent("intensity", p), eps=eps, spacing=spacing, origin=origin)


def _gradient(image: object, spacing: Geometry, origin: Geometry, progress: Progress, *, sigma: float, p: float, eps: float) -> Metric:
    return gradient_cost(image, sigma, p=_exponent("gradient", p), eps=eps, spacing=spacing, origin=origin)


def _edges(image: object, spacing: Geometry, origin: Geometry, progress: Progress, *, sigma: float, p: float, eps: float) -> Metric:
    return gradient_cost(image, sigma, p=-_exponent("edges", p), eps=eps, spacing=spacing, origin=origin)


def _background(
    image: object, spacing: Geometry, origin: Geometry, progress: Progress, *,
    sigma: float, bright: bool, p: float, eps: float,
) -> Metric:  # fmt: skip
    q = _exponent("background", p)
    return background_removal_cost(image, sigma, bright=bright, p=q, eps=eps, spacing=spacing, origin=origin)


def _vesselness(
    image: object, spacing: Geometry, origin: Geometry, progress: Progress, *,
    sigmas: object, bright: bool, p: float, eps: float,
) -> Metric:  # fmt: skip
    q = _exponent("vesselness", p)
    return vesselness(image, sigmas, bright=bright, p=q, eps=eps, spacing=spacing, origin=origin, progress=progress)


def _structure_tensor(
    image: object, spacing: Geometry, origin: Geometry, progress: Progress, *, sigma: float, rho: float, alpha: float
) -> Metric:
    return structure_tensor_metric(image, sigma, rho, alpha=alpha, spacing=spacing, origin=origin)


def _image(image: object, spacing: Geometry, origin: Geometry, progress: Progress) -> Metric:
    return IsotropicMetric(np.asarray(image, dtype=np.float64), spacing, origin)


_COST = {"p": 1.0, "eps": 1e-2}

#: The metric kinds by name, in the order the front-ends list them (cheapest first).
METRIC_KINDS: Mapping[str, MetricKind] = MappingProxyType(
    {
        k.name: k
        for k in (
            MetricKind("intensity", "cheap near a target intensity (the brightest by default)",
                       {"target": None, "bright": True, "p": 1.0, "eps": 1e-3}, build=_intensity),
            MetricKind("gradient", "edge-avoiding, fronts stop at edges (region segmentation)",
                       {"sigma": 1.0, **_COST}, build=_gradient),
            MetricKind("edges", "edge-following, paths trace contours (live-wire)", {"sigma": 1.0, **_COST}, build=_edges),
            MetricKind("background", "background removal, cheap on thin bright (or dark) structures",
                       {"sigma": 1.0, "bright": True, **_COST}, build=_background),
            MetricKind("vesselness", "multiscale Frangi vesselness, vessel radius attached",
                       {"sigmas": None, "bright": True, **_COST}, build=_vesselness, reports_progress=True),
            MetricKind("structure-tensor", "Riemannian, cheap along the local orientation",
                       {"sigma": 1.0, "rho": 3.0, "alpha": 10.0}, riemannian=True, build=_structure_tensor),
            MetricKind("image", "the image's values are the cost", {}, build=_image),
        )
    }
)  # fmt: skip


def from_name(
    kind: str,
    image: object,
    *,
    spacing: object = None,
    origin: object = None,
    progress: Progress = None,
    **options: object,
) -> IsotropicMetric | RiemannianMetric:
    """The metric of kind ``kind`` on ``image``, with the kind's options.

    The command line (``--metric``) and the napari plugin build their metrics here, so a
    name means the same everywhere; :data:`METRIC_KINDS` lists the kinds, their options
    and defaults (see the module's table).

    Parameters
    ----------
    kind : str
        A key of :data:`METRIC_KINDS`: ``"intensity"``, ``"gradient"`` (edge-avoiding),
        ``"edges"`` (edge-following), ``"background"``, ``"vesselness"``,
        ``"structure-tensor"`` or ``"image"``.
    image : array_like, 2-D or 3-D
        Image or volume, numpy axis order.
    spacing, origin : optional
        Grid geometry (physical), carried by the metric; scales are in the same units.
    progress : callable, optional
        Called with fractions done in [0, 1], the last one 1.0 (vesselness reports each
        scale; the other kinds report 1.0 when done). It may raise to stop vesselness.
    **options
        The kind's options (``sigma``, ``sigmas``, ``rho``, ``alpha``, ``target``,
        ``bright``, ``p``, ``eps``, as :data:`METRIC_KINDS` lists them for the kind); an
        option given as None takes its default.

    Returns
    -------
    IsotropicMetric or RiemannianMetric
        Riemannian for ``"structure-tensor"``, isotropic otherwise.

    Raises
    ------
    ValueError
        An unknown kind (the message lists the known ones), or a bad option value (e.g. a
        ``p`` that is not positive).
    TypeError
        An option the kind does not take (the message lists those it takes), or an option
        value of the wrong type.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((20, 20)); img[:, 10:] = 1.0                  # a vertical edge
    >>> stop = from_name("gradient", img, sigma=1.0, spacing=0.5)     # fronts stop at it
    >>> follow = from_name("edges", img, sigma=1.0)                   # paths run along it
    >>> bool(stop.cost[5, 10] > stop.cost[5, 2]), bool(follow.cost[5, 10] < follow.cost[5, 2])
    (True, True)
    >>> stop.spacing
    (0.5, 0.5)
    >>> from_name("gradient", img, rho=3.0)
    Traceback (most recent call last):
    ...
    TypeError: metric 'gradient': unknown option 'rho'; it takes sigma, p, eps
    """
    if not isinstance(kind, str):
        raise TypeError(f"kind: expected a metric name, got {type(kind).__name__}")
    entry = METRIC_KINDS.get(kind)
    if entry is None:
        raise ValueError(f"metric: unknown kind {kind!r}; known kinds: {', '.join(METRIC_KINDS)}")
    unknown = [k for k in options if k not in entry.options]
    if unknown:
        takes = ", ".join(entry.options) or "no options"
        s = "s" if len(unknown) > 1 else ""
        raise TypeError(f"metric {kind!r}: unknown option{s} {', '.join(map(repr, unknown))}; it takes {takes}")
    report = check_progress(progress)
    values = {k: default if options.get(k) is None else options[k] for k, default in entry.options.items()}
    metric = entry.build(image, spacing, origin, report, **values)
    if report and not entry.reports_progress:
        report(1.0)
    return metric
