"""Checks that a file holds all the data its header promises, before (or while) a library
reads it: SimpleITK zero-fills a truncated NIfTI, tifffile returns the pages before a
broken link, and ITK stacks a DICOM series with a missing slice at a wrong spacing, each
without an error. Every check raises ``ValueError`` naming the file.
"""

from __future__ import annotations

import contextlib
import logging
import struct
import threading
import zlib
from collections.abc import Iterator
from pathlib import Path

import numpy as np

__all__ = ["check_dicom_slices", "check_metaimage_size", "check_nifti_size", "check_tiff_pages", "tiff_errors"]

_CHUNK = 1 << 20


def _gzip_length(p: Path) -> tuple[bytes, int, str]:
    """The first 540 bytes of a gzip file's data, the length of the data it holds (every
    member decompressed, its CRC checked by zlib), and what is wrong with the stream
    (``""``, ``"a truncated gzip stream"`` or ``"corrupt gzip data (...)"``)."""
    head, total, buf = b"", 0, b""
    d = zlib.decompressobj(wbits=31)
    with open(p, "rb") as fh:
        while True:
            if not buf:
                buf = fh.read(_CHUNK)
                if not buf:
                    break
            if d.eof:
                d = zlib.decompressobj(wbits=31)  # a further gzip member
            try:
                out = d.decompress(buf)
            except zlib.error as exc:
                return head, total, f"corrupt gzip data ({exc})"
            buf = d.unused_data
            if len(head) < 540:
                head += out[: 540 - len(head)]
            total += len(out)
    return head, total, "" if d.eof else "a truncated gzip stream"


def _nifti_layout(p: Path, head: bytes) -> tuple[int, tuple[int, ...], int] | None:
    """(offset of the voxel data, shape in numpy order, bits per voxel) of a NIfTI-1 or
    NIfTI-2 header, or None when ``head`` is no NIfTI header."""
    for order in "<>":
        if len(head) >= 348 and struct.unpack(order + "i", head[:4])[0] == 348:
            dim = struct.unpack(order + "8h", head[40:56])
            bitpix = struct.unpack(order + "h", head[72:74])[0]
            offset = max(int(struct.unpack(order + "f", head[108:112])[0]), 348)
            break
        if len(head) >= 540 and struct.unpack(order + "i", head[:4])[0] == 540:
            bitpix = struct.unpack(order + "h", head[14:16])[0]
            dim = struct.unpack(order + "8q", head[16:80])
            offset = max(struct.unpack(order + "q", head[168:176])[0], 540)
            break
    else:
        return None
    n = dim[0]
    if not 1 <= n <= 7 or any(d < 0 for d in dim[1 : n + 1]) or bitpix <= 0:
        raise ValueError(f"{p}: corrupt NIfTI header (dim {list(dim)}, bitpix {bitpix})")
    return offset, tuple(max(int(d), 1) for d in dim[1 : n + 1][::-1]), bitpix


def check_nifti_size(p: Path) -> None:
    """Raise ``ValueError`` naming ``p`` when a ``.nii`` / ``.nii.gz`` file holds fewer bytes
    than its header's image needs (a truncated file), or a gzip stream is cut or corrupt.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from geodesia.io import write_image
    >>> f = os.path.join(tempfile.mkdtemp(), "v.nii")
    >>> write_image(f, np.zeros((4, 5, 6), np.float32))
    >>> check_nifti_size(Path(f))
    >>> os.truncate(f, 400)
    >>> check_nifti_size(Path(f))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: ...v.nii: truncated: the header promises 832 bytes (352 of header, 4 x 5 x 6 voxels of 32 bits), the file holds 400
    """
    gz, problem = p.name.lower().endswith(".gz"), ""
    if gz:
        head, size, problem = _gzip_length(p)
    else:
        with open(p, "rb") as fh:
            head = fh.read(540)
        size = p.stat().st_size
    layout = _nifti_layout(p, head)
    if layout is None:
        if problem:
            raise ValueError(f"{p}: {problem}, after {size} bytes of data")
        return
    offset, shape, bitpix = layout
    expected = offset + int(np.prod(shape, dtype=object)) * bitpix // 8
    if size < expected or problem:
        held = f"{problem}: it holds {size} bytes of data" if problem else f"the file holds {size}"
        raise ValueError(f"{p}: {'truncated' if size < expected else 'corrupt'}: the header promises {expected} bytes ({offset} of header, "
                         f"{' x '.join(map(str, shape))} voxels of {bitpix} bits), {held}")  # fmt: skip


_MET_BYTES = {"MET_CHAR": 1, "MET_UCHAR": 1, "MET_SHORT": 2, "MET_USHORT": 2, "MET_INT": 4, "MET_UINT": 4,
              "MET_LONG_LONG": 8, "MET_ULONG_LONG": 8, "MET_FLOAT": 4, "MET_DOUBLE": 8}  # fmt: skip


def _metaimage_header(p: Path) -> tuple[dict[str, str], int]:
    """The ``key = value`` fields of a MetaImage header and the offset after it (the
    ``ElementDataFile`` line ends it)."""
    fields: dict[str, str] = {}
    with open(p, "rb") as fh:
        while True:
            line = fh.readline(4096)
            if not line:
                break
            key, sep, value = line.decode("latin-1").partition("=")
            if not sep:
                break
            fields[key.strip()] = value.strip()
            if key.strip() == "ElementDataFile":
                break
        return fields, fh.tell()


def check_metaimage_size(p: Path) -> None:
    """Raise ``ValueError`` naming the file when a binary ``.mha`` / ``.mhd`` holds fewer
    bytes of data than its header declares (ITK raises too, but prints MetaIO's complaint
    on stderr and names no size)."""
    fields, start = _metaimage_header(p)
    name = fields.get("ElementDataFile", "")
    if fields.get("BinaryData", "True").lower() != "true" or "HeaderSize" in fields or not name or name == "LIST" or "%" in name:
        return
    data = p if name == "LOCAL" else p.parent / name
    if not data.is_file():
        raise ValueError(f"{p}: its data file {data} does not exist")
    held = data.stat().st_size - (start if name == "LOCAL" else 0)
    if fields.get("CompressedData", "False").lower() == "true":
        expected = int(fields.get("CompressedDataSize", "0") or 0)
        what = "of compressed data"
    else:
        size = _MET_BYTES.get(fields.get("ElementType", ""))
        try:
            dims = [int(d) for d in fields.get("DimSize", "").split()]
            channels = int(fields.get("ElementNumberOfChannels", "1"))
        except ValueError:
            raise ValueError(f"{p}: corrupt MetaImage header (DimSize {fields.get('DimSize')!r})") from None
        if size is None or not dims:
            return
        expected = int(np.prod(dims, dtype=object)) * channels * size
        what = f"({' x '.join(map(str, dims[::-1]))} voxels of {fields['ElementType']})"
    if held < expected:
        raise ValueError(f"{p}: truncated: the header declares {expected} bytes {what}, the file holds {max(held, 0)}")


class _Collect(logging.Handler):
    """Collects the ERROR records tifffile logs (corrupt structures) in one thread."""

    def __init__(self) -> None:
        super().__init__(logging.ERROR)
        self.thread = threading.get_ident()
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        if record.thread == self.thread:
            self.messages.append(record.getMessage())


@contextlib.contextmanager
def tiff_errors(p: Path) -> Iterator[None]:
    """Turn the errors tifffile logs while reading (a broken page link, an invalid tag
    offset: it goes on with what it could read) into a ``ValueError`` naming ``p``."""
    log = logging.getLogger("tifffile")
    handler = _Collect()
    log.addHandler(handler)
    try:
        yield
    finally:
        log.removeHandler(handler)
    if handler.messages:
        first = handler.messages[0].split("> ", 1)[-1] if handler.messages[0].startswith("<") else handler.messages[0]
        raise ValueError(f"{p}: corrupt or truncated TIFF ({first})")


def check_tiff_pages(p: Path, tf: object, arr: np.ndarray) -> None:
    """Raise ``ValueError`` naming ``p`` when a page's data run past the end of the file, or
    fewer images were read than the ImageJ metadata count."""
    size = p.stat().st_size
    for k, page in enumerate(tf.pages):
        ends = [o + c for o, c in zip(getattr(page, "dataoffsets", ()), getattr(page, "databytecounts", ()), strict=False)]
        if ends and max(ends) > size:
            raise ValueError(f"{p}: truncated: page {k}'s data end at byte {max(ends)}, the file holds {size} bytes")
    images = (tf.imagej_metadata or {}).get("images")
    spatial = arr.shape[:-1] if arr.ndim >= 3 and arr.shape[-1] in (3, 4) and arr.dtype == np.uint8 else arr.shape
    got = int(np.prod(spatial[:-2])) if len(spatial) > 2 else 1
    if isinstance(images, int) and images > got:
        raise ValueError(f"{p}: truncated: the ImageJ metadata count {images} images, the file holds {got}")


def _slice_info(f: Path) -> tuple[np.ndarray, np.ndarray] | None:
    """The origin and slice normal of one DICOM file, or None when it cannot be read."""
    import SimpleITK as sitk

    r = sitk.ImageFileReader()
    r.SetFileName(str(f))
    try:
        r.ReadImageInformation()
    except RuntimeError:
        return None
    nd = r.GetDimension()
    d = np.asarray(r.GetDirection(), dtype=float).reshape(nd, nd)
    origin = np.zeros(3)
    origin[: min(nd, 3)] = np.asarray(r.GetOrigin(), dtype=float)[:3]
    return origin, d[:, -1] if nd == 3 else np.array([0.0, 0.0, 1.0])


def _instance_number(f: Path) -> int | None:
    """The DICOM instance number (0020,0013) of a file, or None when it has none."""
    import SimpleITK as sitk

    r = sitk.ImageFileReader()
    r.SetFileName(str(f))
    try:
        r.ReadImageInformation()
        return int(float(r.GetMetaData("0020|0013"))) if r.HasMetaDataKey("0020|0013") else None
    except (RuntimeError, ValueError):
        return None


def check_dicom_slices(folder: Path, files: list[str]) -> None:
    """Raise ``ValueError`` naming the folder when its DICOM series has a gap (a slice
    missing, or unreadable and left out by GDCM) or two slices at one position, or when a
    DICOM file in the folder cannot be read (``files``: the series in GDCM's order)."""
    import SimpleITK as sitk

    chosen = {Path(f).resolve() for f in files}
    for f in sorted(folder.iterdir()):
        if f.is_file() and f.resolve() not in chosen and f.name.upper() != "DICOMDIR" and _looks_dicom(f):
            shown = sitk.ProcessObject.GetGlobalWarningDisplay()
            sitk.ProcessObject.SetGlobalWarningDisplay(False)
            try:
                unreadable = _slice_info(f) is None
            finally:
                sitk.ProcessObject.SetGlobalWarningDisplay(shown)
            if unreadable:
                raise ValueError(f"{folder}: {f.name} is not a readable DICOM file (the series would miss a slice); "
                                 "fix or remove it")  # fmt: skip
    if len(files) == 2:  # one step: no other to compare it with, but the instance numbers tell a gap
        numbers = [_instance_number(Path(f)) for f in files]
        if None not in numbers and abs(numbers[1] - numbers[0]) != 1:
            raise ValueError(f"{folder}: the two slices are instance numbers {numbers[0]} and {numbers[1]}: "
                             "a slice is missing, unreadable or repeated")  # fmt: skip
    if len(files) < 3:
        return
    infos = [_slice_info(Path(f)) for f in files]
    if any(i is None for i in infos):
        raise ValueError(f"{folder}: {Path(files[[i is None for i in infos].index(True)]).name} cannot be read")
    normal = infos[0][1]
    z = np.array([o @ normal for o, _ in infos])
    steps = np.diff(z)
    step = float(np.median(steps))
    bad = np.flatnonzero(np.abs(steps - step) > max(0.01 * abs(step), 1e-4))
    if abs(step) < 1e-6 or bad.size:
        k = int(bad[0]) if bad.size else int(np.argmin(np.abs(steps)))
        raise ValueError(f"{folder}: slice positions {z[k]:.6g} ({Path(files[k]).name}) and {z[k + 1]:.6g} "
                         f"({Path(files[k + 1]).name}) are {steps[k]:.6g} apart, the other slices {step:.6g}: "
                         "a slice is missing, unreadable or repeated")  # fmt: skip


def _looks_dicom(f: Path) -> bool:
    """A ``.dcm`` name or the ``DICM`` marker at byte 128."""
    if f.suffix.lower() in (".dcm", ".dicom"):
        return True
    try:
        with open(f, "rb") as fh:
            fh.seek(128)
            return fh.read(4) == b"DICM"
    except OSError:
        return False
