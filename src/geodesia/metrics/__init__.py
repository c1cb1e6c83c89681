"""Metrics: what a front travels through.

An isotropic metric is a cost ``W > 0`` with ``|grad u| = W`` (travel time is length
weighted by W; speed is 1/W); infinite cost marks walls. Metric objects carry their
:class:`~geodesia.Grid`, so nothing downstream guesses units.
"""

from .isotropic import IsotropicMetric

__all__ = ["IsotropicMetric"]
