"""Metrics: what a front travels through.

An isotropic metric is a cost ``W > 0`` with ``|grad u| = W`` (travel time is length
weighted by W; speed is 1/W); infinite cost marks walls. A Riemannian metric is a field of SPD
tensors ``H`` (step length ``sqrt(v^T H v)``); its stencils come from Selling's
decomposition. Metric objects carry their :class:`~geodesia.Grid`, so nothing downstream
guesses units.
"""

from .isotropic import IsotropicMetric
from .riemannian import RiemannianMetric, selling_decomposition
from .vesselness import RADIUS_FACTOR, Vesselness, vesselness, vesselness_filter

__all__ = [
    "RADIUS_FACTOR",
    "IsotropicMetric",
    "RiemannianMetric",
    "Vesselness",
    "selling_decomposition",
    "vesselness",
    "vesselness_filter",
]
