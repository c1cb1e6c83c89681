"""Pictures of distance maps (Pillow only, no plotting library needed)."""

from __future__ import annotations

import numpy as np

__all__ = ["distance_picture"]

# a perceptually ordered dark-to-light ramp (approximates matplotlib's "magma")
_RAMP = np.array(
    [[0, 0, 4], [40, 11, 84], [101, 21, 110], [159, 42, 99], [212, 72, 66], [245, 125, 21], [250, 193, 39], [252, 253, 191]],
    dtype=np.float64,
)


def distance_picture(distance: np.ndarray, image: np.ndarray | None = None, n_levels: int = 12) -> np.ndarray:
    """Colour a 2D distance map, with iso-distance lines, optionally over a grey image.

    Parameters
    ----------
    distance : ndarray, shape (ny, nx)
        Distances; ``inf`` (unreached) is drawn black.
    image : ndarray, shape (ny, nx), optional
        Grey image in [0, 1] blended under the colours.
    n_levels : int
        Number of iso-distance lines.

    Returns
    -------
    ndarray of uint8, shape (ny, nx, 3)

    Examples
    --------
    >>> import numpy as np
    >>> rgb = distance_picture(np.add.outer(np.arange(4.0), np.arange(5.0)))
    >>> rgb.shape, rgb.dtype
    ((4, 5, 3), dtype('uint8'))
    """
    d = np.asarray(distance, dtype=np.float64)
    if d.ndim != 2:
        raise ValueError(f"distance: expected a 2D array, got {d.ndim} dimensions")
    finite = np.isfinite(d)
    top = float(d[finite].max()) if finite.any() else 1.0
    t = np.where(finite, d / (top if top > 0 else 1.0), 0.0)
    pos = t * (len(_RAMP) - 1)
    lo = np.clip(np.floor(pos).astype(int), 0, len(_RAMP) - 2)
    f = (pos - lo)[..., None]
    rgb = _RAMP[lo] * (1 - f) + _RAMP[lo + 1] * f
    if image is not None:
        g = np.clip(np.asarray(image, dtype=np.float64), 0, 1)[..., None]
        rgb = 0.6 * rgb + 0.4 * 255 * g
    band = np.floor(t * n_levels)
    edge = np.zeros(d.shape, dtype=bool)
    edge[:-1] |= band[:-1] != band[1:]
    edge[:, :-1] |= band[:, :-1] != band[:, 1:]
    rgb[edge & finite] = 255
    rgb[~finite] = 0
    return np.clip(rgb, 0, 255).astype(np.uint8)
