"""Reader, writers and sample data contributions (npe2). No napari import needed.

* Reader: NIfTI, NRRD, MetaImage, TIFF (ImageJ/OME spacing) and DICOM folders through
  :func:`geodesia.io.read_image`; the spacing becomes the layer ``scale`` and the origin its
  ``translate`` (numpy axis order, as napari's).
* SWC reader: traces back as a ``traces`` Shapes layer (one path per unbranched piece,
  editable with napari's shape tools) and a ``nodes`` Points layer (where pieces start and
  end), in physical units.
* Writers: traces (a Shapes layer of paths) to SWC in physical units with radii, and
  Labels layers to NIfTI/NRRD/MHA/TIFF with their spacing. The SWC nodes are the vertices
  of the Shapes layer, whichever way it is saved (File > Save or the tracing widget's
  *Save SWC*): one representation, the one on screen.
* Sample data: the bundled 3D vessel tree (1.5 x 1 x 1 mm voxels) and a 2D vessel image.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

import geodesia as geo
from geodesia.data import load_sample, load_vessel_tree

from ._display import OTHER, display_sizes

__all__ = [
    "get_reader",
    "get_swc_reader",
    "read_layers",
    "read_swc_layers",
    "shapes_to_paths",
    "swc_pieces",
    "vessel_tree_3d",
    "vessels_2d",
    "write_labels",
    "write_swc",
]

LayerData = tuple[Any, dict[str, Any], str]
_SUFFIXES = (".nii", ".nii.gz", ".nrrd", ".nhdr", ".mha", ".mhd", ".dcm", ".tif", ".tiff")


def _suffix(path: Path) -> str:
    name = path.name.lower()
    return ".nii.gz" if name.endswith(".nii.gz") else path.suffix.lower()


def _is_dicom_folder(path: Path) -> bool:
    try:
        import SimpleITK as sitk
    except ImportError:  # pragma: no cover - SimpleITK is optional for geodesia
        return False
    return bool(sitk.ImageSeriesReader.GetGDCMSeriesIDs(str(path)))


def get_reader(path: str | Sequence[str]) -> Callable[[str | Sequence[str]], list[LayerData]] | None:
    """The reader for ``path`` if geodesia reads it (napari's reader hook), else None.

    Examples
    --------
    >>> get_reader("scan.nii.gz") is read_layers, get_reader("notes.txt")
    (True, None)
    """
    paths = [path] if isinstance(path, str | os.PathLike) else list(path)
    for p in map(Path, paths):
        if p.is_dir():
            if not _is_dicom_folder(p):
                return None
        elif _suffix(p) not in _SUFFIXES:
            return None
    return read_layers


def read_layers(path: str | Sequence[str]) -> list[LayerData]:
    """Read images and volumes as napari Image layer data, with spacing as ``scale``.

    The direction cosines are not applied (napari layers are drawn axis-aligned here);
    they are kept in ``metadata["direction"]`` with the spacing and origin.
    """
    paths = [path] if isinstance(path, str | os.PathLike) else list(path)
    out: list[LayerData] = []
    for p in map(Path, paths):
        im = geo.io.read_image(p)
        name = p.name[: -len(_suffix(p))] if p.is_file() and _suffix(p) else p.name
        meta = {
            "name": name,
            "scale": im.spacing,
            "translate": im.origin,
            "rgb": im.array.ndim == im.ndim + 1,
            "metadata": {"spacing": im.spacing, "origin": im.origin, "direction": im.direction.tolist(), "path": str(p)},
        }
        out.append((im.array, meta, "image"))
    return out


def get_swc_reader(path: str | Sequence[str]) -> Callable[[str | Sequence[str]], list[LayerData]] | None:
    """The SWC reader for ``path`` (napari's reader hook): :func:`read_swc_layers` for
    ``.swc`` files, else None.

    Examples
    --------
    >>> get_swc_reader("traces.swc") is read_swc_layers, get_swc_reader("scan.nii.gz")
    (True, None)
    """
    paths = [path] if isinstance(path, str | os.PathLike) else list(path)
    ok = bool(paths) and all(Path(p).suffix.lower() == ".swc" and not Path(p).is_dir() for p in paths)
    return read_swc_layers if ok else None


def swc_pieces(table: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray], int]:
    """Split an SWC table (:func:`geodesia.io.read_swc`) into unbranched pieces.

    A piece runs over consecutive rows whose parent is the row before; a root, or a node
    whose parent is another row (a branch), starts a new one. The branch point itself is not
    repeated in the branch, so that writing the pieces back gives the same nodes.

    Parameters
    ----------
    table : ndarray, shape (n, 7)
        Rows ``id, type, x, y, z, radius, parent``, parents before children.

    Returns
    -------
    points : list of ndarray, shape (k, ndim)
        Physical coordinates in numpy axis order: (z, y, x), or (y, x) when every ``z`` is 0
        (how geodesia writes 2D traces).
    radii : list of ndarray, shape (k,)
    ndim : int
        2 or 3.

    Examples
    --------
    >>> t = np.array([[1, 3, 0, 0, 0, 1, -1], [2, 3, 1, 0, 0, 1, 1], [3, 3, 2, 0, 0, 1, 2], [4, 3, 1, 1, 0, 2, 2]])
    >>> pts, radii, ndim = swc_pieces(t)
    >>> [p.tolist() for p in pts], ndim
    ([[[0.0, 0.0], [0.0, 1.0], [0.0, 2.0]], [[1.0, 1.0]]], 2)
    """
    t = np.asarray(table, dtype=float).reshape(-1, 7)
    if len(t) == 0:
        raise ValueError("SWC: the file has no node")
    ndim = 2 if np.all(t[:, 4] == 0) else 3
    coords = t[:, [3, 2]] if ndim == 2 else t[:, [4, 3, 2]]
    starts = np.flatnonzero((t[:, 6] == -1) | np.r_[True, t[1:, 6] != t[:-1, 0]])
    bounds = [*starts.tolist(), len(t)]
    pieces = list(itertools.pairwise(bounds))
    return [coords[a:b] for a, b in pieces], [t[a:b, 5] for a, b in pieces], ndim


def read_swc_layers(path: str | Sequence[str]) -> list[LayerData]:
    """Read SWC files as a ``traces`` Shapes layer and a ``nodes`` Points layer each.

    The layers hold physical coordinates (``scale`` 1, numpy axis order), so they lie over
    images opened with their spacing. Radii go to ``metadata["geodesia"]["radii"]``: saving
    the Shapes layer as SWC (File > Save) writes the same nodes and radii back. Pieces of a
    single node (a soma alone) have no path: they are only in the nodes layer. Marker and
    line sizes are fractions of the traces' extent (:func:`~napari_geodesia._display.display_sizes`).

    Parameters
    ----------
    path : str or sequence of str
        One or more ``.swc`` files.

    Returns
    -------
    list of (data, attributes, layer type)
        Per file: ``traces: <name>`` (``"shapes"``, one path per unbranched piece, see
        :func:`swc_pieces`) and ``nodes: <name>`` (``"points"``, the ends of the pieces).

    Raises
    ------
    ValueError
        A malformed file (from :func:`geodesia.io.read_swc`, with the line) or one without nodes.
    """
    paths = [path] if isinstance(path, str | os.PathLike) else list(path)
    out: list[LayerData] = []
    for p in map(Path, paths):
        pts, radii, ndim = swc_pieces(geo.io.read_swc(p))
        keep = [k for k, x in enumerate(pts) if len(x) >= 2]
        nodes = np.concatenate([x[[0, -1]] for x in pts])
        every = np.concatenate(pts)
        extent = np.ptp(every, axis=0)
        marker, line = display_sizes(np.where(extent > 0, extent, 1.0), (1.0,) * ndim)
        meta = {"geodesia": {"radii": [radii[k].tolist() for k in keep], "trace_ids": keep, "path": str(p)}}
        name = p.name[: -len(".swc")] if p.name.lower().endswith(".swc") else p.stem
        shapes = {"name": f"traces: {name}", "ndim": ndim, "shape_type": "path", "edge_color": OTHER, "edge_width": line, "metadata": meta}
        out.append(([pts[k] for k in keep], shapes, "shapes"))
        out.append((np.unique(nodes, axis=0), {"name": f"nodes: {name}", "size": marker, "face_color": OTHER}, "points"))
    return out


def _geometry(attributes: dict[str, Any], ndim: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    scale = tuple(float(s) for s in attributes.get("scale", (1.0,) * ndim))[-ndim:]
    translate = tuple(float(t) for t in attributes.get("translate", (0.0,) * ndim))[-ndim:]
    return scale, translate


def shapes_to_paths(data: Sequence[np.ndarray], attributes: dict[str, Any]) -> list[geo.Path]:
    """Paths (geodesia) from a Shapes layer's data (index coordinates) and attributes.

    Radii come from ``metadata["geodesia"]["radii"]`` (written by the tracing widget) when
    they match the vertices.
    """
    shapes = [np.asarray(s, dtype=float) for s in data]
    if not shapes:
        raise ValueError("traces: the Shapes layer has no shape to write")
    nd = shapes[0].shape[1]
    scale, translate = _geometry(attributes, nd)
    info = (attributes.get("metadata") or {}).get("geodesia", {})
    extent = np.max(np.concatenate(shapes), axis=0)
    shape = tuple(info.get("shape") or np.maximum(np.ceil(extent).astype(int) + 1, 1).tolist())  # a grid to hold them
    grid = geo.Grid(tuple(int(n) for n in shape), scale, translate)
    radii = info.get("radii") or []
    paths = []
    for k, pts in enumerate(shapes):
        r = radii[k] if k < len(radii) else None
        r = None if r is None or len(r) != len(pts) else np.asarray(r, dtype=float)
        paths.append(geo.Path(pts, grid, float("nan"), r, np.array([0, len(pts) - 1])))
    return paths


def write_swc(path: str, data: Any, attributes: dict[str, Any]) -> list[str]:
    """Write a Shapes layer of traces to SWC (napari single-layer writer)."""
    geo.io.write_swc(path, shapes_to_paths(data, attributes))
    return [path]


def write_labels(path: str, data: Any, attributes: dict[str, Any]) -> list[str]:
    """Write a Labels layer with its scale as spacing and translate as origin."""
    arr = np.asarray(data)
    scale, translate = _geometry(attributes, arr.ndim)
    small = arr.size == 0 or (arr.min() >= np.iinfo(np.int32).min and arr.max() <= np.iinfo(np.int32).max)
    if arr.dtype in (np.int64, np.uint64) and small:
        arr = arr.astype(np.int32)  # NIfTI/ITK readers handle int32 everywhere
    geo.io.write_image(path, arr, spacing=scale, origin=translate)
    return [path]


def vessel_tree_3d() -> list[LayerData]:
    """The bundled synthetic vessel tree, 64 x 96 x 96 voxels of 1.5 x 1 x 1 mm."""
    tree = load_vessel_tree()
    return [(tree.image, {"name": "vessel tree (3D)", "scale": tree.spacing, "colormap": "gray"}, "image")]


def vessels_2d() -> list[LayerData]:
    """A 256 x 256 image of curved bright vessels."""
    return [(load_sample("vessels2d"), {"name": "vessels (2D)", "colormap": "gray"}, "image")]
