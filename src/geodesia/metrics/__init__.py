"""Metrics: what a front travels through, and how to build them from images and volumes.

An isotropic metric is a cost ``W > 0`` with ``|grad u| = W`` (travel time is length
weighted by W; speed is 1/W); infinite cost marks walls. A Riemannian metric is a field of SPD
tensors ``H`` (step length ``sqrt(v^T H v)``); its stencils come from Selling's
decomposition. Metric objects carry their :class:`~geodesia.Grid`, so nothing downstream
guesses units. The metric types live with their domain (:mod:`geodesia.grid.metric`,
:mod:`geodesia.grid.riemannian`) and are re-exported here; this package holds the builders.

Builders (all scales in physical units, numpy axis order, spacing honoured):

* :func:`intensity_cost`, :func:`gradient_cost`, :func:`background_removal_cost` (module
  ``image``): isotropic costs from values, edges and the course's background removal;
* :func:`vesselness`, :func:`vesselness_filter`: multiscale Frangi / Sato with radius maps;
  :class:`LazyVesselness` (``vesselness(..., lazy=True)``): the same cost of a chunked volume
  (zarr, dask, memmap), filtered tile by tile where a trace goes;
* :func:`structure_tensor_metric`: Riemannian metrics along or across local orientation;
* :func:`first_fundamental_form`, :func:`height_field_metric`: geodesics on parametric
  surfaces and height maps, marched on their parameter grid;
* :func:`dti_metric`: diffusion tensors (dipy's order) to fibre-following metrics;
* :func:`from_name` (module ``names``): any of the above that the command line and the
  napari plugin offer, by name (:data:`METRIC_KINDS`: one table, one meaning per name).
"""

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from ..grid.metric import IsotropicMetric
    from ..grid.riemannian import RiemannianMetric, selling_decomposition
    from .dti import dti_metric, tensor_matrices
    from .image import background_removal_cost, gradient_cost, intensity_cost
    from .names import METRIC_KINDS, MetricKind, from_name
    from .orientation import structure_tensor, structure_tensor_metric
    from .surface import first_fundamental_form, height_field_metric
    from .lazy import LazyVesselness
    from .radii import DEFAULT_RADII, RADIUS_FACTOR, default_sigmas
    from .vessels import Vesselness, vesselness, vesselness_filter

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "DEFAULT_RADII": "radii",
        "IsotropicMetric": "..grid.metric",
        "LazyVesselness": "lazy",
        "METRIC_KINDS": "names",
        "MetricKind": "names",
        "RADIUS_FACTOR": "radii",
        "RiemannianMetric": "..grid.riemannian",
        "Vesselness": "vessels",
        "background_removal_cost": "image",
        "default_sigmas": "radii",
        "dti_metric": "dti",
        "first_fundamental_form": "surface",
        "from_name": "names",
        "gradient_cost": "image",
        "height_field_metric": "surface",
        "intensity_cost": "image",
        "selling_decomposition": "..grid.riemannian",
        "structure_tensor": "orientation",
        "structure_tensor_metric": "orientation",
        "tensor_matrices": "dti",
        "vesselness": "vessels",
        "vesselness_filter": "vessels",
    },
)
