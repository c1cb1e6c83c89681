"""Truncated and corrupt image files are errors naming the file, never data filled with
zeros, a TIFF stack cut to its first page, or a DICOM series short of a slice."""

import os
import subprocess
import sys

import numpy as np
import pytest

from geodesia.io import read_image, write_image

from .dicom import write_dicom_series


def _volume():
    return np.random.default_rng(0).random((8, 9, 10)).astype(np.float32)


def _truncate(path, fraction):
    os.truncate(path, int(path.stat().st_size * fraction))


@pytest.mark.parametrize("suffix", [".nii", ".nii.gz"])
@pytest.mark.parametrize("fraction", [0.5, 0.9])
def test_truncated_nifti_names_expected_and_held_sizes(tmp_path, suffix, fraction):
    f = tmp_path / f"v{suffix}"
    write_image(f, _volume())
    _truncate(f, fraction)
    with pytest.raises(ValueError, match=r"v\.nii.*truncated: the header promises 3232 bytes \(352 of header, 8 x 9 x 10 "
                                         r"voxels of 32 bits\)") as info:  # fmt: skip
        read_image(f)
    assert str(info.value).startswith(str(f))
    held = int(str(info.value).rsplit("holds ", 1)[1].split()[0])
    assert held < 3232


def test_corrupt_gzip_inside_nifti_is_an_error(tmp_path):
    f = tmp_path / "v.nii.gz"
    write_image(f, _volume())
    b = bytearray(f.read_bytes())
    b[len(b) // 2] ^= 0xFF  # a flipped byte: the deflate stream or its CRC fails
    f.write_bytes(bytes(b))
    with pytest.raises(ValueError, match=r"v\.nii\.gz: (corrupt|truncated)"):
        read_image(f)


def test_complete_nifti_still_reads(tmp_path):
    f = tmp_path / "v.nii.gz"
    write_image(f, _volume(), spacing=(2.0, 1.0, 0.5))
    np.testing.assert_array_equal(read_image(f).array, _volume())


@pytest.mark.parametrize("layout", ["imagej", "pages", "ome"])
def test_truncated_tiff_stack_is_an_error_not_its_first_page(tmp_path, layout):
    import tifffile

    f = tmp_path / "v.tif"
    if layout == "imagej":
        write_image(f, _volume())
    else:
        tifffile.imwrite(f, _volume(), metadata=None, ome=layout == "ome")
    _truncate(f, 0.5)
    with pytest.raises(ValueError, match=r"v\.tif: (truncated|corrupt|cannot read)"):
        read_image(f)


def test_truncated_tiff_message_names_the_missing_images(tmp_path):
    f = tmp_path / "v.tif"
    write_image(f, _volume())
    _truncate(f, 0.5)
    with pytest.raises(ValueError, match=r"ImageJ metadata count 8 images, the file holds 1"):
        read_image(f)


def _series(tmp_path):
    vol = (np.random.default_rng(1).random((24, 6, 7)) * 1000).astype(np.int16)
    folder = tmp_path / "dcm"
    write_dicom_series(folder, vol, (1.5, 0.7, 0.6), (0.0, 0.0, 0.0))
    return folder, sorted(folder.iterdir())


def test_dicom_series_with_a_missing_slice_names_the_gap(tmp_path):
    folder, files = _series(tmp_path)
    files[10].unlink()
    with pytest.raises(ValueError, match=r"dcm: slice positions 13\.5 \(slice009\.dcm\) and 16\.5 \(slice011\.dcm\) are 3 "
                                         r"apart, the other slices 1\.5"):  # fmt: skip
        read_image(folder)


@pytest.mark.parametrize("damage", ["truncate", "garbage"])
def test_dicom_series_with_an_unreadable_slice_names_it(tmp_path, damage):
    folder, files = _series(tmp_path)
    b = files[10].read_bytes()
    files[10].write_bytes(b[: len(b) // 2] if damage == "truncate" else b[:132] + bytes(len(b) - 132))
    with pytest.raises(ValueError, match=r"dcm: slice010\.dcm is not a readable DICOM file"):
        read_image(folder)


def test_three_slice_dicom_series_without_its_middle_slice_names_the_gap(tmp_path):
    """Two slices left: one step, no other to compare with; the instance numbers tell the gap
    (found by benchmarks/fuzz_reliability.py: read as 2 of 3 slices)."""
    folder = tmp_path / "dcm"
    write_dicom_series(folder, np.zeros((3, 4, 5), np.int16), (1.5, 0.7, 0.6), (0.0, 0.0, 0.0))
    (folder / "slice001.dcm").unlink()
    with pytest.raises(ValueError, match=r"dcm: the two slices are instance numbers 0 and 2: a slice is missing"):
        read_image(folder)
    write_dicom_series(tmp_path / "two", np.ones((2, 4, 5), np.int16), (1.5, 0.7, 0.6), (0.0, 0.0, 0.0))
    assert read_image(tmp_path / "two").shape == (2, 4, 5)


def test_complete_dicom_series_reads_at_its_spacing(tmp_path):
    folder, _ = _series(tmp_path)
    im = read_image(folder)
    assert im.shape == (24, 6, 7)
    np.testing.assert_allclose(im.spacing, (1.5, 0.7, 0.6))


def test_cli_exits_1_on_a_truncated_volume(tmp_path):
    f = tmp_path / "v.nii.gz"
    write_image(f, _volume())
    _truncate(f, 0.5)
    out = tmp_path / "d.nii.gz"
    r = subprocess.run([sys.executable, "-m", "geodesia.cli", "-q", "distance", str(f), "--seeds", "4,4,4", "-o", str(out)],
                       check=False, capture_output=True, text=True, timeout=120)  # fmt: skip
    assert r.returncode == 1, r.stderr
    assert "v.nii.gz: truncated" in r.stderr
    assert not out.exists()


@pytest.mark.parametrize("compressed", [True, False])
def test_truncated_metaimage_names_declared_and_held_sizes(tmp_path, compressed):
    import SimpleITK as sitk

    f = tmp_path / "v.mha"
    sitk.WriteImage(sitk.GetImageFromArray(_volume()), str(f), compressed)
    np.testing.assert_array_equal(read_image(f).array, _volume())
    _truncate(f, 0.6)
    what = r"bytes of compressed data" if compressed else r"2880 bytes \(8 x 9 x 10 voxels of MET_FLOAT\)"
    with pytest.raises(ValueError, match=rf"v\.mha: truncated: the header declares \d* ?{what}, the file holds \d+"):
        read_image(f)


def test_metaimage_with_a_short_raw_file_names_it(tmp_path):
    import SimpleITK as sitk

    f = tmp_path / "v.mhd"
    sitk.WriteImage(sitk.GetImageFromArray(_volume()), str(f), False)
    _truncate(tmp_path / "v.raw", 0.5)
    with pytest.raises(ValueError, match=r"v\.mhd: truncated: the header declares 2880 bytes .* the file holds 1440"):
        read_image(f)
