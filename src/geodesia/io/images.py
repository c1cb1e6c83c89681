"""Images and volumes with their physical geometry: PNG/JPEG, TIFF (ImageJ and OME
spacing), NIfTI, NRRD, MetaImage and DICOM series.

Everything is in numpy axis order: ``array[z, y, x]``, and ``spacing``, ``origin`` and
the ``direction`` matrix in the same order. A voxel at index ``i`` lies at the physical
point ``origin + direction @ (i * spacing)``. SimpleITK stores (x, y, z) and this module
converts once, here. Physical space is ITK's (LPS for medical volumes: NIfTI files, which
are RAS, are converted by ITK on reading and back on writing).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..grid.domain import Grid
from ._atomic import atomic_path
from .chunked import is_chunked_array, is_zarr, open_tiff, open_zarr
from .integrity import check_dicom_slices, check_metaimage_size, check_nifti_size, check_tiff_pages, tiff_errors

__all__ = ["Image", "image_suffix", "read_image", "write_image"]

_ITK_SUFFIXES = (".nii", ".nii.gz", ".nrrd", ".nhdr", ".mha", ".mhd", ".dcm")
_PIL_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".gif", ".pgm", ".ppm")
_TIFF_SUFFIXES = (".tif", ".tiff")


@dataclass(frozen=True, eq=False, repr=False)
class Image:
    """An array with its physical geometry (numpy axis order).

    Attributes
    ----------
    array : ndarray or chunked array
        Samples, ``(y, x)`` or ``(z, y, x)``; colour images keep a trailing channel axis.
        A chunked array (zarr, dask: :func:`~geodesia.io.chunked.open_zarr`) is kept as it
        is, unread.
    spacing, origin : tuple of float
        Per spatial axis.
    direction : ndarray, shape (ndim, ndim)
        Columns: the physical direction of each index axis (identity for plain images).

    Examples
    --------
    >>> import numpy as np
    >>> im = Image(np.zeros((4, 5)), spacing=(2.0, 0.5))
    >>> im.to_physical([[1, 2]]).tolist()
    [[2.0, 1.0]]
    >>> im
    Image(shape=(4, 5), dtype=float64, spacing=(2, 0.5), origin=(0, 0))
    """

    array: np.ndarray
    spacing: tuple[float, ...] = ()
    origin: tuple[float, ...] = ()
    direction: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    def __post_init__(self) -> None:
        arr = self.array if is_chunked_array(self.array) else np.asarray(self.array)
        nd = len(self.spacing) if self.spacing and arr.ndim in (len(self.spacing), len(self.spacing) + 1) else _spatial_ndim(arr)
        spacing = tuple(float(s) for s in (self.spacing or (1.0,) * nd))
        origin = tuple(float(o) for o in (self.origin or (0.0,) * nd))
        direction = np.eye(nd) if np.size(self.direction) == 0 else np.asarray(self.direction, dtype=float)
        if len(spacing) != nd or not all(np.isfinite(s) and s > 0 for s in spacing):
            raise ValueError(f"spacing: expected {nd} positive values, got {self.spacing!r}")
        if len(origin) != nd or not all(np.isfinite(origin)):
            raise ValueError(f"origin: expected {nd} finite values, got {self.origin!r}")
        if direction.shape != (nd, nd) or not np.all(np.isfinite(direction)):
            raise ValueError(f"direction: expected a finite {nd} x {nd} matrix, got shape {direction.shape}")
        object.__setattr__(self, "array", arr)
        object.__setattr__(self, "spacing", spacing)
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "direction", direction)

    def __repr__(self) -> str:
        rotated = "" if np.array_equal(self.direction, np.eye(self.ndim)) else ", rotated"
        channels = f", channels={self.array.shape[-1]}" if self.array.ndim > self.ndim else ""
        spacing = ", ".join(f"{v:.6g}" for v in self.spacing)
        origin = ", ".join(f"{v:.6g}" for v in self.origin)
        return f"Image(shape={self.shape}{channels}, dtype={self.array.dtype}, spacing=({spacing}), origin=({origin}){rotated})"

    @property
    def chunked(self) -> bool:
        """Whether ``array`` is a chunked array (zarr, dask) read on demand."""
        return not isinstance(self.array, np.ndarray)

    @property
    def ndim(self) -> int:
        """Number of spatial axes."""
        return len(self.spacing)

    @property
    def shape(self) -> tuple[int, ...]:
        """Spatial shape."""
        return self.array.shape[: self.ndim]

    @property
    def grid(self) -> Grid:
        """The :class:`~geodesia.Grid`: shape, spacing, origin and direction."""
        return Grid(self.shape, self.spacing, self.origin, self.direction)

    def to_physical(self, points: object) -> np.ndarray:
        """Index coordinates (n, ndim) -> physical points, direction included."""
        return self.grid.to_physical(np.atleast_2d(np.asarray(points, dtype=np.float64)))

    def to_index(self, points: object) -> np.ndarray:
        """Physical points (n, ndim) -> index coordinates."""
        return self.grid.to_index(np.atleast_2d(np.asarray(points, dtype=np.float64)))


def _spatial_ndim(arr: np.ndarray) -> int:
    if arr.ndim == 3 and arr.shape[-1] in (3, 4) and arr.dtype == np.uint8:
        return 2  # an RGB(A) picture
    if arr.ndim in (2, 3):
        return arr.ndim
    raise ValueError(f"image: expected a 2D image or a 3D volume, got an array of shape {arr.shape}")


def image_suffix(path: Path) -> str:
    """The file suffix that names the format (``.nii.gz`` kept whole), lower case.

    Parameters
    ----------
    path : pathlib.Path

    Returns
    -------
    str

    Examples
    --------
    >>> from pathlib import Path
    >>> from geodesia.io import image_suffix
    >>> image_suffix(Path("scan.NII.GZ")), image_suffix(Path("stack.tif"))
    ('.nii.gz', '.tif')
    """
    name = path.name.lower()
    return ".nii.gz" if name.endswith(".nii.gz") else path.suffix.lower()


def read_image(path: str | os.PathLike[str], *, lazy: bool = False) -> Image:
    """Read an image or volume with its spacing, origin and direction.

    Parameters
    ----------
    path : path-like
        A file (``.png``, ``.jpg``, ``.tif``/``.tiff`` (ImageJ or OME spacing), ``.nii``,
        ``.nii.gz``, ``.nrrd``, ``.mha``, ``.mhd``, ``.dcm``), a folder holding one
        DICOM series, or a zarr / OME-Zarr store (read lazily: the image's ``array`` is
        the zarr array, :mod:`geodesia.io.chunked`).
    lazy : bool
        Also open a TIFF lazily (:func:`~geodesia.io.chunked.open_tiff`: pages or tiles
        decoded where a box is sliced), for stacks larger than memory; needs zarr.

    Returns
    -------
    Image

    Raises
    ------
    FileNotFoundError
        The path does not exist.
    ValueError
        Unknown format, a corrupt or unreadable file (the message names it), or data that
        is neither 2D nor 3D (for example a 4D time series).
    ImportError
        A compressed TIFF whose codec needs ``imagecodecs``, which is not installed.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "v.nii.gz")
    >>> write_image(f, np.zeros((4, 5, 6), np.float32), spacing=(3.0, 1.0, 0.5))
    >>> read_image(f).spacing
    (3.0, 1.0, 0.5)
    """
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"{p}: no such file or folder")
    try:
        if p.is_dir():
            if is_zarr(p):
                arr, spacing, origin = open_zarr(p)
                return Image(arr, spacing or (), origin or ())
            return _read_dicom_series(p)
        suffix = image_suffix(p)
        if suffix in _TIFF_SUFFIXES:
            return _read_tiff_lazy(p) if lazy else _read_tiff(p)
        if suffix in _PIL_SUFFIXES:
            return _read_pil(p)
        if suffix in _ITK_SUFFIXES:
            return _read_itk(p)
    except (FileNotFoundError, ImportError):
        raise
    except ValueError as exc:  # ours name the file; tifffile's ("failed to read 2880 bytes, got 1927") do not
        if str(exc).startswith(str(p)):
            raise
        raise ValueError(f"{p}: cannot read ({type(exc).__name__}: {str(exc).strip() or 'corrupt file'})") from None
    except Exception as exc:  # noqa: BLE001 - readers raise many types for corrupt files
        raise ValueError(f"{p}: cannot read ({type(exc).__name__}: {_reason(str(exc))})") from None
    raise ValueError(f"{p}: unknown image format {suffix!r} (known: {', '.join(_PIL_SUFFIXES + _TIFF_SUFFIXES + _ITK_SUFFIXES)}, or a DICOM folder)")


def _reason(msg: str) -> str:
    """The line of a reader's message that says what is wrong: ITK's start with the source
    file and line ("Exception thrown in ...cxx:935:"), its reason comes last."""
    lines = [ln.strip() for ln in msg.strip().splitlines() if ln.strip()]
    if not lines:
        return "corrupt file"
    if "ITK ERROR" not in msg:
        return lines[0]
    nrrd = [ln for ln in lines if ln.startswith("[nrrd]")]
    if nrrd:
        return nrrd[-1].removeprefix("[nrrd]").strip()
    error = next(ln for ln in lines if "ITK ERROR" in ln)
    return re.sub(r"^ITK ERROR: \w+\(0x[0-9a-f]+\): ", "", error)


def _from_sitk(img) -> Image:
    import SimpleITK as sitk

    arr = sitk.GetArrayFromImage(img)
    nd = img.GetDimension()
    if nd not in (2, 3):
        raise ValueError(f"image has {nd} dimensions; geodesia works on 2D images and 3D volumes")
    if img.GetNumberOfComponentsPerPixel() > 1 and nd == 3:
        raise ValueError("image: multi-component (vector) volumes are not supported")
    d = np.asarray(img.GetDirection(), dtype=float).reshape(nd, nd)[::-1, ::-1]
    return Image(arr, tuple(img.GetSpacing())[::-1], tuple(img.GetOrigin())[::-1], d)


def _read_itk(p: Path) -> Image:
    import SimpleITK as sitk

    if image_suffix(p) in (".nii", ".nii.gz"):
        check_nifti_size(p)  # ITK zero-fills what a truncated file lacks
    elif image_suffix(p) in (".mha", ".mhd"):
        check_metaimage_size(p)  # ITK fails, but names no size and prints MetaIO's complaint
    reader = sitk.ImageFileReader()
    reader.SetFileName(str(p))
    reader.ReadImageInformation()
    nd = reader.GetDimension()
    size = reader.GetSize()
    if nd == 4 and size[3] == 1:
        img = sitk.ReadImage(str(p))[:, :, :, 0]
    elif nd not in (2, 3):
        raise ValueError(f"{p}: the image has {nd} dimensions {size}; geodesia needs a 2D image or a 3D volume")
    else:
        img = reader.Execute()
    return _from_sitk(img)


def _read_dicom_series(p: Path) -> Image:
    import SimpleITK as sitk

    shown = sitk.ProcessObject.GetGlobalWarningDisplay()
    sitk.ProcessObject.SetGlobalWarningDisplay(False)  # ITK warns "No Series were found" before our error
    try:
        ids = sitk.ImageSeriesReader.GetGDCMSeriesIDs(str(p))
    finally:
        sitk.ProcessObject.SetGlobalWarningDisplay(shown)
    if not ids:
        raise ValueError(f"{p}: a folder, but no DICOM series in it")
    if len(ids) > 1:
        raise ValueError(f"{p}: {len(ids)} DICOM series in the folder; give a folder with one")
    files = sitk.ImageSeriesReader.GetGDCMSeriesFileNames(str(p), ids[0])
    check_dicom_slices(p, list(files))  # ITK stacks the slices it could read, at a spacing from the ends
    reader = sitk.ImageSeriesReader()
    reader.SetFileNames(files)
    return _from_sitk(reader.Execute())


def _read_pil(p: Path) -> Image:
    from PIL import Image as PILImage

    with PILImage.open(p) as im:
        im.load()
        arr = np.asarray(im.convert("L") if im.mode in ("P", "LA", "I;16") else im)
    return Image(arr)


def _read_tiff(p: Path) -> Image:
    import tifffile

    with tiff_errors(p), tifffile.TiffFile(p) as tf:  # tifffile logs a broken page link and reads on
        try:
            arr = tf.asarray()
        except ValueError as exc:  # tifffile: "<COMPRESSION.LZW: 5> requires the 'imagecodecs' package"
            if "imagecodecs" not in str(exc):
                raise
            raise ImportError(f"{p}: {tf.pages[0].compression.name} compressed TIFF; reading it needs imagecodecs "
                              "(pip install imagecodecs)") from None
        check_tiff_pages(p, tf, arr)
        spacing = _tiff_spacing(tf, arr)
    arr = np.squeeze(arr)
    return Image(arr, _fit_spacing(spacing, _spatial_ndim(arr)))


def _read_tiff_lazy(p: Path) -> Image:
    import tifffile

    arr = open_tiff(p)
    with tiff_errors(p), tifffile.TiffFile(p) as tf:  # the tags only
        if tf.pages[0].samplesperpixel > 1:
            raise ValueError(f"{p}: a colour TIFF ({tf.pages[0].samplesperpixel} samples per pixel) is not read lazily; "
                             "read it whole, or save one channel")  # fmt: skip
        spacing = _tiff_spacing(tf, np.broadcast_to(np.zeros((), arr.dtype), arr.shape))
    return Image(arr, _fit_spacing(spacing, len(arr.shape)))


def _fit_spacing(spacing: tuple[float, ...], nd: int) -> tuple[float, ...]:
    """A TIFF's spacing for ``nd`` spatial axes: its last ``nd`` values, or 1 in front."""
    if len(spacing) == nd:
        return spacing
    return spacing[-nd:] if len(spacing) > nd else (1.0,) * (nd - len(spacing)) + spacing


def _tiff_spacing(tf, arr: np.ndarray) -> tuple[float, ...]:
    """(z, y, x) or (y, x) spacing from OME-XML or ImageJ metadata and the resolution tags."""
    if tf.is_ome and tf.ome_metadata:
        got = {}
        for axis in "XYZ":
            m = re.search(rf'PhysicalSize{axis}="([0-9.eE+-]+)"', tf.ome_metadata)
            if m:
                got[axis] = float(m.group(1))
        if got:
            out = (got.get("Y", 1.0), got.get("X", 1.0))
            return (got.get("Z", 1.0), *out) if np.squeeze(arr).ndim == 3 else out
    page = tf.pages[0]
    yx = [1.0, 1.0]
    for k, tag in enumerate(("YResolution", "XResolution")):
        t = page.tags.get(tag)
        if t is not None:
            num, den = t.value
            if num > 0:
                yx[k] = den / num
    ij = tf.imagej_metadata or {}
    if np.squeeze(arr).ndim == 3 and not (arr.ndim == 3 and arr.shape[-1] in (3, 4) and arr.dtype == np.uint8):
        return (float(ij.get("spacing", 1.0)), yx[0], yx[1])
    return (yx[0], yx[1])


def write_image(
    path: str | os.PathLike[str],
    data: Image | np.ndarray,
    *,
    spacing: object = None,
    origin: object = None,
    direction: object = None,
) -> None:
    """Write an image or volume with its geometry, atomically.

    ``data`` is an :class:`Image` or an array (then ``spacing``, ``origin``,
    ``direction`` in numpy order, default identity geometry). The format follows the
    suffix: NIfTI, NRRD, MetaImage (SimpleITK), TIFF (ImageJ hyperstack metadata: z spacing
    and x/y resolution) or PNG (8- or 16-bit, geometry not stored).

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "v.tif")
    >>> write_image(f, np.zeros((3, 4, 5), np.uint16), spacing=(2.0, 0.5, 0.5))
    >>> read_image(f).spacing
    (2.0, 0.5, 0.5)
    """
    im = data if isinstance(data, Image) else Image(np.asarray(data), spacing or (), origin or (), np.zeros((0, 0)) if direction is None else direction)
    if isinstance(data, Image) and any(v is not None for v in (spacing, origin, direction)):
        raise ValueError("spacing/origin/direction: given with an Image, which has its own; pass one or the other")
    p = Path(path)
    suffix = image_suffix(p)
    if suffix in _ITK_SUFFIXES and suffix != ".dcm":
        import SimpleITK as sitk

        arr = im.array
        if arr.dtype == bool:
            arr = arr.astype(np.uint8)
        img = sitk.GetImageFromArray(arr, isVector=arr.ndim > im.ndim)
        img.SetSpacing(im.spacing[::-1])
        img.SetOrigin(im.origin[::-1])
        img.SetDirection(tuple(im.direction[::-1, ::-1].ravel()))
        with atomic_path(p, suffix) as tmp:
            sitk.WriteImage(img, str(tmp), True)
    elif suffix in _TIFF_SUFFIXES:
        import tifffile

        arr = im.array.astype(np.uint8) if im.array.dtype == bool else im.array
        if arr.dtype == np.float64:
            arr = arr.astype(np.float32)  # ImageJ reads float32
        res = (1.0 / im.spacing[-1], 1.0 / im.spacing[-2])
        meta = {"spacing": im.spacing[0], "axes": "ZYX"} if im.ndim == 3 else {"axes": "YX"}
        with atomic_path(p, suffix) as tmp:
            tifffile.imwrite(tmp, arr, imagej=True, resolution=res, metadata=meta)
    elif suffix in (".png",):
        from PIL import Image as PILImage

        arr = im.array.astype(np.uint8) * 255 if im.array.dtype == bool else im.array
        if arr.dtype not in (np.uint8, np.uint16):
            raise ValueError(f"{p}: PNG holds 8- or 16-bit integers, got {arr.dtype}; use .tif or .nii.gz for other data")
        with atomic_path(p, suffix) as tmp:
            PILImage.fromarray(arr).save(tmp, format="PNG")
    else:
        raise ValueError(f"{p}: cannot write format {suffix!r} (use .nii.gz, .nrrd, .mha, .tif or .png)")
