"""An order-preserving map of scores to 16-bit codes, for storing the relaxed bounds compactly.

A score (float64, score units) is rounded to the nearest float32 (−0 made +0), whose bit
pattern is turned into a signed key that sorts as the values do; the code is
``(key − base) >> shift`` plus one, clamped to ``1 … 65535``, and −inf is code 0. Every
step is monotone, so ``x ≤ y`` gives ``code(x) ≤ code(y)``: a state whose bound reaches a
threshold has a code that reaches the threshold's code, and comparing codes never drops a
state the values would keep. ``base`` and ``shift`` are chosen so that a range of scores
spans the codes: there a code covers ``2^shift`` consecutive float32 values (a relative
width of ``2^(shift − 23)``); scores beyond the range share the end codes.

The encoding runs compiled (:mod:`pipeline.planning.relaxed_kernels`), the same function
for the relaxed passes and for the thresholds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pipeline.types import FloatArray

LARGEST_CODE = 65535
_FLIP = 0x7FFFFFFF


def _key(value: float) -> int:
    """The sorting key of ``value`` rounded to float32 (−0 as +0)."""
    with np.errstate(over="ignore"):
        bits = int(np.array([value + 0.0]).astype(np.float32).view(np.int32)[0])
    return bits ^ _FLIP if bits < 0 else bits


def _value(key: int) -> float:
    """The float32 value of a sorting key, as a float."""
    bits = key ^ _FLIP if key < 0 else key
    return float(np.array([bits], dtype=np.int32).view(np.float32)[0])


@dataclass(frozen=True)
class BoundCodes:
    """The code map: ``base`` the key of code 1, ``shift`` the key bits a code drops."""

    base: int
    shift: int

    @classmethod
    def spanning(cls, low: float, high: float) -> BoundCodes:
        """The map whose codes ``1 … 65535`` span the finite scores ``low ≤ high``."""
        base = _key(low)
        span = max(0, _key(high) - base)
        shift = 0
        while (span >> shift) + 1 > LARGEST_CODE:
            shift += 1
        return cls(base, shift)

    def encode(self, values: FloatArray) -> NDArray[np.uint16]:
        """The codes of ``values`` (any shape)."""
        from pipeline.planning import relaxed_kernels  # loads numba on first use

        flat = np.ascontiguousarray(values, dtype=np.float64).reshape(-1)
        out = np.empty(flat.size, dtype=np.uint16)
        relaxed_kernels.encode_row(flat, self.base, self.shift, out)
        return out.reshape(np.shape(values))

    def floor(self, threshold: float) -> int:
        """The least code a bound reaching ``threshold`` has (−inf: 1, every bound above −inf)."""
        return max(1, int(self.encode(np.array([threshold]))[0]))

    def lower_edge(self, code: int) -> float:
        """The least float32 value of code ``code ≥ 2`` (+inf beyond the largest float32)."""
        key = self.base + ((code - 1) << self.shift)
        value = _value(min(key, _key(math.inf)))
        return value if math.isfinite(value) else math.inf
