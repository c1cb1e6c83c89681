"""The command line on zarr stores: `trace` reads them lazily (only the boxes around the
trace), the other commands read them whole and refuse one too big for memory up front."""

from __future__ import annotations

import numpy as np
import tifffile
import zarr

from geodesia.io.chunked import write_zarr

from .conftest import run_cli


def _tube_store(path):
    z, y, x = np.mgrid[:24, :32, :120]
    vol = (200 * np.exp(-((y - 16.0 - 3 * np.sin(x / 15)) ** 2 + (z - 12.0) ** 2) / 6.0)).astype(np.uint8)
    write_zarr(path, vol, spacing=(1.0, 0.8, 0.8), chunks=16)
    return vol


def test_trace_reads_a_zarr_store_and_refuses_roi_none(tmp_path):
    _tube_store(tmp_path / "t.zarr")
    rc, out, err = run_cli("trace", tmp_path / "t.zarr", "--points", "12,16,5", "12,16,110", "--sigmas", "1,2", "-o", tmp_path / "t.swc")
    assert rc == 0, err
    rows = [r for r in (tmp_path / "t.swc").read_text().splitlines() if not r.startswith("#")]
    xyz = np.array([[float(v) for v in r.split()[2:5]] for r in rows])
    assert abs(xyz[0, 0] - 5 * 0.8) < 1e-6 and abs(xyz[-1, 0] - 110 * 0.8) < 1e-6  # physical x, spacing kept
    rc, _, err = run_cli("trace", tmp_path / "t.zarr", "--points", "12,16,5", "12,16,110", "--roi", "none", "-o", tmp_path / "u.swc")
    assert rc == 2 and "--roi none" in err and not (tmp_path / "u.swc").exists()


def test_other_commands_read_a_small_store_whole_and_refuse_a_huge_one(tmp_path):
    _tube_store(tmp_path / "t.zarr")
    rc, _, err = run_cli("distance", tmp_path / "t.zarr", "--seeds", "12,16,5", "-o", tmp_path / "d.tif")
    assert rc == 0, err
    zarr.create_array(store=str(tmp_path / "big.zarr"), shape=(4096, 4096, 4096), chunks=(64, 64, 64), dtype=np.uint8)
    rc, _, err = run_cli("distance", tmp_path / "big.zarr", "--seeds", "1,1,1", "-o", tmp_path / "e.tif")
    assert rc == 1 and "do not fit in memory" in err and "geodesia trace" in err and not (tmp_path / "e.tif").exists()


def test_trace_prints_the_normalisation_and_calibrate_makes_it_independent_of_the_points(tmp_path):
    _tube_store(tmp_path / "t.zarr")
    swc = tmp_path / "t.swc"

    def trace(*points, extra=()):
        rc, out, err = run_cli("trace", tmp_path / "t.zarr", "--points", *points, "--sigmas", "1,2", "-o", swc, *extra)
        assert rc == 0, err
        line = [r for r in out.splitlines() if "lazy vesselness" in r]
        assert len(line) == 1, out
        return line[0].split("lazy vesselness ")[1], swc.read_text()

    # from the first box read: the normalisation depends on where the trace starts
    left, _ = trace("12,16,5", "12,16,40")
    right, _ = trace("12,16,80", "12,16,115")
    assert left != right and left.startswith("--gamma ")
    # calibrated: the same for any points, and given back it reproduces the trace exactly
    a, _ = trace("12,16,5", "12,16,40", extra=("--calibrate", "8"))
    b, first = trace("12,16,80", "12,16,115", extra=("--calibrate", "8"))
    assert a == b
    c, again = trace("12,16,80", "12,16,115", extra=tuple(b.split()))
    assert c == b and again == first
    # the flags are for stores only, and --calibrate counts boxes
    rc, _, err = run_cli("trace", tmp_path / "t.zarr", "--points", "12,16,5", "12,16,40", "--calibrate", "-1", "-o", swc)
    assert rc == 2 and "--calibrate" in err
    tifffile.imwrite(tmp_path / "v.tif", np.zeros((8, 8, 8), np.uint8))
    rc, _, err = run_cli("trace", tmp_path / "v.tif", "--points", "1,1,1", "5,5,5", "--vmax", "0.5", "-o", swc)
    assert rc == 2 and "zarr store or a TIFF only" in err


def test_a_tiff_is_traced_lazily_with_lazy_and_equals_the_zarr_trace(tmp_path):
    vol = _tube_store(tmp_path / "t.zarr")
    tifffile.imwrite(tmp_path / "t.tif", vol, imagej=True, resolution=(1 / 0.8, 1 / 0.8), metadata={"spacing": 1.0})
    pts = ("--points", "12,16,5", "12,16,110", "--sigmas", "1,2")
    rc, out, err = run_cli("trace", tmp_path / "t.zarr", *pts, "--calibrate", "4", "-o", tmp_path / "z.swc")
    assert rc == 0, err
    norm = out.split("lazy vesselness ")[1].splitlines()[0].split()
    rc, out, err = run_cli("trace", tmp_path / "t.tif", *pts, "--lazy", *norm, "-o", tmp_path / "t.swc")
    assert rc == 0, err
    assert "lazy vesselness" in out  # read lazily: the store's normalisation printed
    assert (tmp_path / "t.swc").read_text() == (tmp_path / "z.swc").read_text()
    # without --lazy a small TIFF is read whole (no lazy normalisation line), and --lazy needs a TIFF or store
    rc, out, err = run_cli("trace", tmp_path / "t.tif", *pts, "-o", tmp_path / "u.swc")
    assert rc == 0 and "lazy vesselness" not in out, err
    import SimpleITK as sitk

    sitk.WriteImage(sitk.GetImageFromArray(vol), str(tmp_path / "t.nii.gz"))
    rc, _, err = run_cli("trace", tmp_path / "t.nii.gz", *pts, "--lazy", "-o", tmp_path / "v.swc")
    assert rc == 2 and "--lazy" in err


def test_distance_on_a_store_too_big_for_memory_marches_a_box_with_max_distance(tmp_path):
    big = zarr.create_array(store=str(tmp_path / "big.zarr"), shape=(4096, 4096, 4096), chunks=(64, 64, 64), dtype=np.uint8)
    big[2000:2010, 3000:3010, 1000:1030] = 200  # a short bright bar; the rest never written (0)
    out = tmp_path / "d.nii.gz"
    rc, _, err = run_cli("distance", tmp_path / "big.zarr", "--seeds", "2005,3005,1010", "--max-distance", "12",
                         "--kind", "vesselness", "--sigmas", "1,2", "-o", out)  # fmt: skip
    assert rc == 0, err
    from geodesia.io import read_image

    d = read_image(out)
    assert d.shape != big.shape and max(d.shape) < 200  # a box around the seed, not the volume
    seed_index = np.round((np.array([2005.0, 3005.0, 1010.0]) - np.array(d.origin)) / np.array(d.spacing)).astype(int)
    assert d.array[tuple(seed_index)] == 0.0  # the seed, placed by the output's origin
    reached = d.array >= 0
    assert 0 < reached.sum() < d.array.size and d.array.max() <= 12
    rc, _, err = run_cli("distance", tmp_path / "big.zarr", "--seeds", "2005,3005,1010", "--max-distance", "12", "-o", out)
    assert rc == 2 and "lazy vesselness only" in err  # the default kind (intensity) is not lazy
