"""Written files get the umask's mode; compressed TIFFs read (imagecodecs), or say what to
install; a DICOM folder without a series is one clean error; an Image prints in a line."""

import os
import stat

import numpy as np
import pytest
import tifffile

from geodesia import IsotropicMetric, TriMesh, minimal_path
from geodesia.io import Image, read_image, write_csv, write_image, write_mesh, write_swc
from geodesia.io._atomic import current_umask, write_text


@pytest.fixture
def umask_022():
    old = os.umask(0o022)
    try:
        yield
    finally:
        os.umask(old)


def _mode(path):
    return stat.S_IMODE(path.stat().st_mode)


def test_written_files_get_the_umask_mode(tmp_path, umask_022):
    assert current_umask() == 0o022
    path = minimal_path(IsotropicMetric(np.ones((8, 9))), [[1, 1], [6, 7]])
    vol = np.zeros((3, 4, 5), np.float32)
    writers = {
        "v.nii.gz": lambda f: write_image(f, vol),
        "v.tif": lambda f: write_image(f, vol),
        "p.png": lambda f: write_image(f, np.zeros((4, 5), np.uint8)),
        "t.swc": lambda f: write_swc(f, path),
        "t.csv": lambda f: write_csv(f, path),
        "m.off": lambda f: write_mesh(f, TriMesh(np.eye(3), [[0, 1, 2]])),
        "manifest.json": lambda f: write_text(f, "{}"),
    }
    for name, write in writers.items():
        write(tmp_path / name)
        assert _mode(tmp_path / name) == 0o644, name
    os.umask(0o077)
    assert current_umask() == 0o077
    write_text(tmp_path / "private.txt", "x")
    assert _mode(tmp_path / "private.txt") == 0o600
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([*writers, "private.txt"])  # no temporary file left


@pytest.mark.parametrize("compression", ["lzw", "zlib"])
def test_compressed_tiffs_read(tmp_path, compression):
    vol = (np.arange(4 * 20 * 30).reshape(4, 20, 30) % 1000).astype(np.uint16)
    f = tmp_path / f"{compression}.tif"
    tifffile.imwrite(f, vol, compression=compression, imagej=True, resolution=(2.0, 2.0), metadata={"spacing": 3.0, "axes": "ZYX"})
    with tifffile.TiffFile(f) as tf:
        assert tf.pages[0].compression.name in ("LZW", "ADOBE_DEFLATE")
    im = read_image(f)
    np.testing.assert_array_equal(im.array, vol)
    assert im.spacing == pytest.approx((3.0, 0.5, 0.5))


def test_a_tiff_codec_without_imagecodecs_says_what_to_install(tmp_path, monkeypatch):
    f = tmp_path / "lzw.tif"
    tifffile.imwrite(f, np.zeros((8, 8), np.uint8), compression="lzw")

    def missing(self, *args, **kwargs):  # what tifffile raises without imagecodecs
        raise ValueError("<COMPRESSION.LZW: 5> requires the 'imagecodecs' package")

    monkeypatch.setattr(tifffile.TiffFile, "asarray", missing)
    with pytest.raises(ImportError, match=r"lzw.tif: LZW compressed TIFF; reading it needs imagecodecs \(pip install imagecodecs\)"):
        read_image(f)


def test_a_folder_without_dicom_says_so_and_itk_stays_quiet(tmp_path, capfd):
    (tmp_path / "notes.txt").write_text("no images here")
    with pytest.raises(ValueError, match="no DICOM series"):
        read_image(tmp_path)
    assert "WARNING" not in capfd.readouterr().err


def test_image_repr_is_one_line():
    th = 0.25
    d = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
    im = Image(np.zeros((60, 512, 512), np.int16), (1.5, 0.7, 0.7), (-20.0, 5.0, 12.5), d)
    assert repr(im) == "Image(shape=(60, 512, 512), dtype=int16, spacing=(1.5, 0.7, 0.7), origin=(-20, 5, 12.5), rotated)"
