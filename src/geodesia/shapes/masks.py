"""Binary shapes as domains: checked masks, scale normalisation, the outer contour.

A silhouette is brought to a fixed area (so that distances measured in pixels of the
normalised mask are comparable across shapes), cut to its largest 4-connected piece (the
fast-marching stencil's connectivity: a piece joined by a corner only would be
unreachable), and its outer contour is traced (Moore neighbours) and resampled at equal
arc length.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from PIL import Image
from scipy import ndimage

from .._validate import as_int, as_numeric, as_positive

__all__ = ["NormalizedShape", "as_shape_mask", "boundary_samples", "largest_piece", "normalize_mask", "trace_boundary"]

# Moore neighbours, clockwise on screen (rows grow downwards): E, SE, S, SW, W, NW, N, NE.
_STEPS = np.array([(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)])
_STEP_INDEX = {(int(a), int(b)): i for i, (a, b) in enumerate(_STEPS)}


def as_shape_mask(mask: object, name: str = "mask") -> np.ndarray:
    """A 2-D boolean array with at least one True pixel (0/1 integers are accepted).

    Examples
    --------
    >>> as_shape_mask([[0, 1], [1, 1]]).sum()
    np.int64(3)
    """
    arr = np.asarray(mask)
    if arr.dtype != bool:
        if not np.issubdtype(arr.dtype, np.integer) or not np.isin(arr, (0, 1)).all():
            raise TypeError(f"{name}: expected a boolean array (or 0/1 integers), got dtype {arr.dtype}")
        arr = arr.astype(bool)
    if arr.ndim != 2:
        raise ValueError(f"{name}: expected a 2-D mask, got {arr.ndim} dimensions")
    if not arr.any():
        raise ValueError(f"{name}: the mask is empty (no True pixel)")
    return arr


def largest_piece(mask: np.ndarray) -> np.ndarray:
    """The largest 4-connected component of a boolean mask.

    Parameters
    ----------
    mask : ndarray of bool
        The shape, possibly in several pieces.

    Returns
    -------
    ndarray of bool
        Its largest 4-connected piece (a copy of ``mask`` when it has at most one).

    Examples
    --------
    >>> import numpy as np
    >>> mask = np.zeros((4, 7), bool)
    >>> mask[1:3, 0:2] = True  # 4 pixels
    >>> mask[:, 4:] = True  # 12 pixels
    >>> piece = largest_piece(mask)
    >>> int(piece.sum()), bool(piece[1, 0])
    (12, False)
    """
    lab, n = ndimage.label(mask)
    if n <= 1:
        return mask.copy()
    sizes = np.bincount(lab.ravel())
    sizes[0] = 0
    return lab == int(np.argmax(sizes))


@dataclass(frozen=True, repr=False)
class NormalizedShape:
    """A shape brought to a fixed area: ``mask`` (bool), ``zoom`` (new pixels per old
    pixel), and ``image`` (an image resampled with it, or None)."""

    mask: np.ndarray
    zoom: float
    image: np.ndarray | None = None

    def __repr__(self) -> str:
        return f"NormalizedShape(shape={self.mask.shape}, area={int(self.mask.sum())}, zoom={self.zoom:.4g})"


def _resample(a: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    img = Image.fromarray(np.ascontiguousarray(a, dtype=np.float32))
    return np.asarray(img.resize((size[1], size[0]), Image.Resampling.BILINEAR), dtype=np.float64)


def normalize_mask(mask: object, area: float = 4000.0, *, pad: int = 2, image: object = None) -> NormalizedShape:
    """The shape resampled to about ``area`` pixels, cropped to its box plus ``pad``.

    The crop is resampled as a grey image (antialiased bilinear, Pillow) and thresholded at
    one half, then cut to its largest 4-connected piece.

    Parameters
    ----------
    mask : array_like of bool, 2-D
    area : float
        Target number of pixels inside the shape.
    pad : int
        Background pixels kept around the box (at least 1).
    image : array_like, optional
        A grey image of the mask's shape (a textured shape), resampled the same way.

    Returns
    -------
    NormalizedShape

    Examples
    --------
    >>> m = np.zeros((300, 300), bool); m[50:250, 100:200] = True
    >>> s = normalize_mask(m, area=800)
    >>> int(s.mask.sum()), round(s.zoom, 3)
    (800, 0.2)
    """
    m = largest_piece(as_shape_mask(mask))
    area = as_positive("area", area)
    pad = as_int("pad", pad, low=1)
    img = None
    if image is not None:
        img = as_numeric("image", image).astype(np.float64)
        if img.shape != m.shape:
            raise ValueError(f"image: shape {img.shape} does not match the mask's {m.shape}")
        if not np.isfinite(img).all():
            raise ValueError("image: values must be finite")
    rows, cols = np.flatnonzero(m.any(axis=1)), np.flatnonzero(m.any(axis=0))
    box = (slice(rows[0], rows[-1] + 1), slice(cols[0], cols[-1] + 1))
    crop = m[box]
    zoom = float(np.sqrt(area / crop.sum()))
    size = (max(1, round(crop.shape[0] * zoom)), max(1, round(crop.shape[1] * zoom)))
    small = _resample(crop, size) >= 0.5
    if not small.any():
        small[size[0] // 2, size[1] // 2] = True
    out = np.pad(largest_piece(small), pad)
    if img is not None:
        img = np.pad(_resample(img[box], size), pad, mode="edge")
    return NormalizedShape(out, zoom, img)


def trace_boundary(mask: object) -> np.ndarray:
    """The outer contour of the mask's largest 4-connected piece, pixel by pixel.

    Moore-neighbour tracing, clockwise on screen (rows downwards), from the first pixel in
    raster order; the cycle of the tracer's (pixel, backtrack) states, so that the contour
    closes on itself whatever the entry into the first pixel.

    Returns
    -------
    ndarray of int, shape (m, 2)
        Boundary pixels (row, column) in order; consecutive pixels are 8-neighbours.

    Examples
    --------
    >>> m = np.zeros((5, 5), bool); m[1:4, 1:4] = True
    >>> trace_boundary(m).tolist()
    [[1, 1], [1, 2], [1, 3], [2, 3], [3, 3], [3, 2], [3, 1], [2, 1]]
    """
    m = np.pad(largest_piece(as_shape_mask(mask)), 1)
    r0, c0 = np.unravel_index(int(np.argmax(m)), m.shape)
    cur, back = (int(r0), int(c0)), 4  # the pixel to the west is background
    seen: dict[tuple[int, int, int], int] = {}
    path: list[tuple[int, int]] = []
    while (cur[0], cur[1], back) not in seen:
        seen[(cur[0], cur[1], back)] = len(path)
        path.append(cur)
        for k in range(1, 9):
            d = (back + k) % 8
            nxt = (cur[0] + int(_STEPS[d, 0]), cur[1] + int(_STEPS[d, 1]))
            if m[nxt]:
                prev = (back + k - 1) % 8
                b = (cur[0] + int(_STEPS[prev, 0]) - nxt[0], cur[1] + int(_STEPS[prev, 1]) - nxt[1])
                cur, back = nxt, _STEP_INDEX[b]
                break
        else:  # a single pixel
            break
    start = seen.get((cur[0], cur[1], back), 0)
    return np.asarray(path[start:], dtype=np.int64).reshape(-1, 2) - 1


def boundary_samples(mask: object, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` contour pixels at about equal arc length along the outer contour.

    Returns
    -------
    (ndarray of int, ndarray of float)
        The pixels (n, 2), in contour order, and their arc-length positions divided by the
        contour's length (in [0, 1)). Fewer than ``n`` when the contour is shorter (each
        contour pixel is used at most once).

    Examples
    --------
    >>> m = np.zeros((12, 12), bool); m[1:11, 1:11] = True
    >>> pts, s = boundary_samples(m, 4)
    >>> pts.tolist(), s.round(2).tolist()
    ([[1, 1], [1, 10], [10, 10], [10, 1]], [0.0, 0.25, 0.5, 0.75])
    """
    n = as_int("n", n, low=1)
    chain = trace_boundary(mask)
    if len(chain) == 1:
        return chain, np.zeros(1)
    step = np.linalg.norm(np.diff(np.vstack([chain, chain[:1]]), axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(step)[:-1]])
    total = float(step.sum())
    idx = np.unique(np.searchsorted(s, np.arange(n) * total / n - 1e-9).clip(0, len(chain) - 1))
    return chain[idx], s[idx] / total
