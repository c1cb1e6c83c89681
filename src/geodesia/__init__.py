"""geodesia: geodesic image and volume segmentation.

The public surface is small: :func:`march` solves the eikonal equation on a grid and
returns a :class:`Front`; :func:`minimal_path` traces geodesics through points and returns a
:class:`Path`; metrics live in :mod:`geodesia.metrics`.
"""

from importlib.metadata import PackageNotFoundError, version

from . import io, metrics
from .domains import Grid
from .eikonal import march
from .flow import geodesic_flow
from .front import Front, State
from .metrics import IsotropicMetric, RiemannianMetric
from .paths import Path, backtrack, minimal_path

try:
    __version__ = version("geodesia")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0+unknown"

__all__ = [
    "Front",
    "Grid",
    "IsotropicMetric",
    "Path",
    "RiemannianMetric",
    "State",
    "backtrack",
    "io",
    "geodesic_flow",
    "march",
    "metrics",
    "minimal_path",
    "__version__",
]
