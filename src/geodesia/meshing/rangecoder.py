"""An adaptive binary range coder (the LZMA scheme: 11-bit probabilities adapted by a
shift of 5, 32-bit range, carry propagation through a cached byte), with the
binarisations the mesh codec uses: adaptive Exp-Golomb integers and signed integers.

The first byte of an LZMA-style stream is always zero: it is not written, and the decoder
puts it back. Past the end of its bytes the decoder reads zeros, so the encoder ends the
stream on the number with the most trailing zero bits that the final interval holds and
drops the trailing zero bytes; the stream's length must then be known from elsewhere (the
codec's header holds it).
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = ["RangeDecoder", "RangeEncoder", "contexts"]

_TOP = 1 << 24
_MASK = 0xFFFFFFFF
_HALF = 1024  # probability 0.5 in 11 bits


def contexts(n: int) -> list[int]:
    """``n`` fresh adaptive contexts (probability 1/2 each)."""
    return [_HALF] * n


class RangeEncoder:
    """Encode bits under adaptive contexts; :meth:`finish` returns the bytes.

    Examples
    --------
    >>> enc = RangeEncoder(); ctx = contexts(1)
    >>> for b in [0, 1, 1, 0, 1]:
    ...     enc.bit(ctx, 0, b)
    >>> enc.uint(1234, contexts(40)); data = enc.finish()
    >>> dec = RangeDecoder(data); ctx = contexts(1)
    >>> [dec.bit(ctx, 0) for _ in range(5)], dec.uint(contexts(40))
    ([0, 1, 1, 0, 1], 1234)
    """

    __slots__ = ("cache", "cache_size", "low", "out", "range")

    def __init__(self) -> None:
        self.low, self.range, self.cache, self.cache_size = 0, _MASK, 0, 1
        self.out = bytearray()

    def _shift(self) -> None:
        low = self.low
        if low < 0xFF000000 or low > _MASK:
            carry = low >> 32
            temp = self.cache
            while True:
                self.out.append((temp + carry) & 0xFF)
                temp = 0xFF
                self.cache_size -= 1
                if self.cache_size == 0:
                    break
            self.cache = (low >> 24) & 0xFF
        self.cache_size += 1
        self.low = (low << 8) & _MASK

    def bit(self, probs: list[int], i: int, b: int) -> None:
        """Encode bit ``b`` under context ``probs[i]`` (adapted)."""
        p = probs[i]
        bound = (self.range >> 11) * p
        if b:
            self.low += bound
            self.range -= bound
            probs[i] = p - (p >> 5)
        else:
            self.range = bound
            probs[i] = p + ((2048 - p) >> 5)
        while self.range < _TOP:
            self.range = (self.range << 8) & _MASK
            self._shift()

    def raw(self, value: int, nbits: int) -> None:
        """Encode ``nbits`` equiprobable bits of ``value``, most significant first."""
        for k in range(nbits - 1, -1, -1):
            self.range >>= 1
            if (value >> k) & 1:
                self.low += self.range
            while self.range < _TOP:
                self.range = (self.range << 8) & _MASK
                self._shift()

    def uint(self, value: int, probs: list[int]) -> None:
        """Encode ``value >= 0``: Exp-Golomb, the unary prefix under ``probs[0:]`` (one
        context per prefix bit, the last one shared), the suffix bits raw."""
        self._uint_at(value, probs, 0)

    def sint(self, value: int, probs: list[int]) -> None:
        """Encode a signed integer: zero flag ``probs[0]``, sign ``probs[1]``, then
        ``|value| - 1`` as :meth:`uint` under ``probs[2:]``."""
        self.bit(probs, 0, value != 0)
        if value:
            self.bit(probs, 1, value < 0)
            self._uint_at(abs(value) - 1, probs, 2)

    def _uint_at(self, value: int, probs: list[int], base: int) -> None:
        v = value + 1
        k = v.bit_length() - 1
        last = len(probs) - 1
        for j in range(k):
            self.bit(probs, min(base + j, last), 1)
        self.bit(probs, min(base + k, last), 0)
        self.raw(v - (1 << k), k)

    def run(self, kernel: Callable[..., tuple], *args: object) -> tuple:
        """Code with a core kernel (``geodesia._core.range_bits``, ``range_values``,
        ``range_points``): it continues from this encoder's state, which takes the state
        and the bytes it returns; returns what else it returns.

        Examples
        --------
        >>> import numpy as np
        >>> from geodesia import _core
        >>> a, b = RangeEncoder(), RangeEncoder()
        >>> ctx = contexts(2)
        >>> for i, v in [(0, 1), (1, 0), (0, 1), (0, 1)]:
        ...     a.bit(ctx, i, v)
        >>> probs = np.full(2, 1024, dtype=np.int32)
        >>> b.run(_core.range_bits, probs, np.array([0, 1, 0, 0]), np.array([1, 0, 1, 1]))
        ()
        >>> a.finish() == b.finish(), probs.tolist() == ctx
        (True, True)
        """
        low, rng, cache, size, out, *rest = kernel(self.low, self.range, self.cache, self.cache_size, *args)
        self.low, self.range, self.cache, self.cache_size = int(low), int(rng), int(cache), int(size)
        self.out += out
        return tuple(rest)

    def copy(self) -> RangeEncoder:
        """An independent encoder in the same state (to try several continuations)."""
        e = RangeEncoder()
        e.low, e.range, e.cache, e.cache_size, e.out = self.low, self.range, self.cache, self.cache_size, bytearray(self.out)
        return e

    def finish(self) -> bytes:
        """Flush; the stream without its leading zero byte and its trailing zeros.

        The decoder reads zeros past the end, so the flush picks, in ``[low, low +
        range)``, the number with the most trailing zero bits: rarely more than one
        byte beyond the cached one is written.
        """
        for k in range(32, 0, -1):
            m = (1 << k) - 1
            v = (self.low + m) & ~m
            if v < self.low + self.range:
                self.low = v
                break
        for _ in range(5):
            self._shift()
        return bytes(self.out[1:]).rstrip(b"\0")


class RangeDecoder:
    """Decode what :class:`RangeEncoder` wrote, from ``data`` (zeros past its end)."""

    __slots__ = ("code", "data", "pos", "range")

    def __init__(self, data: bytes) -> None:
        self.data = bytes(data)
        self.pos = 0
        self.range = _MASK
        self.code = 0
        for _ in range(4):
            self.code = (self.code << 8) | self._byte()

    def _byte(self) -> int:
        p = self.pos
        self.pos = p + 1
        return self.data[p] if p < len(self.data) else 0

    @property
    def overrun(self) -> int:
        """How many bytes past the end of the data were read (zeros)."""
        return max(0, self.pos - len(self.data))

    def bit(self, probs: list[int], i: int) -> int:
        """Decode a bit under context ``probs[i]`` (adapted)."""
        p = probs[i]
        bound = (self.range >> 11) * p
        if self.code < bound:
            self.range = bound
            probs[i] = p + ((2048 - p) >> 5)
            b = 0
        else:
            self.code -= bound
            self.range -= bound
            probs[i] = p - (p >> 5)
            b = 1
        while self.range < _TOP:
            self.range = (self.range << 8) & _MASK
            self.code = ((self.code << 8) | self._byte()) & _MASK
        return b

    def raw(self, nbits: int) -> int:
        """Decode ``nbits`` equiprobable bits."""
        v = 0
        for _ in range(nbits):
            self.range >>= 1
            b = 1 if self.code >= self.range else 0
            if b:
                self.code -= self.range
            v = (v << 1) | b
            while self.range < _TOP:
                self.range = (self.range << 8) & _MASK
                self.code = ((self.code << 8) | self._byte()) & _MASK
        return v

    def _uint_at(self, probs: list[int], base: int, limit: int = 40) -> int:
        last = len(probs) - 1
        k = 0
        while self.bit(probs, min(base + k, last)):
            k += 1
            if k > limit:
                raise ValueError("data: corrupt stream (an integer code longer than 40 bits)")
        return (1 << k) + self.raw(k) - 1

    def uint(self, probs: list[int]) -> int:
        """Decode an Exp-Golomb integer (see :meth:`RangeEncoder.uint`)."""
        return self._uint_at(probs, 0)

    def sint(self, probs: list[int]) -> int:
        """Decode a signed integer (see :meth:`RangeEncoder.sint`)."""
        if not self.bit(probs, 0):
            return 0
        neg = self.bit(probs, 1)
        m = self._uint_at(probs, 2) + 1
        return -m if neg else m
