"""The vesselness cost of a volume too large to filter whole, computed tile by tile when a
trace first reads it.

:class:`LazyVesselness` wraps any array that slices (a zarr or OME-Zarr array, a dask array,
a numpy memmap, tifffile's ``aszarr`` store opened with zarr) and is a
:class:`~geodesia.grid.window.WindowedMetric`: :func:`~geodesia.minimal_path` asks it for
the box around each leg, and only the tiles of that box are read and filtered, each with the
filter's halo (so a tile's values equal those of the whole volume's filter), then kept in a
least-recently-used cache bounded in bytes and reused by later legs, clicks and calls.

The whole-volume :func:`~geodesia.metrics.vesselness` normalises with two global values,
Frangi's ``gamma`` (half the largest Hessian norm) and the largest response ``vmax``. A lazy
metric cannot see the whole volume, so both come from the first box it computes (the first
leg's or the first snapping ball's, around the first clicked vessel; ``vmax`` from the first
box that responds at all) unless given or calibrated, and then stay fixed. For costs that do
not depend on where tracing starts, give them, or call :meth:`LazyVesselness.calibrate`
first: it reads a fixed grid of sample boxes spread over the volume (the same boxes for any
trace) and takes the largest values met there. Responses above ``vmax`` count as ``vmax``
(``V`` stays in ``[0, 1]``).
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from itertools import product
from typing import Literal

import numpy as np

from .._validate import as_int, as_positive, as_spacing
from ..grid.domain import Grid
from ..grid.metric import IsotropicMetric
from ..grid.window import WindowedMetric, box_slices
from ._filters import as_image, as_scales, finish_cost
from ._hessian import vesselness_maps
from .radii import RADIUS_FACTOR, default_sigmas

__all__ = ["LazyVesselness"]

_TRUNCATE = 5.0  # the kernels' extent in standard deviations (_hessian: scipy's truncate=5)


def _halton(index: int, ndim: int) -> np.ndarray:
    """Point ``index`` of the Halton sequence in ``[0, 1)^ndim`` (bases 2, 3, 5)."""
    out = np.zeros(ndim)
    for axis, base in enumerate((2, 3, 5)[:ndim]):
        f, i = 1.0, index
        while i > 0:
            f /= base
            out[axis] += f * (i % base)
            i //= base
    return out


def _halo(sigmas: np.ndarray, spacing: tuple[float, ...]) -> np.ndarray:
    """Samples per axis that a voxel's Hessian depends on, at the largest scale: two first
    derivative passes of scipy's kernels at ``sigma / sqrt(2)`` (radius
    ``int(5 sd + 0.5)`` each), plus one for safety."""
    sd = float(sigmas.max()) / math.sqrt(2.0) / np.asarray(spacing)
    return 2 * (_TRUNCATE * sd + 0.5).astype(np.int64) + 1


class LazyVesselness(WindowedMetric):
    """Vesselness cost ``W = 1 / (eps + V)**p`` of a chunked volume, filtered tile by tile.

    Parameters
    ----------
    image : array-like that slices, 2-D or 3-D
        The volume (zarr array, dask array, memmap, numpy array): only ``shape``, ``dtype``
        and ``image[box]`` are used; it is never read whole.
    sigmas, bright, method, alpha, beta, eps, p
        As for :func:`~geodesia.metrics.vesselness`.
    spacing, origin : optional
        Physical spacing per axis and position of index (0, ..., 0).
    gamma : float, optional
        Frangi's structuredness; default: half the largest Hessian norm of the first box
        read with structure (its halo included; module notes).
    vmax : float, optional
        The response that maps to ``V = 1``; default: the largest response of the first box
        that responds (until then every response read is 0).
    tile : int
        Side of the cached tiles in voxels (the last ones along an axis may be smaller).
    cache_bytes : int
        Bound of the tile cache (12 bytes per voxel: response and scale); a window needing
        more raises ValueError naming it.

    Examples
    --------
    >>> import numpy as np, geodesia
    >>> z, y, x = np.mgrid[:40, :48, :200]
    >>> vol = np.exp(-((y - 24.0) ** 2 + (z - 20.0) ** 2) / 8.0)    # a tube along x
    >>> lazy = LazyVesselness(vol, sigmas=[1, 2], tile=32)
    >>> path = geodesia.minimal_path(lazy, [[20, 24, 10], [20, 24, 60]])
    >>> lazy.computed < vol.size                                     # not the whole volume
    True
    >>> float(np.abs(path.points[:, 1] - 24).max()) < 0.5
    True
    """

    def __init__(
        self,
        image: object,
        sigmas: object = None,
        *,
        bright: bool = True,
        spacing: object = None,
        origin: object = None,
        method: Literal["frangi", "sato"] = "frangi",
        alpha: float = 0.5,
        beta: float = 0.5,
        gamma: float | None = None,
        vmax: float | None = None,
        eps: float = 1e-2,
        p: float = 1.0,
        tile: int = 32,
        cache_bytes: int = 1 << 30,
    ) -> None:
        shape, dtype = getattr(image, "shape", None), getattr(image, "dtype", None)
        if shape is None or dtype is None or not hasattr(image, "__getitem__"):
            raise TypeError(f"image: expected an array that slices (numpy, zarr, dask), got {type(image).__name__}")
        shape = tuple(int(n) for n in shape)
        if len(shape) not in (2, 3) or min(shape) < 1:
            raise ValueError(f"image: expected a non-empty 2-D or 3-D array, got shape {shape}")
        if not (np.issubdtype(dtype, np.integer) or np.issubdtype(dtype, np.floating) or dtype == bool):
            raise TypeError(f"image: expected a real numeric array, got dtype {dtype}")
        if method not in ("frangi", "sato"):
            raise ValueError(f"method: expected 'frangi' or 'sato', got {method!r}")
        if not isinstance(bright, bool | np.bool_):
            raise TypeError(f"bright: expected a bool, got {type(bright).__name__}")
        if isinstance(tile, bool) or not isinstance(tile, int | np.integer) or tile < 8:
            raise ValueError(f"tile: expected an integer >= 8 voxels, got {tile!r}")
        if isinstance(cache_bytes, bool) or not isinstance(cache_bytes, int | np.integer) or cache_bytes < 1 << 20:
            raise ValueError(f"cache_bytes: expected an integer >= 2**20, got {cache_bytes!r}")
        if 12 * int(tile) ** len(shape) > cache_bytes:
            raise ValueError(
                f"tile, cache_bytes: a tile of {tile}^{len(shape)} voxels (12 bytes each) does not fit in {cache_bytes} bytes"
            )
        self.image = image
        self.sigmas = as_scales("sigmas", default_sigmas(len(shape)) if sigmas is None else sigmas)
        self.grid = Grid(shape, as_spacing(spacing, len(shape)), origin)
        self.bright, self.method = bool(bright), method
        self.alpha, self.beta = as_positive("alpha", alpha), as_positive("beta", beta)
        self.gamma = None if gamma is None or method == "sato" else as_positive("gamma", gamma)
        self.vmax = None if vmax is None else as_positive("vmax", vmax)
        self._given = (self.gamma is not None, self.vmax is not None)  # kept by calibrate()
        #: The boxes ``(lo, hi)`` the last :meth:`calibrate` read (empty before).
        self.calibration_boxes: list[tuple[tuple[int, ...], tuple[int, ...]]] = []
        self.eps, self.p = as_positive("eps", eps), as_positive("p", p)
        self.tile = int(tile)
        self.cache_bytes = int(cache_bytes)
        self.halo = _halo(self.sigmas, self.grid.spacing)
        self._limit = RADIUS_FACTOR[len(shape)] * float(self.sigmas.max()) if len(self.sigmas) > 1 else None
        #: Voxels filtered so far (halos not counted; a cached tile inside a block of missing
        #: ones is filtered again and counted), and tiles served from the cache.
        self.computed = 0
        self.hits = 0
        self._tiles: OrderedDict[tuple[int, ...], tuple[np.ndarray, np.ndarray]] = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()

    def __repr__(self) -> str:
        g = "auto" if self.gamma is None and self.method == "frangi" else f"{self.gamma:.4g}" if self.gamma else "-"
        v = "auto" if self.vmax is None else f"{self.vmax:.4g}"
        return (f"LazyVesselness(shape={self.shape}, sigmas={[round(float(s), 4) for s in self.sigmas]}, "
                f"gamma={g}, vmax={v}, tiles={len(self._tiles)}, cached={self._bytes / 2**20:.1f} MiB)")  # fmt: skip

    @property
    def radius_limit(self) -> float | None:
        """The radius of the largest scale, where the radius maps clamp (two scales or more)."""
        return self._limit

    @property
    def cached_bytes(self) -> int:
        """Bytes held by the tile cache (at most ``cache_bytes``)."""
        return self._bytes

    def window(self, lo: object, hi: object) -> IsotropicMetric:
        """The cost on the box ``lo <= index < hi`` (origin at ``lo``), with the radius map.

        Tiles not cached are read with the halo and filtered in blocks (the bounding box of
        the missing tiles, split where that reads less: see ``_blocks``).
        """
        a, b = self.check_box(lo, hi)
        # the window's tiles must fit in the cache together (they are assembled from it)
        t0, t1 = (a // self.tile) * self.tile, np.minimum(-(-b // self.tile) * self.tile, self.shape)
        need = int(np.prod(t1 - t0))
        if 12 * need > self.cache_bytes:
            raise ValueError(
                f"cache_bytes: a window of {tuple(int(n) for n in b - a)} voxels needs tiles of {need} voxels, "
                f"{12 * need / 2**20:.0f} MiB, more than the cache's {self.cache_bytes / 2**20:.0f} MiB; put waypoints closer "
                "together, trace with a smaller roi, or give a larger cache_bytes"
            )
        with self._lock:
            response, scale = self._assemble(a, b)
        r = response.astype(np.float64) / (self.vmax or 1.0)  # no vmax yet: every response so far is 0
        np.minimum(r, 1.0, out=r)
        with np.errstate(over="ignore", under="ignore"):
            cost = finish_cost((self.eps + r) ** -self.p)
        origin = self.grid.to_physical(a[None].astype(np.float64))[0]
        radius = RADIUS_FACTOR[self.ndim] * scale
        return IsotropicMetric(cost, spacing=self.spacing, origin=origin).with_radius(radius, limit=self.radius_limit)

    def _tile_range(self, a: np.ndarray, b: np.ndarray) -> list[range]:
        return [range(int(x) // self.tile, (int(y) - 1) // self.tile + 1) for x, y in zip(a, b, strict=True)]

    def _assemble(self, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        keys = list(product(*self._tile_range(a, b)))
        missing = np.array([k for k in keys if k not in self._tiles], dtype=np.int64).reshape(-1, self.ndim)
        fresh: dict[tuple[int, ...], tuple[np.ndarray, np.ndarray]] = {}
        for k0, k1 in self._blocks(missing)[1]:
            fresh.update(self._compute(k0, k1))
        response = np.empty(tuple(b - a), dtype=np.float32)
        scale = np.empty(tuple(b - a), dtype=np.float64)
        for k in keys:
            if k in fresh:
                tile_r, tile_s = fresh[k]
            else:
                tile_r, tile_s = self._tiles[k]
                self._tiles.move_to_end(k)
                self.hits += 1
            t0 = np.asarray(k) * self.tile
            lo, hi = np.maximum(a, t0), np.minimum(b, t0 + np.asarray(tile_r.shape))
            response[box_slices(lo - a, hi - a)] = tile_r[box_slices(lo - t0, hi - t0)]
            scale[box_slices(lo - a, hi - a)] = tile_s[box_slices(lo - t0, hi - t0)]
        for k, v in fresh.items():
            self._store(k, v)
        return response, scale

    def _blocks(self, missing: np.ndarray) -> tuple[float, list[tuple[np.ndarray, np.ndarray]]]:
        """Boxes of tiles ``(k0, k1)`` that cover the ``missing`` tiles, and the voxels their
        filters read (halos included): the bounding box as one block, or cut in two where
        that reads less, so that cached tiles inside it are not filtered again (at the price
        of more halos). The cut peels off a side slab of missing tiles if there is one (a
        ring around cached tiles comes apart in its four sides), else halves the longest
        side."""
        if len(missing) == 0:
            return 0.0, []
        k0, k1 = missing.min(axis=0), missing.max(axis=0) + 1
        whole = self._read_volume(k0, k1)
        if len(missing) == int(np.prod(k1 - k0)):
            return whole, [(k0, k1)]
        cut = self._peel(missing, k0, k1)
        if cut is None:
            axis = int(np.argmax(k1 - k0))
            cut = (missing[:, axis] < (k0[axis] + k1[axis]) // 2) if k1[axis] - k0[axis] > 1 else None
        if cut is None:
            return whole, [(k0, k1)]
        low, high = self._blocks(missing[cut]), self._blocks(missing[~cut])
        if low[0] + high[0] < whole:
            return low[0] + high[0], low[1] + high[1]
        return whole, [(k0, k1)]

    def _peel(self, missing: np.ndarray, k0: np.ndarray, k1: np.ndarray) -> np.ndarray | None:
        """The tiles of a side slab of the box ``k0 <= k < k1`` whose tiles all miss, as a
        mask of ``missing``, or None."""
        for axis in range(self.ndim):
            others = int(np.prod(np.delete(k1 - k0, axis)))
            for side in (k0[axis], k1[axis] - 1):
                on = missing[:, axis] == side
                if int(on.sum()) == others:
                    return on
        return None

    def _read_volume(self, k0: np.ndarray, k1: np.ndarray) -> float:
        """Voxels a filter of the tiles ``k0 <= k < k1`` reads (the halo included)."""
        shape = np.asarray(self.shape)
        t0, t1 = k0 * self.tile, np.minimum(k1 * self.tile, shape)
        return float(np.prod(np.minimum(t1 + self.halo, shape) - np.maximum(t0 - self.halo, 0)))

    def _filter(self, t0: np.ndarray, t1: np.ndarray, gamma: float | None) -> tuple[np.ndarray, np.ndarray, float | None]:
        """The response and scale of the box ``t0 <= index < t1``, read with the halo (so
        equal to the whole volume's filter there), and the gamma used (None: no structure)."""
        shape = np.asarray(self.shape)
        r0, r1 = np.maximum(t0 - self.halo, 0), np.minimum(t1 + self.halo, shape)
        block, _ = as_image(np.asarray(self.image[box_slices(r0, r1)]), self.spacing, dtype=np.float32)
        inner = box_slices(t0 - r0, t1 - r0)
        if not self.bright:
            block = np.ascontiguousarray(-block)
        if float(block.min()) == float(block.max()):  # no structure: no round-off responses
            return np.zeros(tuple(t1 - t0), np.float32), np.zeros(tuple(t1 - t0)), None
        best, sc, g = vesselness_maps(block, self.sigmas, self.spacing, self.method, self.alpha, self.beta, gamma, None)
        return best.reshape(block.shape)[inner], sc.reshape(block.shape)[inner], g

    def _compute(self, k0: np.ndarray, k1: np.ndarray) -> dict[tuple[int, ...], tuple[np.ndarray, np.ndarray]]:
        """Filter the tiles k0 <= k < k1 in one block read with the halo."""
        t0, t1 = k0 * self.tile, np.minimum(k1 * self.tile, np.asarray(self.shape))
        best, sc, g = self._filter(t0, t1, self.gamma)
        if self.gamma is None and self.method == "frangi" and g is not None:
            self.gamma = g  # the first block's: fixed from now on
        if self.vmax is None and float(best.max()) > 0:  # the first box that responds fixes it
            self.vmax = float(best.max())
        self.computed += best.size
        out = {}
        for k in product(*(range(int(x), int(y)) for x, y in zip(k0, k1, strict=True))):
            lo = np.asarray(k) * self.tile - t0
            hi = np.minimum(lo + self.tile, t1 - t0)
            out[k] = (best[box_slices(lo, hi)].copy(), sc[box_slices(lo, hi)].copy())
        return out

    def calibrate(self, samples: int = 8, size: int = 64) -> tuple[float | None, float | None]:
        """Fix ``gamma`` and ``vmax`` from sample boxes spread over the volume.

        The boxes (``size`` voxels per side, clipped to the volume) are centred on the points
        of a Halton sequence over the volume, in order, keeping the first ``samples`` whose
        voxels are not all equal (an unwritten zarr chunk, a blank margin: cheap to read and
        skipped), out of at most ``64 * samples``: the same boxes whatever is traced, so the
        costs no longer depend on which box is read first. ``gamma`` (Frangi) is half the
        largest Hessian norm over the boxes (as the whole-volume filter takes it over the
        volume), then ``vmax`` the largest response with that gamma; a value given to the
        constructor is kept. The boxes are kept in :attr:`calibration_boxes`; the tile cache
        is emptied (its tiles were normalised with the former values).

        Parameters
        ----------
        samples : int
            Boxes with structure to use (``>= 1``).
        size : int
            Their side in voxels (``>= 8``).

        Returns
        -------
        (float or None, float or None)
            ``(gamma, vmax)`` now in use (gamma None for Sato; both None if no box has
            structure or responds, which leaves them to the first box that does): pass them to
            a later :class:`LazyVesselness` of the same volume for the same costs.

        Examples
        --------
        >>> z, y, x = np.mgrid[:40, :48, :200]
        >>> vol = np.exp(-((y - 24.0) ** 2 + (z - 20.0) ** 2) / 8.0)
        >>> gamma, vmax = LazyVesselness(vol, sigmas=[1, 2]).calibrate(samples=4, size=16)
        >>> gamma > 0 and vmax > 0
        True
        """
        boxes = self._sample_boxes(as_int("samples", samples, low=1), as_int("size", size, low=8))
        with self._lock:
            gamma = self.gamma if self._given[0] else None
            if gamma is None and self.method == "frangi":
                gs = [g for g in (self._filter(a, b, None)[2] for a, b in boxes) if g is not None]
                gamma = max(gs) if gs else None
            vmax = self.vmax if self._given[1] else None
            if vmax is None and boxes and (gamma is not None or self.method == "sato"):
                top = max(float(self._filter(a, b, gamma)[0].max()) for a, b in boxes)
                vmax = top if top > 0 else None
            self.gamma, self.vmax = gamma, vmax
            self.calibration_boxes = [(tuple(int(v) for v in a), tuple(int(v) for v in b)) for a, b in boxes]
            self._tiles.clear()
            self._bytes = 0
        return self.gamma, self.vmax

    def _sample_boxes(self, samples: int, size: int) -> list[tuple[np.ndarray, np.ndarray]]:
        """The first ``samples`` boxes of side ``size`` centred on the Halton sequence whose
        voxels are not all equal, out of ``64 * samples`` tried."""
        shape = np.asarray(self.shape)
        side = np.minimum(size, shape)
        boxes: list[tuple[np.ndarray, np.ndarray]] = []
        for t in range(1, 64 * samples + 1):
            lo = np.clip((_halton(t, self.ndim) * shape).astype(np.int64) - side // 2, 0, shape - side)
            block = np.asarray(self.image[box_slices(lo, lo + side)])
            if float(block.min()) != float(block.max()):
                boxes.append((lo, lo + side))
                if len(boxes) == samples:
                    break
        return boxes

    def _store(self, key: tuple[int, ...], value: tuple[np.ndarray, np.ndarray]) -> None:
        if key in self._tiles:
            return
        self._tiles[key] = value
        self._bytes += value[0].nbytes + value[1].nbytes
        while self._bytes > self.cache_bytes and len(self._tiles) > 1:
            _, (r, s) = self._tiles.popitem(last=False)
            self._bytes -= r.nbytes + s.nbytes
