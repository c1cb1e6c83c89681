"""The mesh codec: round trips, rates, determinism and clean errors on bad data."""

from __future__ import annotations

import doctest
import importlib
import random

import numpy as np
import pytest

from geodesia.meshing import cartoon_image, compress, decompress, image_metric, image_samples, psnr
from geodesia.meshing.codec import MAGIC, VERSION, decode_mesh, encode_mesh
from geodesia.meshing.rangecoder import RangeDecoder, RangeEncoder, contexts
from geodesia.meshing.raster import delaunay_faces
from geodesia.meshing.triangulate import fixed_connectivity


@pytest.fixture(scope="module")
def cartoon() -> np.ndarray:
    return np.round(cartoon_image(64, seed=4)).astype(np.uint8)


@pytest.fixture(scope="module")
def stream(cartoon: np.ndarray) -> bytes:
    return compress(cartoon, 0.4)


def test_range_coder_round_trips_bits_and_integers():
    rng = random.Random(7)
    bits = [int(rng.random() < 0.15) for _ in range(3000)]
    ints = [int(rng.gauss(0, 30)) for _ in range(500)]
    enc, ctx, ictx = RangeEncoder(), contexts(2), contexts(24)
    for i, b in enumerate(bits):
        enc.bit(ctx, i & 1, b)
    for v in ints:
        enc.sint(v, ictx)
    enc.raw(0b1011, 4)
    data = enc.finish()
    assert len(data) < 0.75 * 3000 / 8 + 500 * 1.2  # adaptive: well under a bit per rare bit
    dec, ctx, ictx = RangeDecoder(data), contexts(2), contexts(24)
    assert [dec.bit(ctx, i & 1) for i in range(3000)] == bits
    assert [dec.sint(ictx) for _ in ints] == ints
    assert dec.raw(4) == 0b1011


def test_round_trip_meets_the_rate_and_is_deterministic(cartoon, stream):
    assert abs(8 * len(stream) / cartoon.size - 0.4) <= 0.02 * 0.4
    a, b = decompress(stream), decompress(stream)
    assert a.dtype == np.uint8 and a.shape == cartoon.shape and np.array_equal(a, b)
    assert compress(cartoon, 0.4) == stream  # the encoder is deterministic too
    assert psnr(a, cartoon) > 36.0  # measured 39.4 (32.9 without the relocation)


def test_the_encoder_measures_what_the_decoder_returns(cartoon, stream):
    f = cartoon.astype(np.float64)
    pts = image_samples(image_metric(f, 60), 60).points.astype(float)
    m = fixed_connectivity(f, flip_rounds=6)(pts, delaunay_faces(pts))
    e = encode_mesh(f, m.points, m.faces, 26)
    assert e.n_vertices == 60
    np.testing.assert_array_equal(decompress(e.data).astype(float), np.clip(e.image, 0, 255))  # flags 0: float out
    dp, df, dv, _ = decode_mesh(e.data)
    assert np.array_equal(dp, e.points) and np.array_equal(df, e.faces) and np.array_equal(dv, e.values)
    keys = {tuple(sorted(t)) for t in (np.argsort(np.lexsort(e.points.T[::-1]))[df]).tolist()}
    assert keys == {tuple(sorted(t)) for t in (np.argsort(np.lexsort(m.points.T[::-1]))[m.faces]).tolist()}  # the mesh itself
    pts, _, _, hdr = decode_mesh(stream)
    assert hdr["shape"] == cartoon.shape and len(pts) == hdr["n"] + 4
    assert {(0, 0), (0, 63), (63, 0), (63, 63)} <= {tuple(p) for p in pts.astype(int).tolist()}


def test_float_images_keep_their_range():
    img = cartoon_image(48, seed=5) / 255.0 * 3.0 - 1.0
    out = decompress(compress(img, 0.5))
    assert out.dtype == np.float64
    assert img.min() - 1e-6 <= out.min() and out.max() <= img.max() + 1e-6
    assert psnr(out, img, peak=4.0) > 24.0


def test_constant_image_costs_only_a_header_and_the_corners():
    data = compress(np.full((40, 50), 77, dtype=np.uint8), 0.5)
    assert len(data) < 20  # more vertices would not lower the error: the encoder stops at 4
    out = decompress(data)
    assert np.abs(out.astype(int) - 77).max() <= 4  # within half a quantiser step (and the rounding)


def test_truncation_at_any_byte_is_a_clean_error(stream):
    for k in range(len(stream)):
        with pytest.raises(ValueError, match="data: "):
            decompress(stream[:k])
    with pytest.raises(ValueError, match="trailing"):
        decompress(stream + b"\0")


def test_wrong_magic_version_and_flags_are_named(stream):
    with pytest.raises(ValueError, match="magic"):
        decompress(b"XX" + stream[2:])
    with pytest.raises(ValueError, match="version"):
        decompress(MAGIC + bytes([VERSION + 1]) + stream[3:])
    with pytest.raises(ValueError, match="flags"):
        decompress(stream[:3] + bytes([0x80]) + stream[4:])
    with pytest.raises(TypeError, match="data"):
        decompress("GT")


def test_corrupt_payloads_never_crash(stream):
    rng = np.random.default_rng(0)
    for _ in range(25):
        bad = bytearray(stream)
        i = int(rng.integers(10, len(bad)))
        bad[i] ^= int(rng.integers(1, 256))
        try:
            out = decompress(bytes(bad))
        except ValueError as e:
            assert str(e).startswith(("data:", "faces:"))
        else:
            assert out.shape == (64, 64)


def test_bad_arguments(cartoon):
    with pytest.raises(ValueError, match="bpp"):
        compress(cartoon, 0)
    with pytest.raises(ValueError, match="image"):
        compress(np.zeros(10), 0.1)
    with pytest.raises(TypeError, match="image"):
        compress(np.zeros((8, 8), dtype=bool), 0.1)


@pytest.mark.parametrize("module", ["rangecoder", "codec", "compare", "flips", "raster", "imagemesh", "metrics", "domain",
                                    "triangulate", "cartoon"])  # fmt: skip
def test_docstring_examples_run(module):
    result = doctest.testmod(importlib.import_module(f"geodesia.meshing.{module}"), optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0 and result.attempted > 0


def test_rates_land_within_two_percent_with_the_relocation():
    for seed in range(4):  # small streams (100-400 bytes): a vertex is several bytes, the quantiser fills the rest
        img = np.clip(np.round(cartoon_image(64, seed=seed)), 0, 255).astype(np.uint8)
        for bpp in (0.2, 0.3, 0.5, 0.8):
            data = compress(img, bpp)
            assert abs(8 * len(data) / img.size - bpp) <= 0.02 * bpp, (seed, bpp, len(data))


def test_a_header_announcing_more_vertices_than_the_payload_can_hold_is_refused():
    # 16384 x 16384, step 4, every pixel a vertex, a 3-byte payload: refused before any decoding
    data = MAGIC + bytes([VERSION, 0]) + bytes([0x80, 0x80, 0x01]) * 2 + bytes([4]) + bytes([0xFC, 0xFF, 0xFF, 0x7F]) + bytes([3, 0, 0, 0])
    with pytest.raises(ValueError, match="cannot fit in 3 payload bytes"):
        decompress(data)


def test_compress_reports_progress_and_stops_when_told(cartoon):
    seen: list[float] = []
    assert compress(cartoon, 0.4, progress=seen.append) == compress(cartoon, 0.4)  # the same stream
    assert seen[0] == 0.0 and seen[-1] == 1.0 and all(b >= a for a, b in zip(seen, seen[1:], strict=False))
    assert len(seen) > 10  # stages and the relocation's rounds

    class Stop(Exception):
        pass

    def stop(fraction: float) -> None:
        if fraction > 0.5:
            raise Stop

    with pytest.raises(Stop):
        compress(cartoon, 0.4, progress=stop)
