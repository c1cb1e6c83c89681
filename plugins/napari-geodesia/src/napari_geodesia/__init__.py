"""napari-geodesia: click-to-trace vessels and geodesic segmentation in napari.

The tracing model (:class:`TracingSession`) and the metric helpers import without napari
or Qt; the widgets, reader, writers and sample data are loaded by napari through the npe2
manifest ``napari.yaml``.
"""

from ._metrics import METRIC_NAMES, MetricCache, MetricSpec
from ._picking import brightest_on_ray
from ._segmentation import geodesic_segmentation
from ._session import Leg, TracingSession

__version__ = "0.1.0"

__all__ = [
    "METRIC_NAMES",
    "Leg",
    "MetricCache",
    "MetricSpec",
    "TracingSession",
    "__version__",
    "brightest_on_ray",
    "geodesic_segmentation",
]
