"""Reader, writers, sample data and the npe2 manifest (no display needed)."""

from __future__ import annotations

import importlib
import importlib.util
import locale
import time
from pathlib import Path

import numpy as np
import pytest

import geodesia as geo
from napari_geodesia import _io


@pytest.mark.parametrize("suffix", [".nii.gz", ".nrrd", ".mha", ".tif"])
def test_reader_gives_spacing_as_scale_and_origin_as_translate(tmp_path, suffix):
    pytest.importorskip("SimpleITK")
    pytest.importorskip("tifffile")
    vol = np.random.default_rng(0).random((6, 7, 8)).astype(np.float32)
    f = tmp_path / f"vol{suffix}"
    origin = (0.0, 0.0, 0.0) if suffix == ".tif" else (5.0, -3.0, 2.5)  # TIFF stores no origin
    geo.io.write_image(f, vol, spacing=(2.5, 0.75, 0.5), origin=origin)
    reader = _io.get_reader(str(f))
    assert reader is _io.read_layers
    [(data, meta, kind)] = reader(str(f))
    assert kind == "image" and data.shape == (6, 7, 8) and meta["name"] == "vol"
    assert meta["scale"] == pytest.approx((2.5, 0.75, 0.5)) and meta["translate"] == pytest.approx(origin)
    assert np.allclose(data, vol, atol=1e-6)


def test_reader_reads_a_dicom_folder_and_declines_other_files(tmp_path):
    sitk = pytest.importorskip("SimpleITK")
    saved = locale.setlocale(locale.LC_ALL)  # GDCM's DICOM writer switches the C locale to "C"
    folder = tmp_path / "series"
    folder.mkdir()
    vol = (np.arange(4 * 5 * 6).reshape(4, 5, 6) % 100).astype(np.int16)
    img = sitk.GetImageFromArray(vol)
    img.SetSpacing((0.7, 0.8, 3.0))  # x, y, z
    writer = sitk.ImageFileWriter()
    writer.KeepOriginalImageUIDOn()
    series = "1.2.826.0.1.3680043.2.1125." + time.strftime("%Y%m%d%H%M%S")
    for k in range(vol.shape[0]):
        sl = img[:, :, k]
        for tag, value in [("0020|000e", series), ("0008|0060", "CT"), ("0020|0037", "1\\0\\0\\0\\1\\0"), ("0018|0050", "3.0")]:
            sl.SetMetaData(tag, value)
        sl.SetMetaData("0020|0032", "\\".join(map(str, img.TransformIndexToPhysicalPoint((0, 0, k)))))
        sl.SetMetaData("0020|0013", str(k))
        writer.SetFileName(str(folder / f"s{k:02d}.dcm"))
        writer.Execute(sl)
    locale.setlocale(locale.LC_ALL, saved)
    [(data, meta, _)] = _io.get_reader(str(folder))(str(folder))
    assert data.shape == (4, 5, 6) and meta["scale"] == pytest.approx((3.0, 0.8, 0.7))
    empty = tmp_path / "empty"
    empty.mkdir()
    assert _io.get_reader(str(empty)) is None
    assert _io.get_reader(str(tmp_path / "notes.txt")) is None
    assert _io.get_reader([str(folder), str(tmp_path / "a.png")]) is None


def test_swc_writer_round_trips_a_traces_layer(tmp_path):
    pts = [np.array([[2.0, 3.0, 4.0], [2.5, 4.0, 5.0], [3.0, 5.0, 6.0]]), np.array([[2.5, 4.0, 5.0], [6.0, 4.0, 1.0]])]
    attributes = {
        "scale": (1.5, 1.0, 0.5),
        "translate": (10.0, 0.0, -2.0),
        "metadata": {"geodesia": {"shape": [16, 16, 16], "radii": [[1.0, 2.0, 3.0], None]}},
    }
    f = str(tmp_path / "t.swc")
    assert _io.write_swc(f, pts, attributes) == [f]
    rows = geo.io.read_swc(f)
    assert len(rows) == 5
    phys = np.concatenate(pts) * attributes["scale"] + attributes["translate"]
    assert np.allclose(rows[:, 2:5], phys[:, ::-1], atol=1e-5)  # x, y, z = last numpy axis first
    assert rows[:3, 5].tolist() == [1.0, 2.0, 3.0] and rows[3:, 5].tolist() == [1.0, 1.0]
    assert rows[3, 6] == 2  # the second trace starts on the first: a branch
    paths = _io.shapes_to_paths(pts, attributes)
    assert paths[0].grid.shape == (16, 16, 16) and np.allclose(paths[0].physical_points, phys[:3])
    with pytest.raises(ValueError, match="no shape"):
        _io.write_swc(f, [], attributes)


def test_labels_writer_keeps_spacing(tmp_path):
    pytest.importorskip("SimpleITK")
    labels = np.zeros((5, 6, 7), dtype=np.int64)
    labels[1:3, 2:4, 3:6] = 4
    f = str(tmp_path / "regions.nii.gz")
    _io.write_labels(f, labels, {"scale": (2.0, 1.0, 0.5), "translate": (1.0, 2.0, 3.0)})
    im = geo.io.read_image(f)
    assert np.array_equal(im.array, labels) and im.spacing == (2.0, 1.0, 0.5) and im.origin == pytest.approx((1.0, 2.0, 3.0))


def test_sample_data():
    [(vol, meta, kind)] = _io.vessel_tree_3d()
    assert kind == "image" and vol.shape == (64, 96, 96) and meta["scale"] == (1.5, 1.0, 1.0)
    [(img, meta2, _)] = _io.vessels_2d()
    assert img.shape == (256, 256) and "vessels" in meta2["name"]


def test_manifest_is_valid_and_registered():
    npe2 = pytest.importorskip("npe2")
    path = Path(__file__).resolve().parents[1] / "src" / "napari_geodesia" / "napari.yaml"
    manifest = npe2.PluginManifest.from_file(path)
    c = manifest.contributions
    assert {w.display_name for w in c.widgets} == {"Trace vessels", "Geodesic segmentation", "Flatten surface", "Mesh image"}
    assert {s.key for s in c.sample_data} == {"vessels2d", "vessel_tree_3d"}
    assert c.readers[0].accepts_directories and "*.nii.gz" in c.readers[0].filename_patterns
    assert c.readers[1].filename_patterns == ["*.swc"]
    assert {tuple(w.layer_types) for w in c.writers} == {("shapes",), ("labels",)}
    has_napari = importlib.util.find_spec("napari") is not None
    for cmd in c.commands:  # every command resolves to a callable (widgets: where napari is)
        module, _, attr = cmd.python_name.partition(":")
        if "widget" in module and not has_napari:
            continue
        assert callable(getattr(importlib.import_module(module), attr))


def test_swc_reader_gives_editable_layers_that_save_back_to_the_same_nodes(tmp_path):
    pts = [np.array([[2.0, 3.0, 4.0], [2.5, 4.0, 5.0], [3.0, 5.0, 6.0]]), np.array([[2.5, 4.0, 5.5], [6.0, 4.0, 1.0]])]
    attributes = {"scale": (1.5, 1.0, 0.5), "translate": (-10.0, 0.0, -2.0), "metadata": {"geodesia": {"radii": [[1.0, 2.0, 3.0], [0.5, 0.5]]}}}
    f, again = str(tmp_path / "t.swc"), str(tmp_path / "again.swc")
    _io.write_swc(f, pts, attributes)
    assert _io.get_swc_reader(f) is _io.read_swc_layers and _io.get_swc_reader(str(tmp_path / "a.nii.gz")) is None
    assert _io.get_swc_reader([f, str(tmp_path / "b.tif")]) is None
    (shapes, smeta, kind), (nodes, pmeta, pkind) = _io.read_swc_layers(f)
    assert (kind, pkind) == ("shapes", "points") and smeta["name"] == "traces: t" and smeta["shape_type"] == "path"
    phys = [p * attributes["scale"] + attributes["translate"] for p in pts]  # physical, numpy axis order
    assert len(shapes) == 2 and all(np.allclose(a, b, atol=1e-5) for a, b in zip(shapes, phys, strict=True))
    assert smeta["metadata"]["geodesia"]["radii"] == [[1.0, 2.0, 3.0], [0.5, 0.5]]
    assert len(nodes) == 4 and pmeta["size"] > 0 and smeta["edge_width"] > 0  # both ends of each piece
    _io.write_swc(again, shapes, smeta)  # File > Save on the layer read
    assert np.allclose(geo.io.read_swc(again), geo.io.read_swc(f))  # the same nodes, radii and parents


def test_swc_pieces_of_a_2d_tree_and_bad_files(tmp_path):
    f = tmp_path / "tree.swc"
    f.write_text("# a fork\n1 3 0 0 0 1 -1\n2 3 1 0 0 1 1\n3 3 2 0 0 1 2\n4 3 1 1 0 2 2\n5 3 1 2 0 2 4\n")
    pts, radii, ndim = _io.swc_pieces(geo.io.read_swc(f))
    assert ndim == 2 and [p.tolist() for p in pts] == [[[0, 0], [0, 1], [0, 2]], [[1, 1], [2, 1]]]
    assert [r.tolist() for r in radii] == [[1, 1, 1], [2, 2]]
    bad = tmp_path / "bad.swc"
    bad.write_text("1 3 0 0\n")
    with pytest.raises(ValueError, match="line 1"):
        _io.read_swc_layers(str(bad))
    empty = tmp_path / "empty.swc"
    empty.write_text("# nothing\n")
    with pytest.raises(ValueError, match="no node"):
        _io.read_swc_layers(str(empty))
