"""Chunked volumes read lazily: zarr arrays and OME-Zarr images (NGFF 0.4 and 0.5).

:func:`open_zarr` opens the store and returns the zarr array itself with its spacing and
origin (:func:`geodesia.io.read_image` wraps them in an :class:`~geodesia.io.Image`):
nothing is read until a box of it is sliced (by :class:`~geodesia.metrics.LazyVesselness`,
for instance). :func:`write_zarr` writes an
array or a generator of blocks as OME-Zarr with its spacing and origin, chunk by chunk.

OME-Zarr's axes are ``(t, c, z, y, x)`` or a subset: a time or channel axis must have
length 1 (it is dropped); the spatial scale and translation of the first (full resolution)
dataset give ``spacing`` and ``origin``. A plain zarr array takes ``spacing`` / ``origin``
from its attributes when present (1 and 0 otherwise).
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

import numpy as np

__all__ = ["is_chunked_array", "is_zarr", "open_tiff", "open_zarr", "write_zarr"]

_MARKERS = ("zarr.json", ".zarray", ".zgroup")


def is_chunked_array(arr: object) -> bool:
    """Whether ``arr`` is a zarr or dask array (or this module's view of one): sliced on
    demand, never to be converted whole by accident.

    Examples
    --------
    >>> import numpy as np
    >>> is_chunked_array(np.zeros(3))
    False
    """
    mod = type(arr).__module__.split(".")[0]
    return (mod in ("zarr", "dask") or isinstance(arr, _Squeezed)) and all(
        hasattr(arr, a) for a in ("shape", "dtype", "__getitem__")
    )


def is_zarr(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a zarr store on disk (a folder with zarr metadata).

    Examples
    --------
    >>> is_zarr("no-such.zarr")
    False
    """
    p = Path(path)
    return p.is_dir() and any((p / m).exists() for m in _MARKERS)


def _zarr():  # type: ignore[no-untyped-def]
    try:
        import zarr
    except ImportError:
        raise ImportError("zarr: reading .zarr stores needs zarr (pip install 'geodesia[lazy]')") from None
    return zarr


def _multiscales(attrs: dict) -> list | None:
    ms = attrs.get("ome", {}).get("multiscales") if isinstance(attrs.get("ome"), dict) else None
    return ms if ms is not None else attrs.get("multiscales")


def open_zarr(path: str | os.PathLike[str]) -> tuple[object, tuple[float, ...] | None, tuple[float, ...] | None]:
    """Open a zarr array or an OME-Zarr image lazily, with its spacing and origin.

    Parameters
    ----------
    path : path-like
        The store's folder (``.zarr``).

    Returns
    -------
    array, spacing, origin
        The zarr array (sliced on demand, never read whole here; time / channel axes of
        length 1 dropped), and the spacing and origin (None where the store gives none).

    Raises
    ------
    ValueError
        Not a 2-D or 3-D array (after dropping time / channel axes of length 1), an
        OME-Zarr group without ``multiscales``, or a store zarr cannot open.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "v.zarr")
    >>> write_zarr(f, np.zeros((4, 5, 6), np.uint8), spacing=(3.0, 1.0, 0.5))
    >>> arr, spacing, origin = open_zarr(f)
    >>> type(arr).__name__, arr.shape, spacing, origin
    ('Array', (4, 5, 6), (3.0, 1.0, 0.5), (0.0, 0.0, 0.0))
    """
    zarr = _zarr()
    p = Path(path)
    try:
        node = zarr.open(str(p), mode="r")
    except Exception as exc:  # noqa: BLE001 - zarr raises many types for bad stores
        raise ValueError(f"{p}: cannot open as zarr ({type(exc).__name__}: {exc})") from None
    attrs = dict(node.attrs)
    if isinstance(node, zarr.Array):
        arr, spacing, origin = node, attrs.get("spacing"), attrs.get("origin")
        names = None
    else:
        ms = _multiscales(attrs)
        if not ms:
            raise ValueError(f"{p}: a zarr group without OME-Zarr 'multiscales' metadata; open the array inside it")
        try:
            first = ms[0]["datasets"][0]
            arr = node[first["path"]]
            names = [_axis_name(a) for a in ms[0].get("axes", [])] or None
            spacing, origin = _transforms(first.get("coordinateTransformations", []))
            top, shift = _transforms(ms[0].get("coordinateTransformations", []))  # the multiscale level's, applied after
        except (KeyError, IndexError, TypeError, AttributeError, ValueError) as exc:
            raise ValueError(f"{p}: malformed OME-Zarr 'multiscales' metadata ({type(exc).__name__}: {exc})") from None
        if top is not None:
            spacing = [a * b for a, b in zip(spacing or [1.0] * len(top), top, strict=False)]
            origin = None if origin is None else [a * b for a, b in zip(origin, top, strict=False)]
        if shift is not None:
            origin = [a + b for a, b in zip(origin or [0.0] * len(shift), shift, strict=False)]
    names = names or [None] * arr.ndim
    if len(names) != arr.ndim:
        raise ValueError(f"{p}: {len(names)} axes in the metadata for an array of {arr.ndim} dimensions")
    keep = [i for i, n in enumerate(names) if n not in ("t", "c")]
    for i in set(range(arr.ndim)) - set(keep):
        if arr.shape[i] != 1:
            raise ValueError(f"{p}: axis {names[i]!r} has length {arr.shape[i]}; geodesia reads one time point and channel")
    if len(keep) not in (2, 3):
        raise ValueError(f"{p}: expected a 2-D image or a 3-D volume, got spatial shape {tuple(arr.shape[i] for i in keep)}")
    if len(keep) != arr.ndim:
        arr = _Squeezed(arr, keep)
    return arr, _spatial(p, "spacing", spacing, keep, len(names)), _spatial(p, "origin", origin, keep, len(names))


def open_tiff(path: str | os.PathLike[str]) -> object:
    """A TIFF file (a stack, ImageJ or OME) as a chunked array, unread: tifffile's zarr view
    of its pages, strips or tiles, decoded only where a box of it is sliced; length-1 axes
    are dropped. Spacing is read by :func:`geodesia.io.read_image` (``lazy=True``).

    Examples
    --------
    >>> import numpy as np, tifffile, tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "s.tif")
    >>> tifffile.imwrite(f, np.arange(2 * 3 * 4, dtype=np.uint8).reshape(2, 3, 4))
    >>> a = open_tiff(f)
    >>> a.shape, a[1:, :1, 2:].tolist()
    ((2, 3, 4), [[[14, 15]]])
    """
    import tifffile

    zarr = _zarr()
    p = Path(path)
    try:
        arr = zarr.open(tifffile.imread(p, aszarr=True), mode="r")
    except Exception as exc:  # noqa: BLE001 - tifffile and zarr raise many types for bad files
        raise ValueError(f"{p}: cannot open as a chunked TIFF ({type(exc).__name__}: {exc})") from None
    if not isinstance(arr, zarr.Array):  # a pyramid: the full resolution level
        arr = arr["0"]
    keep = [i for i, n in enumerate(arr.shape) if n != 1]
    if len(keep) not in (2, 3):
        raise ValueError(f"{p}: expected a 2-D image or a 3-D volume, got shape {tuple(arr.shape)}")
    return arr if len(keep) == arr.ndim else _Squeezed(arr, keep)


def _axis_name(axis: object) -> str | None:
    """An OME-Zarr axis as ``t``, ``c`` or its name: NGFF gives the kind as its type."""
    if not isinstance(axis, dict):
        return str(axis)
    kind = axis.get("type")
    return "t" if kind == "time" else "c" if kind == "channel" else axis.get("name")


def _transforms(items: list) -> tuple[list | None, list | None]:
    """The scale and translation of an OME-Zarr ``coordinateTransformations`` list."""
    scale = shift = None
    for t in items:
        if t.get("type") == "scale":
            scale = [float(v) for v in t["scale"]]
        elif t.get("type") == "translation":
            shift = [float(v) for v in t["translation"]]
    return scale, shift


def _spatial(p: Path, what: str, values: object, keep: list[int], n: int) -> tuple[float, ...] | None:
    """A per-axis list of the store's metadata cut down to the spatial axes, checked."""
    if values is None:
        return None
    v = [float(x) for x in values]  # type: ignore[union-attr]
    if len(v) == n:
        return tuple(v[i] for i in keep)
    if len(v) == len(keep):
        return tuple(v)
    raise ValueError(f"{p}: {what} has {len(v)} values for {n} axes ({len(keep)} spatial)")


class _Squeezed:
    """A zarr array seen without its length-1 time / channel axes (slicing stays lazy)."""

    def __init__(self, arr: object, keep: list[int]) -> None:
        self._arr, self._keep = arr, keep
        self.shape = tuple(arr.shape[i] for i in keep)  # type: ignore[attr-defined]
        self.dtype = arr.dtype  # type: ignore[attr-defined]
        self.ndim = len(keep)

    def __array__(self, dtype: object = None, copy: object = None) -> np.ndarray:
        return np.asarray(self[tuple(slice(None) for _ in range(self.ndim))], dtype=dtype)

    def __getitem__(self, key: tuple[slice, ...]) -> np.ndarray:
        key = key if isinstance(key, tuple) else (key,)
        if len(key) > self.ndim:
            raise IndexError(f"too many indices: {len(key)} for a {self.ndim}-D array")
        full: list[object] = [0] * len(self._arr.shape)  # type: ignore[attr-defined]
        for i, k in zip(self._keep, list(key) + [slice(None)] * (self.ndim - len(key)), strict=True):
            full[i] = k
        return np.asarray(self._arr[tuple(full)])  # type: ignore[index]


def write_zarr(
    path: str | os.PathLike[str],
    data: np.ndarray | Iterable[tuple[tuple[slice, ...], np.ndarray]],
    *,
    shape: tuple[int, ...] | None = None,
    dtype: object = None,
    chunks: int | tuple[int, ...] = 64,
    spacing: object = None,
    origin: object = None,
) -> None:
    """Write an OME-Zarr image (NGFF 0.5, one resolution) from an array or from blocks.

    Parameters
    ----------
    path : path-like
        The store's folder (created; an existing one is an error).
    data : ndarray or iterable of (box, block)
        The array, or ``(slices, values)`` pairs written one by one (``shape`` and
        ``dtype`` then required): a volume larger than memory is written chunk by chunk.
        Chunks never written read as 0 and take no space.
    chunks : int or tuple of int
        Chunk side(s) in voxels.
    spacing, origin : optional
        Physical spacing and origin per axis (numpy order).

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "blocks.zarr")
    >>> blocks = [((slice(0, 8), slice(0, 8)), np.ones((8, 8), np.uint8))]
    >>> write_zarr(f, blocks, shape=(64, 64), dtype=np.uint8, chunks=8)
    >>> int(np.asarray(open_zarr(f)[0][:16, :16]).sum())
    64
    """
    zarr = _zarr()
    p = Path(path)
    if p.exists():
        raise ValueError(f"path: {p} exists; remove it or write elsewhere")
    whole = isinstance(data, np.ndarray)
    if whole:
        shape, dtype = data.shape, data.dtype  # type: ignore[union-attr]
    if shape is None or dtype is None:
        raise ValueError("shape, dtype: required when data is an iterable of blocks")
    nd = len(shape)
    if nd not in (2, 3):
        raise ValueError(f"shape: expected a 2-D or 3-D image, got {shape}")
    sp = [1.0] * nd if spacing is None else [float(s) for s in np.broadcast_to(np.asarray(spacing, float), (nd,))]
    og = [0.0] * nd if origin is None else [float(o) for o in np.asarray(origin, float)]
    group = zarr.open_group(str(p), mode="w-")
    axes = [{"name": n, "type": "space"} for n in ("zyx"[-nd:])]
    transforms = [{"type": "scale", "scale": sp}, {"type": "translation", "translation": og}]
    datasets = [{"path": "0", "coordinateTransformations": transforms}]
    group.attrs["ome"] = {"version": "0.5", "multiscales": [{"axes": axes, "datasets": datasets}]}
    ch = (chunks,) * nd if isinstance(chunks, int) else tuple(chunks)
    arr = group.create_array("0", shape=tuple(shape), chunks=ch, dtype=dtype, fill_value=0)
    if whole:
        arr[...] = data
    else:
        for box, block in data:  # type: ignore[union-attr]
            arr[box] = block
