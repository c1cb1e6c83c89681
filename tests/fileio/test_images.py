"""Image and volume I/O: geometry round trips in every format, and clear errors."""

import numpy as np
import pytest

from geodesia.io import Image, read_image, write_image

from .dicom import write_dicom_series

SPACING = (2.5, 0.75, 0.5)
ORIGIN = (-10.0, 4.0, 7.5)


def _volume():
    rng = np.random.default_rng(0)
    return (rng.random((6, 7, 8)) * 1000).astype(np.int16)


@pytest.mark.parametrize("suffix", [".nii.gz", ".nii", ".nrrd", ".mha"])
def test_itk_formats_keep_spacing_origin_direction(tmp_path, suffix):
    vol = _volume()
    th = 0.3
    d = np.array([[1, 0, 0], [0, np.cos(th), -np.sin(th)], [0, np.sin(th), np.cos(th)]])
    f = tmp_path / f"v{suffix}"
    write_image(f, Image(vol, SPACING, ORIGIN, d))
    im = read_image(f)
    np.testing.assert_array_equal(im.array, vol)
    np.testing.assert_allclose(im.spacing, SPACING, rtol=1e-6)
    np.testing.assert_allclose(im.origin, ORIGIN, atol=1e-4)
    np.testing.assert_allclose(im.direction, d, atol=1e-6)
    # physical points agree with SimpleITK's own mapping (x, y, z order)
    import SimpleITK as sitk

    s = sitk.ReadImage(str(f))
    idx = (3, 5, 2)  # numpy (z, y, x)
    np.testing.assert_allclose(im.to_physical([idx])[0][::-1], s.TransformIndexToPhysicalPoint(idx[::-1]), atol=1e-4)
    np.testing.assert_allclose(im.to_index(im.to_physical([idx]))[0], idx, atol=1e-9)


def test_tiff_stack_spacing_round_trip_imagej(tmp_path):
    vol = _volume().astype(np.uint16)
    f = tmp_path / "stack.tif"
    write_image(f, vol, spacing=SPACING)
    im = read_image(f)
    np.testing.assert_array_equal(im.array, vol)
    np.testing.assert_allclose(im.spacing, SPACING, rtol=1e-5)


def test_ome_tiff_physical_sizes(tmp_path):
    tifffile = pytest.importorskip("tifffile")
    vol = _volume().astype(np.uint16)
    f = tmp_path / "stack.ome.tif"
    tifffile.imwrite(f, vol, metadata={"axes": "ZYX", "PhysicalSizeZ": 2.5, "PhysicalSizeY": 0.75, "PhysicalSizeX": 0.5})
    assert read_image(f).spacing == SPACING


def test_png_and_dicom_series(tmp_path):
    img = (np.arange(30 * 40) % 256).astype(np.uint8).reshape(30, 40)
    write_image(tmp_path / "a.png", img)
    im = read_image(tmp_path / "a.png")
    np.testing.assert_array_equal(im.array, img)
    assert im.spacing == (1.0, 1.0)
    vol = _volume()
    write_dicom_series(tmp_path / "dcm", vol, SPACING, ORIGIN)
    im = read_image(tmp_path / "dcm")
    np.testing.assert_array_equal(im.array, vol)
    np.testing.assert_allclose(im.spacing, SPACING, rtol=1e-5)
    np.testing.assert_allclose(im.origin, ORIGIN, atol=1e-3)


def test_bad_files_are_named_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.nii"):
        read_image(tmp_path / "missing.nii")
    bad = tmp_path / "bad.nii.gz"
    bad.write_bytes(b"not a nifti file at all")
    with pytest.raises(ValueError, match="bad.nii.gz"):
        read_image(bad)
    (tmp_path / "x.xyz").write_text("?")
    with pytest.raises(ValueError, match="unknown image format"):
        read_image(tmp_path / "x.xyz")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="no DICOM series"):
        read_image(tmp_path / "empty")
    import SimpleITK as sitk

    four = sitk.Image([4, 4, 4, 3], sitk.sitkUInt8)
    sitk.WriteImage(four, str(tmp_path / "t.nii.gz"))
    with pytest.raises(ValueError, match="4 dimensions"):
        read_image(tmp_path / "t.nii.gz")
    with pytest.raises(ValueError, match="cannot write"):
        write_image(tmp_path / "a.jpg", np.zeros((3, 3), np.uint8))
    with pytest.raises(ValueError, match="PNG"):
        write_image(tmp_path / "a.png", np.zeros((3, 3)))
    assert not (tmp_path / "a.png").exists()
    with pytest.raises(ValueError, match="spacing"):
        Image(np.zeros((3, 3)), spacing=(1.0, -1.0))
    with pytest.raises(ValueError, match="2D image or a 3D volume"):
        Image(np.zeros((2, 2, 2, 2)))


@pytest.mark.parametrize("layout", ["imagej", "ome", "tiled"])
def test_a_tiff_read_lazily_has_the_same_values_and_spacing(tmp_path, layout):
    import tifffile

    vol = np.random.default_rng(0).integers(0, 255, (6, 40, 56), dtype=np.uint8)
    f = tmp_path / "s.tif"
    if layout == "imagej":
        write_image(f, vol, spacing=(2.5, 0.5, 0.25))
    elif layout == "ome":
        tifffile.imwrite(f, vol, ome=True, metadata={"axes": "ZYX", "PhysicalSizeZ": 2.5, "PhysicalSizeY": 0.5, "PhysicalSizeX": 0.25})
    else:
        tifffile.imwrite(f, vol, tile=(16, 16), compression="zlib", resolution=(4.0, 2.0), imagej=True, metadata={"spacing": 2.5})
    eager, lazy = read_image(f), read_image(f, lazy=True)
    assert lazy.chunked and not eager.chunked
    assert lazy.spacing == eager.spacing == (2.5, 0.5, 0.25)
    np.testing.assert_array_equal(lazy.array[1:4, 5:30, 7:9], vol[1:4, 5:30, 7:9])
    np.testing.assert_array_equal(np.asarray(lazy.array), vol)


def test_a_truncated_or_colour_tiff_read_lazily_is_a_clear_error(tmp_path):
    import tifffile

    rgb = tmp_path / "rgb.tif"
    tifffile.imwrite(rgb, np.zeros((32, 32, 3), np.uint8), photometric="rgb")
    with pytest.raises(ValueError, match="colour TIFF"):
        read_image(rgb, lazy=True)
    assert read_image(rgb).array.shape == (32, 32, 3)  # read whole, it is a colour picture
    f = tmp_path / "s.tif"
    write_image(f, np.zeros((4, 32, 32), np.uint8))
    f.write_bytes(f.read_bytes()[:100])
    with pytest.raises(ValueError, match=str(f)):
        read_image(f, lazy=True)
