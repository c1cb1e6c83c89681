"""The lazy vesselness (issue 22): windows equal to the whole-volume filter, traces equal to
the in-memory ones, only the tiles near a trace computed, the cache bounded, zarr / dask /
memmap inputs, and clear errors."""

from __future__ import annotations

import numpy as np
import pytest

import geodesia
from geodesia.metrics import LazyVesselness, vesselness

# the test tubes are wider than the largest scale's radius: tracing warns, as it should
pytestmark = pytest.mark.filterwarnings("ignore:radii:UserWarning")


def tube(shape: tuple[int, ...], wiggle: float = 4.0) -> np.ndarray:
    """A bright tube along the last axis (a wavy bar in 2-D), plus mild noise."""
    idx = np.indices(shape).astype(float)
    x = idx[-1]
    c = [n / 2 for n in shape[:-1]]
    d2 = (idx[-2] - c[-1] - wiggle * np.sin(x / 17)) ** 2
    if len(shape) == 3:
        d2 = d2 + (idx[0] - c[0]) ** 2
    rng = np.random.default_rng(0)
    return 200 * np.exp(-d2 / 6.0) + rng.normal(0, 4, shape)


class CountingArray:
    """An array that records the voxels read through it (a stand-in for a zarr store)."""

    def __init__(self, arr: np.ndarray) -> None:
        self.arr, self.shape, self.dtype, self.read = arr, arr.shape, arr.dtype, 0

    def __getitem__(self, key: tuple[slice, ...]) -> np.ndarray:
        out = self.arr[key]
        self.read += out.size
        return out


@pytest.mark.parametrize(
    "shape,spacing,kw",
    [
        ((40, 30, 90), (1.5, 1.0, 0.8), {}),
        ((40, 30, 90), 1.0, {"bright": False, "method": "sato"}),
        ((70, 150), (0.7, 1.0), {"sigmas": [1, 2, 4]}),
    ],
)
def test_windows_equal_the_whole_volume_filter(shape, spacing, kw):
    """Each tile is filtered with the kernels' halo, so any box reads what the whole-volume
    cost holds there, bit for bit (same gamma and vmax)."""
    vol = tube(shape)
    if kw.get("bright") is False:
        vol = -vol
    kw = {"sigmas": [1.0, 2.0], **kw}
    lazy = LazyVesselness(vol, spacing=spacing, tile=16, **kw)
    rng = np.random.default_rng(1)
    first = True
    for _ in range(6):
        lo = rng.integers(0, np.array(shape) - 4)
        hi = np.minimum(lo + rng.integers(4, 40, len(shape)), shape)
        w = lazy.window(lo, hi)
        if first:  # the whole-volume cost with the lazy metric's normalisation
            full = vesselness(vol, spacing=spacing, gamma=lazy.gamma, vmax=lazy.vmax, **kw)
            first = False
        box = tuple(slice(int(a), int(b)) for a, b in zip(lo, hi, strict=True))
        np.testing.assert_array_equal(w.cost, full.cost[box])
        np.testing.assert_array_equal(w.radius, full.radius[box])
        assert w.spacing == full.spacing
        np.testing.assert_allclose(w.grid.origin, full.grid.to_physical(lo[None].astype(float))[0])


def test_gamma_and_vmax_are_fixed_by_the_first_box_unless_given():
    vol = tube((30, 30, 120))
    lazy = LazyVesselness(vol, sigmas=[1, 2], tile=16)
    assert lazy.gamma is None and lazy.vmax is None
    lazy.window([0, 0, 0], [30, 30, 40])
    g, v = lazy.gamma, lazy.vmax
    assert g > 0 and v > 0
    lazy.window([0, 0, 60], [30, 30, 120])
    assert (lazy.gamma, lazy.vmax) == (g, v)
    given = LazyVesselness(vol, sigmas=[1, 2], gamma=3.0, vmax=0.5)
    given.window([0, 0, 0], [8, 8, 8])
    assert (given.gamma, given.vmax) == (3.0, 0.5)


def test_calibrate_makes_the_costs_independent_of_the_read_order():
    vol = tube((30, 30, 160))
    a, b = (LazyVesselness(vol, sigmas=[1, 2], tile=16) for _ in range(2))
    a.window([0, 0, 0], [30, 30, 40])  # a read first near one end, b near the other
    b.window([0, 0, 120], [30, 30, 160])
    assert (a.gamma, a.vmax) != (b.gamma, b.vmax)
    ga, va = a.calibrate(samples=8, size=24)
    assert (b.calibrate(samples=8, size=24)) == (ga, va) == (a.gamma, a.vmax)
    assert a.cached_bytes == 0  # tiles of the former normalisation dropped
    box = ([4, 4, 50], [26, 26, 90])
    np.testing.assert_array_equal(a.window(*box).cost, b.window(*box).cost)
    # vmax is the largest response in the sample boxes: their cheapest voxel costs 1 / (eps + 1)
    assert len(a.calibration_boxes) == 8 and a.calibration_boxes == b.calibration_boxes
    assert all(np.all(np.array(hi) - np.array(lo) == np.minimum(24, vol.shape)) for lo, hi in a.calibration_boxes)
    cheapest = min(float(a.window(lo, hi).cost.min()) for lo, hi in a.calibration_boxes)
    assert cheapest == pytest.approx(1 / 1.01, rel=1e-12)
    assert float(a.window([0, 0, 0], [30, 30, 160]).cost.min()) >= cheapest * (1 - 1e-12)
    # blank boxes are skipped: a volume blank but for one short tube still calibrates on it
    sparse = np.zeros((64, 64, 64))
    sparse[28:36, 28:36, 20:44] = tube((8, 8, 24))
    g, v = LazyVesselness(sparse, sigmas=[1, 2]).calibrate(samples=2, size=16)
    assert g is not None and v is not None
    # given values are kept
    d = LazyVesselness(vol, sigmas=[1, 2], gamma=3.0)
    g, v = d.calibrate(samples=1, size=16)
    assert g == 3.0 and v > 0
    assert LazyVesselness(vol, sigmas=[1, 2], gamma=3.0, vmax=0.25).calibrate() == (3.0, 0.25)
    # a blank volume: nothing responds, vmax left to the first box that does
    assert LazyVesselness(np.zeros((20, 20, 20)), sigmas=[1]).calibrate(samples=1, size=8) == (None, None)
    with pytest.raises(ValueError, match="samples"):
        a.calibrate(samples=0)
    with pytest.raises(ValueError, match="size"):
        a.calibrate(size=4)


def test_cached_tiles_inside_the_missing_ones_are_not_filtered_again():
    vol = tube((24, 160, 160))
    lazy = LazyVesselness(vol, sigmas=[1], tile=16)
    lazy.window([0, 32, 32], [24, 128, 128])  # the centre: 6 x 6 tiles (of 16) in y, x
    inner = lazy.computed
    w = lazy.window([0, 16, 16], [24, 144, 144])  # a ring of missing tiles around them
    assert lazy.computed - inner == 24 * (128 * 128 - 96 * 96)  # the four sides of the ring, not the whole box
    full = vesselness(vol, sigmas=[1], gamma=lazy.gamma, vmax=lazy.vmax)
    np.testing.assert_array_equal(w.cost, full.cost[:, 16:144, 16:144])
    small = LazyVesselness(vol, sigmas=[1], tile=16)
    small.window([0, 64, 64], [24, 96, 96])  # 2 x 2 cached tiles: cutting around them would read more (halos)
    before = small.computed
    small.window([0, 16, 16], [24, 144, 144])
    assert small.computed - before == 24 * 128 * 128


def test_a_lazy_trace_equals_the_in_memory_trace():
    vol = tube((36, 40, 220))
    pts = [[18, 20, 10], [18, 20, 120], [18, 21, 200]]
    lazy = LazyVesselness(vol, sigmas=[1, 2], spacing=(1.2, 1.0, 1.0), tile=24)
    a = geodesia.minimal_path(lazy, pts, roi="auto", snap=1.5)
    m = vesselness(vol, sigmas=[1, 2], spacing=(1.2, 1.0, 1.0), gamma=lazy.gamma, vmax=lazy.vmax)
    b = geodesia.minimal_path(m, pts, roi="auto", snap=1.5)
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.radii, b.radii)
    assert a.geodesic_length == b.geodesic_length
    np.testing.assert_array_equal(a.waypoints, b.waypoints)
    # roi=None on a windowed metric: the WINDOW_MARGIN box, grown while the path touches it
    c = geodesia.minimal_path(lazy, pts, snap=1.5)
    d = geodesia.minimal_path(m, pts, roi=16, snap=1.5)
    np.testing.assert_array_equal(c.points, d.points)


def test_a_trace_reads_and_filters_only_the_tiles_near_it():
    vol = tube((24, 32, 640))
    src = CountingArray(vol)
    lazy = LazyVesselness(src, sigmas=[1, 2], tile=16)
    geodesia.minimal_path(lazy, [[12, 16, 300], [12, 16, 360]], roi=12)
    first = lazy.computed
    assert first <= 0.25 * vol.size and src.read <= 0.35 * vol.size
    read = src.read
    geodesia.minimal_path(lazy, [[12, 16, 310], [12, 16, 350]], roi=12)  # inside the cached tiles
    assert lazy.computed == first and src.read == read and lazy.hits > 0


def test_the_cache_stays_within_its_bound():
    vol = tube((16, 16, 400))
    lazy = LazyVesselness(vol, sigmas=[1], tile=8, cache_bytes=1 << 20)
    for x in range(0, 380, 20):
        lazy.window([0, 0, x], [16, 16, x + 20])
        assert lazy.cached_bytes <= 1 << 20
    assert "LazyVesselness(shape=(16, 16, 400)" in repr(lazy)
    with pytest.raises(ValueError, match="cache_bytes"):
        lazy.window([0, 0, 0], [16, 16, 400])  # 1.2 MiB of tiles at once


def test_zarr_dask_and_memmap_inputs_give_the_same_windows(tmp_path):
    import dask.array as da
    import zarr

    vol = tube((20, 24, 64)).astype(np.float32)
    z = zarr.create_array(store=str(tmp_path / "v.zarr"), shape=vol.shape, chunks=(8, 8, 8), dtype=np.float32)
    z[...] = vol
    mm = np.lib.format.open_memmap(tmp_path / "v.npy", mode="w+", dtype=np.float32, shape=vol.shape)
    mm[...] = vol
    ref = LazyVesselness(vol, sigmas=[1, 2], gamma=5.0, vmax=0.5).window([2, 3, 4], [18, 20, 60]).cost
    for src in (z, da.from_array(vol, chunks=8), mm):
        got = LazyVesselness(src, sigmas=[1, 2], gamma=5.0, vmax=0.5).window([2, 3, 4], [18, 20, 60]).cost
        np.testing.assert_array_equal(got, ref)


def test_vesselness_lazy_spelling_and_what_march_needs():
    vol = tube((20, 20, 60))
    lazy = vesselness(vol, [1, 2], lazy=True, spacing=0.5)
    assert isinstance(lazy, LazyVesselness) and lazy.spacing == (0.5, 0.5, 0.5)
    with pytest.raises(ValueError, match="targets, max_distance"):
        geodesia.march(lazy, [[10, 10, 10]])  # would cover the whole grid
    with pytest.raises(ValueError, match="fast marching only"):
        geodesia.march(lazy, [[10, 10, 10]], max_distance=1.0, method="iterative")
    with pytest.raises(TypeError, match="mask"):
        geodesia.march(lazy, [[10, 10, 10]], max_distance=1.0, mask=np.ones(vol.shape, bool))
    with pytest.raises(TypeError, match="boolean seed region"):
        geodesia.march(lazy, np.ones(vol.shape, bool), max_distance=1.0)
    with pytest.raises(ValueError, match="spacing"):
        geodesia.march(lazy, [[10, 10, 10]], max_distance=1.0, spacing=2.0)
    with pytest.raises(TypeError, match="lazy"):
        vesselness(vol, [1, 2], lazy="yes")


@pytest.mark.parametrize("stop", ["max_distance", "targets"])
def test_march_on_a_lazy_metric_equals_the_whole_volume_march_where_it_went(stop):
    """The front marches in a box grown until it stops inside: its values equal the whole
    volume's march wherever it accepted, and it filters a fraction of the volume."""
    vol = tube((40, 40, 480))
    lazy = LazyVesselness(vol, sigmas=[1, 2], tile=16)
    lazy.calibrate(samples=1, size=24)
    full_metric = vesselness(vol, sigmas=[1, 2], gamma=lazy.gamma, vmax=lazy.vmax)
    seeds = [[20, 20, 100.5]]
    kw = {"max_distance": 20.0} if stop == "max_distance" else {"targets": [[20, 21, 160]]}
    front = geodesia.march(lazy, seeds, labels=True, **kw)
    whole = geodesia.march(full_metric, seeds, labels=True, **kw)
    (lo, hi) = front.box
    box = tuple(slice(a, b) for a, b in zip(lo, hi, strict=True))
    assert front.stop == whole.stop == stop
    assert front.shape == tuple(b - a for a, b in zip(lo, hi, strict=True)) and front.shape != vol.shape
    np.testing.assert_allclose(front.seeds, np.asarray(seeds) - lo)
    np.testing.assert_allclose(front.metric.grid.origin, lo)  # spacing 1, origin 0: physical = index
    got = front.reached
    np.testing.assert_array_equal(got, whole.reached[box])  # accepted the same points ...
    np.testing.assert_allclose(front.distance[got], whole.distance[box][got], rtol=1e-12, atol=0)  # ... with the same values
    np.testing.assert_array_equal(front.labels[got], whole.labels[box][got])
    assert whole.reached.sum() == got.sum()  # and none outside the box
    assert lazy.computed < vol.size / 2  # measured: 1/3 (max_distance), 0.4 (targets)
    if stop == "targets":  # the path descends the box's front to the seed, as on the whole grid
        a = front.geodesic(np.array([20, 21, 160]) - lo)
        b = whole.geodesic([20, 21, 160])
        np.testing.assert_allclose(a.points + lo, b.points, atol=1e-9)
    assert repr(front).endswith(f"box={front.box})")


@pytest.mark.parametrize(
    "args,kw,err,name",
    [
        ([[1, 2], [3, 4]], {}, TypeError, "image"),
        (np.zeros((4, 4, 4, 4)), {}, ValueError, "image"),
        (np.zeros((8, 8), dtype=complex), {}, TypeError, "image"),
        (np.zeros((8, 8)), {"tile": 4}, ValueError, "tile"),
        (np.zeros((8, 8)), {"cache_bytes": 100}, ValueError, "cache_bytes"),
        (np.zeros((8, 8)), {"method": "hessian"}, ValueError, "method"),
        (np.zeros((8, 8)), {"vmax": -1}, ValueError, "vmax"),
    ],
)
def test_bad_arguments_name_themselves(args, kw, err, name):
    with pytest.raises(err, match=name):
        LazyVesselness(args, **kw)


def test_bad_windows_and_bad_blocks_are_errors():
    vol = tube((16, 16, 40))
    lazy = LazyVesselness(vol, [1])
    for lo, hi in (([0, 0], [4, 4]), ([0, 0, 5], [4, 4, 5]), ([0, 0, -1], [4, 4, 4]), ([0, 0, 0], [4, 4, 41]),
                   ([0, 0, 0.5], [4, 4, 4])):  # fmt: skip
        with pytest.raises(ValueError, match="lo, hi"):
            lazy.window(lo, hi)
    bad = vol.copy()
    bad[8, 8, 30] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        LazyVesselness(bad, [1]).window([0, 0, 20], [16, 16, 40])


def test_a_blank_first_box_leaves_vmax_to_the_first_box_that_responds():
    """A first window on empty chunks (zeros: no response) must not fix vmax at a default:
    the tube's own window sets it, and the costs equal the whole-volume ones."""
    vol = tube((24, 24, 200))
    vol[:, :, :60] = 0.0  # the first window reads only zeros
    lazy = LazyVesselness(vol, sigmas=[1, 2], tile=16, method="sato")
    blank = lazy.window([0, 0, 0], [24, 24, 20])
    assert lazy.vmax is None and np.all(blank.cost == blank.cost.flat[0])
    w = lazy.window([0, 0, 120], [24, 24, 160])
    assert lazy.vmax is not None and lazy.vmax > 1.0  # Sato responses are in image units
    full = vesselness(vol, [1, 2], method="sato", vmax=lazy.vmax)
    np.testing.assert_array_equal(w.cost, full.cost[:, :, 120:160])


def test_a_tile_larger_than_the_cache_is_refused_up_front():
    with pytest.raises(ValueError, match="tile, cache_bytes"):
        LazyVesselness(np.zeros((64, 64, 64)), [1], tile=64, cache_bytes=1 << 20)


def test_ome_zarr_axes_by_type_and_length_one_time_axes_are_dropped(tmp_path):
    import zarr

    from geodesia.io import read_image

    vol = tube((1, 12, 16, 20)).astype(np.float32)
    group = zarr.open_group(str(tmp_path / "t.zarr"), mode="w")
    axes = [{"name": "time", "type": "time"}, {"name": "z", "type": "space"}, {"name": "y", "type": "space"},
            {"name": "x", "type": "space"}]  # fmt: skip
    ds = [{"path": "0", "coordinateTransformations": [{"type": "scale", "scale": [1.0, 2.0, 0.5, 0.5]}]}]
    group.attrs["ome"] = {"version": "0.5", "multiscales": [{"axes": axes, "datasets": ds,
                          "coordinateTransformations": [{"type": "scale", "scale": [1.0, 1.0, 2.0, 2.0]}]}]}  # fmt: skip
    group.create_array("0", shape=vol.shape, chunks=(1, 8, 8, 8), dtype=np.float32)[...] = vol
    im = read_image(tmp_path / "t.zarr")
    assert im.shape == (12, 16, 20) and im.spacing == (2.0, 1.0, 1.0) and im.chunked
    np.testing.assert_array_equal(np.asarray(im.array), vol[0])  # loading the whole view
    np.testing.assert_array_equal(im.array[2:5, :, 3], vol[0, 2:5, :, 3])
