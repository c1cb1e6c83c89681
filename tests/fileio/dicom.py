"""Write a 3D array as a DICOM series (one file per slice) with SimpleITK, for tests."""

import time
from pathlib import Path

import numpy as np


def write_dicom_series(folder: Path, array: np.ndarray, spacing, origin) -> None:
    """``array`` in (z, y, x), ``spacing``/``origin`` in numpy order; int16 CT-like data."""
    import SimpleITK as sitk

    folder.mkdir(parents=True, exist_ok=True)
    img = sitk.GetImageFromArray(array.astype(np.int16))
    img.SetSpacing(tuple(float(s) for s in spacing[::-1]))
    img.SetOrigin(tuple(float(o) for o in origin[::-1]))
    writer = sitk.ImageFileWriter()
    writer.KeepOriginalImageUIDOn()
    date, clock = time.strftime("%Y%m%d"), time.strftime("%H%M%S")
    series = "1.2.826.0.1.3680043.2.1125." + date + clock
    common = [("0008|0031", clock), ("0008|0021", date), ("0020|000e", series), ("0008|0060", "CT"),
              ("0020|0037", "1\\0\\0\\0\\1\\0"), ("0008|103e", "geodesia test")]
    for k in range(img.GetDepth()):
        sl = img[:, :, k]
        for tag, value in common:
            sl.SetMetaData(tag, value)
        pos = img.TransformIndexToPhysicalPoint((0, 0, k))
        sl.SetMetaData("0020|0032", "\\".join(map(str, pos)))
        sl.SetMetaData("0020|0013", str(k))
        sl.SetMetaData("0018|0050", str(spacing[0]))
        writer.SetFileName(str(folder / f"slice{k:03d}.dcm"))
        writer.Execute(sl)
