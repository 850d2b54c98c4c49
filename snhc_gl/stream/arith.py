"""Adaptive arithmetic coding, the integer coder of Witten, Neal and Cleary (CACM 30(6),
1987) that MPEG-4's FBA bitstream also uses (reference/mpeg4_fba.md §5), with 32-bit
registers.

A `Model` holds symbol counts: it starts from prior counts (stream priors, or 1 each) and
adds `increment` to a symbol each time it is coded, halving every count when the total
passes `limit`, so it follows the statistics of the packet being coded. Encoder and decoder
update their models identically, so nothing about the models is sent.

Integers are sent Elias-gamma style: their bit length through an adaptive model, then the
bits under the leading 1 at even odds (`Encoder.uint`). The encoder also counts the
information each part of the stream costs (-log2 p per symbol), which the bitrate bench
reports.
"""

from __future__ import annotations

import math
from collections import defaultdict

BITS = 32
TOP = (1 << BITS) - 1
HALF = 1 << (BITS - 1)
QUARTER = 1 << (BITS - 2)
MAX_LENGTH = 32  # bit length of the largest integer `uint` sends
SPARE_BITS = 2 * BITS  # a decoder reads at most this many bits past the data, then gives up


class CodingError(ValueError):
    """The coded data ran out or decoded to nonsense."""


class Model:
    """Adaptive frequencies of the symbols 0..n-1."""

    def __init__(self, prior: list[int] | int, increment: int = 24, limit: int = 1 << 16):
        counts = [1] * prior if isinstance(prior, int) else [max(1, int(c)) for c in prior]
        self.counts, self.increment, self.limit = counts, increment, limit
        self.total = sum(counts)

    def __len__(self) -> int:
        return len(self.counts)

    def span(self, symbol: int) -> tuple[int, int]:
        low = sum(self.counts[:symbol])
        return low, low + self.counts[symbol]

    def find(self, target: int) -> tuple[int, int, int]:
        """The symbol whose span holds `target` (0 <= target < total), and its span."""
        low = 0
        for symbol, c in enumerate(self.counts):
            if target < low + c:
                return symbol, low, low + c
            low += c
        raise CodingError("arithmetic decoder out of range")

    def update(self, symbol: int) -> None:
        self.counts[symbol] += self.increment
        self.total += self.increment
        if self.total > self.limit:
            self.counts = [max(1, c // 2) for c in self.counts]
            self.total = sum(self.counts)


class Encoder:
    def __init__(self) -> None:
        self.low, self.high, self.pending = 0, TOP, 0
        self.bits: list[int] = []
        self.cost: dict[str, float] = defaultdict(float)  # part -> bits of information

    def symbol(self, model: Model, symbol: int, part: str = "") -> None:
        if not 0 <= symbol < len(model):
            raise ValueError(f"symbol {symbol} outside the model's 0..{len(model) - 1}")
        low, high = model.span(symbol)
        self._narrow(low, high, model.total, part)
        model.update(symbol)

    def flat(self, value: int, n_bits: int, part: str = "") -> None:
        """`value` in n_bits bits at even odds (n_bits <= 16 per call)."""
        if n_bits:
            self._narrow(value, value + 1, 1 << n_bits, part)

    def uint(self, lengths: Model, value: int, part: str = "") -> None:
        """A non-negative integer: its bit length by `lengths` (MAX_LENGTH + 1 symbols),
        then the bits below its leading 1."""
        if value < 0:
            raise ValueError(f"uint got {value}")
        n = value.bit_length()
        self.symbol(lengths, n, part)
        rest = n - 1
        while rest > 0:
            take = min(rest, 16)
            rest -= take
            self.flat((value >> rest) & ((1 << take) - 1), take, part)

    def _narrow(self, low: int, high: int, total: int, part: str) -> None:
        self.cost[part] += math.log2(total / (high - low))
        span = self.high - self.low + 1
        self.high = self.low + span * high // total - 1
        self.low = self.low + span * low // total
        while True:
            if self.high < HALF:
                self._emit(0)
            elif self.low >= HALF:
                self._emit(1)
                self.low -= HALF
                self.high -= HALF
            elif self.low >= QUARTER and self.high < HALF + QUARTER:
                self.pending += 1
                self.low -= QUARTER
                self.high -= QUARTER
            else:
                break
            self.low = 2 * self.low
            self.high = 2 * self.high + 1

    def _emit(self, bit: int) -> None:
        self.bits.append(bit)
        self.bits.extend([1 - bit] * self.pending)
        self.pending = 0

    def finish(self) -> bytes:
        """The coded bytes: two more bits pin the final interval inside [low, high] whatever
        follows them; zeros pad the last byte (and the decoder reads zeros past the end)."""
        self.pending += 1
        self._emit(0 if self.low < QUARTER else 1)
        bits = self.bits + [0] * (-len(self.bits) % 8)
        out = bytearray()
        for i in range(0, len(bits), 8):
            byte = 0
            for b in bits[i:i + 8]:
                byte = 2 * byte + b
            out.append(byte)
        return bytes(out)


class Decoder:
    def __init__(self, data: bytes) -> None:
        self.data, self.position = data, 0
        self.low, self.high, self.value = 0, TOP, 0
        for _ in range(BITS):
            self.value = 2 * self.value + self._bit()

    def _bit(self) -> int:
        byte, shift = divmod(self.position, 8)
        self.position += 1
        if byte >= len(self.data):
            if self.position > 8 * len(self.data) + SPARE_BITS:
                raise CodingError("the coded data ended too soon")
            return 0
        return (self.data[byte] >> (7 - shift)) & 1

    def symbol(self, model: Model) -> int:
        symbol, low, high = model.find(self._target(model.total))
        self._narrow(low, high, model.total)
        model.update(symbol)
        return symbol

    def flat(self, n_bits: int) -> int:
        if not n_bits:
            return 0
        value = self._target(1 << n_bits)
        self._narrow(value, value + 1, 1 << n_bits)
        return value

    def uint(self, lengths: Model) -> int:
        n = self.symbol(lengths)
        if n == 0:
            return 0
        value, rest = 1, n - 1
        while rest > 0:
            take = min(rest, 16)
            rest -= take
            value = (value << take) | self.flat(take)
        return value

    def _target(self, total: int) -> int:
        span = self.high - self.low + 1
        target = ((self.value - self.low + 1) * total - 1) // span
        if not 0 <= target < total:
            raise CodingError("arithmetic decoder out of range")
        return target

    def _narrow(self, low: int, high: int, total: int) -> None:
        span = self.high - self.low + 1
        self.high = self.low + span * high // total - 1
        self.low = self.low + span * low // total
        while True:
            if self.high < HALF:
                pass
            elif self.low >= HALF:
                self.low -= HALF
                self.high -= HALF
                self.value -= HALF
            elif self.low >= QUARTER and self.high < HALF + QUARTER:
                self.low -= QUARTER
                self.high -= QUARTER
                self.value -= QUARTER
            else:
                break
            self.low = 2 * self.low
            self.high = 2 * self.high + 1
            self.value = 2 * self.value + self._bit()


def lengths_model() -> Model:
    """A model for the bit lengths of `uint` values."""
    return Model(MAX_LENGTH + 1)
