"""The scales of the vesselness filters: which radius a best scale means, and the radii looked
for by default (shared by the whole-volume and the lazy filters, the CLI and the plugin)."""

from __future__ import annotations

import math

__all__ = ["DEFAULT_RADII", "RADIUS_FACTOR", "default_sigmas"]

#: ``radius = RADIUS_FACTOR[ndim] * best sigma`` for solid bars (2-D) and cylinders (3-D).
RADIUS_FACTOR: dict[int, float] = {2: 1.0, 3: math.sqrt(2.0)}

#: The vessel radii (physical units) that :func:`vesselness` and :func:`vesselness_filter`
#: look for by default, and so :data:`~geodesia.metrics.METRIC_KINDS`, the command line and the
#: napari plugin: the scales are ``DEFAULT_RADII / RADIUS_FACTOR[ndim]`` (:func:`default_sigmas`),
#: so 2-D and 3-D images look for the same radii. Chosen in ``benchmarks/RESULTS_trace_defaults.md``:
#: on the HRF fundus photographs (vessel radii from 1-2 px to 14-17 px) the traces keep 78.3 %
#: of their samples inside the manual mask with radii up to 8 (76.5 % with the scales
#: (1, 2, 4) before), and 54 % of them read the largest scale's radius (90 % before); on the
#: real CT the 3-D scales trace as (1, 2, 4) did, where the 2-D ones (1, 2, 4, 8) leave the
#: contrast more. Octave-spaced scales tell radii up to about 0.7 x the largest: give larger
#: ones (``sigmas``) for wider vessels.
DEFAULT_RADII: tuple[float, ...] = (1.0, 2.0, 4.0, 8.0)


def default_sigmas(ndim: int) -> tuple[float, ...]:
    """The default scales of a ``ndim``-D image: :data:`DEFAULT_RADII` over
    ``RADIUS_FACTOR[ndim]`` (the scale whose best response a vessel of that radius gives).

    Examples
    --------
    >>> default_sigmas(2), [round(s, 2) for s in default_sigmas(3)]
    ((1.0, 2.0, 4.0, 8.0), [0.71, 1.41, 2.83, 5.66])
    """
    if ndim not in RADIUS_FACTOR:
        raise ValueError(f"ndim: vesselness takes 2-D or 3-D images, got {ndim}")
    return tuple(r / RADIUS_FACTOR[ndim] for r in DEFAULT_RADII)
