"""An image codec on anisotropic geodesic triangulations: :func:`compress` and
:func:`decompress`.

The encoder samples the image by farthest points under its sizing field (from the four
corners; any prefix of the sampling is a sampling with fewer points), meshes the samples
(their Delaunay triangulation with the flips that lower the L2 error), searches the vertex
count for each of a few quantisers (secant steps on the coded size) and keeps the best
PSNR within the rate; then it relocates the vertices on the pixel grid
(:func:`~geodesia.meshing.relocate.relocate_vertices`, flips and refits between moves) and
fills the budget again with the next samples. The stream holds the positions, the mesh (as
edge flips from the Delaunay triangulation of the positions, which the decoder rebuilds)
and the quantised L2-optimal values; the encoder renders what the decoder will, so what it
measures is what the decoder returns.

Format (version 2), all integers unsigned LEB128 varints unless said::

    magic    2 bytes  b"GT"
    version  1 byte   2
    flags    1 byte   bit 0: value range stored (else 8-bit data, range [0, 255]);
                      bit 1: the original was uint8 (decompress returns uint8)
    height, width     varints (>= 2 each)
    lo, hi            2 x float32 little-endian, only with flag bit 0
    step     1 byte   quantiser step in units of 1/4 (of the [0, 255] scale), >= 1
    n                 varint, vertices besides the four corners
    length            varint, bytes of the payload that follows (the whole rest)
    payload           range coded: the n positions (kd-tree counts), the mesh (rounds of
                      edge flips from the Delaunay triangulation of the corners and the
                      positions), then the n + 4 quantised values (corners first), each
                      predicted from its decoded neighbours; see geodesia.meshing.streams

The rate is ``8 * len(data) / (height * width)`` bits per pixel, header included.
"""

from __future__ import annotations

import struct
from collections.abc import Callable

import numpy as np

from .._validate import as_int
from .metrics import image_metric
from .rangecoder import RangeDecoder, RangeEncoder
from .raster import delaunay_faces, fit_p1, rasterize, render_p1
from .relocate import relocate_vertices
from .streams import (
    decode_connectivity,
    decode_points,
    decode_values,
    encode_connectivity,
    encode_points,
    encode_values,
    mesh_neighbours,
)
from .triangulate import MeshFit, fixed_connectivity, image_samples, insert_vertices

__all__ = ["Encoded", "compress", "decode_mesh", "decompress", "encode_mesh"]

MAGIC = b"GT"
VERSION = 2
_STEPS = (12, 18, 26, 36, 52)  # quantisers searched (quarter units of [0, 255])
_BITS_PER_VERTEX = 16.0  # first guess of the rate search (measured 15-19 on 256^2)
_MAX_VERTICES_PER_BYTE = 400  # a decoder's bound: 8 / 0.022 bits, the cheapest value
_ROOM = 0.8  # the relocation starts from this share of the vertex count the search found


def _varint(v: int) -> bytes:
    out = bytearray()
    while True:
        b = v & 0x7F
        v >>= 7
        out.append(b | (0x80 if v else 0))
        if not v:
            return bytes(out)


def _read_varint(data: bytes, pos: int, name: str) -> tuple[int, int]:
    v = shift = 0
    while True:
        if pos >= len(data):
            raise ValueError(f"data: truncated header (in the {name} field)")
        b = data[pos]
        pos += 1
        v |= (b & 0x7F) << shift
        shift += 7
        if not b & 0x80:
            return v, pos
        if shift > 63:
            raise ValueError(f"data: corrupt header (the {name} field is too long)")


def _corners(h: int, w: int) -> np.ndarray:
    return np.array([[0, 0], [0, w - 1], [h - 1, 0], [h - 1, w - 1]], dtype=np.int64)


class Encoded:
    """One encoding: the bytes and what the decoder will return (its mesh, the values on
    the [0, 255] scale, the image) and that image's squared error."""

    __slots__ = ("data", "error", "faces", "image", "n_vertices", "points", "step", "values")

    def __init__(self, data: bytes, image: np.ndarray, points: np.ndarray, faces: np.ndarray, values: np.ndarray,
                 step: int, error: float) -> None:  # fmt: skip
        self.data, self.image, self.step, self.error = data, image, step, error
        self.points, self.faces, self.values, self.n_vertices = points, faces, values, len(points)

    def __repr__(self) -> str:
        return f"Encoded({len(self.data)} bytes, {self.n_vertices} vertices, step {self.step / 4:g})"


def _header(shape: tuple[int, int], flags: int, lohi: tuple[float, float] | None, step: int, n: int, length: int) -> bytes:
    h = MAGIC + bytes([VERSION, flags]) + _varint(shape[0]) + _varint(shape[1])
    if flags & 1:
        h += struct.pack("<2f", *lohi)
    return h + bytes([step]) + _varint(n) + _varint(length)


def encode_mesh(f255: np.ndarray, points: np.ndarray, faces: np.ndarray, step: int, *, flags: int = 0,
                lohi: tuple[float, float] | None = None, values: np.ndarray | None = None) -> Encoded:  # fmt: skip
    """Encode the image ``f255`` (values on the [0, 255] scale) on the triangulation
    ``faces`` of ``points`` (distinct grid points, the four corners first) with quantiser
    ``step`` (quarter units): the values are the L2 fit on the mesh the decoder builds
    (``values``: that fit on ``faces``, when the caller has it)."""
    shape = f255.shape
    enc = RangeEncoder()
    order = encode_points(enc, np.asarray(points[4:], dtype=np.int64), shape)
    perm = np.r_[np.arange(4), 4 + order]
    inverse = np.empty(len(perm), dtype=np.int64)
    inverse[perm] = np.arange(len(perm))
    pts = np.asarray(points, dtype=np.float64)[perm]
    wanted = inverse[np.asarray(faces, dtype=np.int64)]
    faces = encode_connectivity(enc, pts, wanted)
    r = rasterize(pts, faces, shape)
    q = step / 4.0
    fit = values[perm] if values is not None and np.array_equal(faces, wanted) else fit_p1(r, f255)
    qv = np.round(np.clip(fit, 0, 255) / q).astype(np.int64)
    encode_values(enc, qv, mesh_neighbours(faces, len(pts)), round(128 / q))
    recon = np.clip(render_p1(r, qv * q), 0, 255)
    payload = enc.finish()
    data = _header(shape, flags, lohi, step, len(pts) - 4, len(payload)) + payload
    return Encoded(data, recon, pts, faces, qv * q, step, float(np.sum((recon - f255) ** 2)))


def _as_input(image: object) -> tuple[np.ndarray, int, tuple[float, float] | None]:
    a = np.asarray(image)
    if a.ndim != 2 or min(a.shape) < 2:
        raise ValueError(f"image: expected a 2-D array of at least 2 x 2 pixels, got shape {a.shape}")
    if not (np.issubdtype(a.dtype, np.integer) or np.issubdtype(a.dtype, np.floating)) or a.dtype == bool:
        raise TypeError(f"image: expected integer or float pixels, got {a.dtype}")
    f = a.astype(np.float64)
    if not np.isfinite(f).all():
        raise ValueError("image: NaN or infinite values")
    if a.dtype == np.uint8:
        return f, 2, None
    lo, hi = float(np.float32(f.min())), float(np.float32(f.max()))
    scale = 255.0 / (hi - lo) if hi > lo else 0.0
    return (f - lo) * scale, 1, (lo, hi)


def compress(image: object, bpp: float = 0.1, *, steps: tuple[int, ...] = _STEPS, max_vertices: int | None = None,
             optimize: int = 20, progress: Callable[[float], None] | None = None) -> bytes:  # fmt: skip
    """Compress a grey image to about ``bpp`` bits per pixel (within 2 %, header
    included, for streams of 100 bytes and more; less when fewer bytes are exact).

    Parameters
    ----------
    image : array_like (h, w)
        uint8 (coded on [0, 255]) or any real values (their range is stored).
    bpp : float
        Target rate, bits per pixel (> 0).
    steps : tuple of int
        Quantiser steps searched, in quarter units of the [0, 255] scale.
    max_vertices : int, optional
        Upper bound of the vertex count (default: from the rate).
    optimize : int
        Rounds of vertex relocation after the search (each one encoding: see
        :func:`~geodesia.meshing.relocate.relocate_vertices`); 0 codes the farthest-point
        samples as they are.
    progress : callable, optional
        Called with the share of the work done, never decreasing, ending at 1 (it may
        raise to stop the encoder).

    Returns
    -------
    bytes

    Examples
    --------
    >>> import numpy as np
    >>> from geodesia.meshing import cartoon_image
    >>> img = cartoon_image(64, seed=3).round().astype(np.uint8)
    >>> data = compress(img, 0.5)
    >>> abs(8 * len(data) / img.size - 0.5) <= 0.02 * 0.5, decompress(data).dtype
    (True, dtype('uint8'))
    """
    if isinstance(bpp, bool) or not isinstance(bpp, int | float) or not bpp > 0:
        raise ValueError(f"bpp: expected a rate > 0 (bits per pixel), got {bpp!r}")
    f, flags, lohi = _as_input(image)
    if not steps or any(int(s) != s or not 1 <= s <= 255 for s in steps):
        raise ValueError(f"steps: expected integers in [1, 255], got {steps!r}")
    optimize = as_int("optimize", optimize, low=0)
    report = _Monotone(progress)
    report(0.0)
    budget = int(bpp * f.size / 8)
    guess = max(8, int(budget * 8 / _BITS_PER_VERTEX))
    cap = min(f.size, max_vertices or int(1.35 * guess) + 16)
    metric = image_metric(f, max(guess, 8), beta=2.0)
    while True:
        samples = image_samples(metric, cap).points
        report(0.3)
        search = _Search(f, samples, budget, flags, lohi, 0.98 * bpp * f.size / 8)
        best = search.best(list(steps))
        report(0.45)
        if best.n_vertices < cap or len(best.data) >= 0.98 * budget or cap == f.size or max_vertices:
            break
        cap = min(f.size, 2 * cap)  # every sample fitted: sample more
    if optimize and best.n_vertices > 8:
        moved = search.relocate(best, optimize, report)
        if moved is not None and search.rank(moved) < search.rank(best):
            best = moved
    report(1.0)
    return best.data


class _Monotone:
    """A progress callable (or None) that never goes back."""

    def __init__(self, progress: Callable[[float], None] | None) -> None:
        self.progress, self.done = progress, 0.0

    def __call__(self, fraction: float) -> None:
        if self.progress is not None:
            self.done = max(self.done, min(float(fraction), 1.0))
            self.progress(self.done)


class _Search:
    """The encoder's search: for a quantiser, the largest vertex count whose stream fits
    the budget (secant steps on the size); over the quantisers, a walk from the middle
    one towards lower error (the error is taken unimodal in the step)."""

    def __init__(self, f: np.ndarray, samples: np.ndarray, budget: int, flags: int, lohi: object, floor: float) -> None:
        self.f, self.samples, self.budget, self.flags, self.lohi, self.floor = f, samples, budget, flags, lohi, floor
        self.meshes: dict[int, MeshFit] = {}
        self.evaluate = fixed_connectivity(f)
        self.n_guess = min(len(samples), max(5, int(budget * 8 / _BITS_PER_VERTEX)))

    def mesh(self, n: int) -> MeshFit:
        """The first ``n`` samples' mesh: their Delaunay triangulation, L2 flips, the fit."""
        if n not in self.meshes:
            pts = self.samples[:n].astype(np.float64)
            self.meshes[n] = self.evaluate(pts, delaunay_faces(pts))
        return self.meshes[n]

    def encode_fit(self, m: MeshFit | Encoded, step: int) -> Encoded:
        values = m.values if isinstance(m, MeshFit) else None  # (an Encoded's are quantised)
        return encode_mesh(self.f, m.points, m.faces, step, flags=self.flags, lohi=self.lohi, values=values)

    def encode(self, n: int, step: int) -> Encoded:
        return self.encode_fit(self.mesh(n), step)

    def fit(self, step: int) -> Encoded | None:
        """The best encoding with quantiser ``step`` within the budget, or None."""
        low = self.encode(4, step)
        if len(low.data) > self.budget:
            return None
        lo_n, lo_e, hi_n = 4, low, len(self.samples) + 1
        n = self.n_guess
        for _ in range(10):
            e = self.encode(n, step)
            if len(e.data) <= self.budget:
                lo_n, lo_e = n, e
                if len(e.data) >= 0.985 * self.budget:
                    break
            else:
                hi_n = n
            per = max((len(e.data) - len(low.data)) / max(n - 4, 1), 0.25)
            nxt = min(max(n + int((self.budget - len(e.data)) / per), lo_n + 1), hi_n - 1)
            if nxt <= lo_n or nxt == n:
                break
            n = nxt
        self.n_guess = lo_n
        return low if low.error <= lo_e.error * (1 + 1e-6) else lo_e  # no gain from more

    def relocate(self, found: Encoded, rounds: int, report: Callable[[float], None]) -> Encoded | None:
        """The vertices moved (:func:`relocate_vertices`, with flips and refits), from a
        share of the vertex count the search ``found`` (the moves lengthen the flips that
        code the mesh), the budget filled with the next samples, a second relocation held
        to the budget, then finer values where bytes are left. None when even a smaller
        start overflows the budget."""
        n = int(_ROOM * found.n_vertices)
        for _ in range(3):
            if n <= 4:
                return None
            start = self.mesh(n)
            moved = relocate_vertices(start.points, self.f, self.evaluate, state=start, rounds=rounds,
                                      progress=lambda x: report(0.45 + 0.4 * x)).state  # fmt: skip
            best = self.encode_fit(moved, found.step)
            if len(best.data) <= self.budget:
                break
            n = int(n * 0.97 * self.budget / len(best.data))
        else:
            return None
        best = self.fill(moved, self.samples[n:], best)

        def within_budget(points: np.ndarray, faces: np.ndarray) -> Encoded:
            e = self.encode_fit(self.evaluate(points, faces), found.step)
            if len(e.data) > self.budget:
                e.error = np.inf
            return e

        # the inserted samples and their neighbours move too, the stream held to the budget
        best = relocate_vertices(best.points, self.f, within_budget, state=best, rounds=max(1, rounds // 2),
                                 progress=lambda x: report(0.85 + 0.15 * x)).state  # fmt: skip
        for step in range(best.step - 1, max(0, best.step - 1 - best.step // 3), -1):  # what is left of the budget:
            e = self.encode_fit(best, step)  # finer values (a vertex is too coarse a unit of rate)
            if len(e.data) > self.budget:
                break
            best = min(best, e, key=self.rank)
        return best

    def fill(self, mesh: MeshFit, samples: np.ndarray, best: Encoded) -> Encoded:
        """``mesh`` (encoded as ``best``) with the first of ``samples`` that are not vertices
        inserted, as many as the budget holds (secant steps on the size, as in :meth:`fit`)."""
        taken = {tuple(p) for p in mesh.points.astype(np.int64).tolist()}
        extra = np.array([p for p in samples.tolist() if tuple(p) not in taken], dtype=np.int64).reshape(-1, 2)
        lo, hi = 0, len(extra) + 1  # extra samples offered: a count that fits, one that does not
        for _ in range(6):
            if len(best.data) >= 0.985 * self.budget or hi - lo <= 1:
                break
            per = max((len(best.data) - 24) / best.n_vertices, 0.25)
            k = min(max(lo + int((self.budget - len(best.data)) / per), lo + 1), hi - 1)
            pts, faces = insert_vertices(mesh.points, mesh.faces, extra[:k], self.f.shape)
            e = self.encode_fit(self.evaluate(pts, faces), best.step)
            if len(e.data) > self.budget:
                hi = k
            else:
                lo, best = k, e
        return best

    def rank(self, e: Encoded) -> tuple[bool, float]:
        """Streams within 2 % of the target rate first, then by error."""
        return len(e.data) < self.floor, e.error

    def best(self, steps: list[int]) -> Encoded:
        """Walk the sorted quantisers from the middle one while the error falls."""
        steps = sorted(set(steps))
        done: dict[int, Encoded | None] = {}

        def err(i: int) -> float:
            if i not in done:
                done[i] = self.fit(steps[i])
            e = done[i]
            return np.inf if e is None else e.error

        i = len(steps) // 2
        for d in (-1, 1):
            while 0 <= i + d < len(steps) and err(i + d) < err(i):
                i += d
        if done.get(i) is None:
            return self.encode(4, steps[-1])
        return done[i]


def _parse_header(data: bytes) -> dict:
    if not isinstance(data, bytes | bytearray | memoryview):
        raise TypeError(f"data: expected bytes, got {type(data).__name__}")
    data = bytes(data)
    if len(data) < 4:
        raise ValueError(f"data: truncated header ({len(data)} bytes)")
    if data[:2] != MAGIC:
        raise ValueError(f"data: wrong magic {data[:2]!r} (expected {MAGIC!r}: not a geodesia mesh stream)")
    if data[2] != VERSION:
        raise ValueError(f"data: unsupported version {data[2]} (this decoder reads version {VERSION})")
    flags = data[3]
    if flags & ~3:
        raise ValueError(f"data: unknown flags {flags:#04x}")
    h, pos = _read_varint(data, 4, "height")
    w, pos = _read_varint(data, pos, "width")
    if h < 2 or w < 2 or h * w > 1 << 28:
        raise ValueError(f"data: corrupt header (image shape {h} x {w})")
    lohi = None
    if flags & 1:
        if pos + 8 > len(data):
            raise ValueError("data: truncated header (in the value range)")
        lohi = struct.unpack_from("<2f", data, pos)
        pos += 8
    if pos >= len(data):
        raise ValueError("data: truncated header (in the step field)")
    step = data[pos]
    if step == 0:
        raise ValueError("data: corrupt header (quantiser step 0)")
    n, pos = _read_varint(data, pos + 1, "vertex count")
    if n > h * w - 4:
        raise ValueError(f"data: corrupt header ({n} vertices on a {h} x {w} image)")
    length, pos = _read_varint(data, pos, "length")
    if n > _MAX_VERTICES_PER_BYTE * (length + 1):  # each value costs >= 0.022 bits (the coder's surest bit)
        raise ValueError(f"data: corrupt header ({n} vertices cannot fit in {length} payload bytes)")
    return {"shape": (h, w), "flags": flags, "lohi": lohi, "step": step, "n": n, "length": length, "payload": pos}


def decode_mesh(data: bytes) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
    """Decode a stream into the mesh the decoder renders: ``(points, faces, values, header)``
    (values on the [0, 255] scale)."""
    hdr = _parse_header(data)
    start, length = hdr["payload"], hdr["length"]
    if len(data) < start + length:
        raise ValueError(f"data: truncated stream ({len(data)} bytes, the header announces {start + length})")
    if len(data) > start + length:
        raise ValueError(f"data: {len(data) - start - length} trailing bytes after the stream")
    dec = RangeDecoder(bytes(data[start:]))
    h, w = hdr["shape"]
    rest = decode_points(dec, hdr["n"], (h, w))
    pts = np.vstack([_corners(h, w), rest]).astype(np.float64)
    faces = decode_connectivity(dec, pts)
    q = hdr["step"] / 4.0
    values = decode_values(dec, len(pts), mesh_neighbours(faces, len(pts)), round(128 / q)) * q
    if dec.overrun > 16:
        raise ValueError("data: corrupt stream (the payload ends before its symbols)")
    return pts, faces, values, hdr


def decompress(data: bytes) -> np.ndarray:
    """Decode a stream of :func:`compress`: uint8 when the original was, else float64 in
    the original's range.

    Raises
    ------
    ValueError
        Wrong magic, unsupported version, truncated or corrupt data (the message says
        which).

    Examples
    --------
    >>> decompress(b"GT\\x02\\x00\\x40")
    Traceback (most recent call last):
    ...
    ValueError: data: truncated header (in the width field)
    """
    pts, faces, values, hdr = decode_mesh(data)
    img = np.clip(render_p1(rasterize(pts, faces, hdr["shape"]), values), 0.0, 255.0)
    if hdr["flags"] & 2:
        return np.round(img).astype(np.uint8)
    if hdr["flags"] & 1:
        lo, hi = hdr["lohi"]
        return lo + img * ((hi - lo) / 255.0)
    return img
