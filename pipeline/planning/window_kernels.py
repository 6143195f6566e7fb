"""The compiled sliding-window maximum of :func:`pipeline.planning.windows.window_max` (numba), in a module
of its own so that loading numba waits until a DP first takes a window.

Narrow windows take every offset of each row in turn; wider ones van Herk–Gil-Werman:
per block of ``2r + 1`` entries of the extended axis, prefix maxima and suffix maxima,
then each window as the larger of one suffix and one prefix — about three comparisons
per entry whatever the radius.
Maxima select elements, so the result is the sparse table's (signed zeros aside, which
compare equal).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, inline="always")
def _larger(a: float, b: float) -> float:  # pragma: no cover - compiled
    return a if a >= b else b


# Windows up to this width take each row's maximum directly. Measured on dp_2d's grid (72 × 360 × 8, load 5):
# tool rotation ±2 directly 0.5-0.7 ms, by blocks 3.9-4.8 ms; β ±5 by blocks 1.0-1.9 ms, directly 3.5 ms
# (numpy's sparse table before: 2.2 and 5.4 ms).
_DIRECT_WIDTH = 8


@numba.njit(cache=True, nogil=True)
def _direct(x: np.ndarray, radius: int, periodic: bool, out: np.ndarray) -> None:  # pragma: no cover - compiled
    """:func:`window_max` row by row, every offset in turn."""
    outer, size, lanes = x.shape
    for o in range(outer):
        for i in range(size):
            for c in range(lanes):
                out[o, i, c] = -np.inf
            for d in range(-radius, radius + 1):
                source = i + d
                if periodic:
                    if source < 0:
                        source += size
                    elif source >= size:
                        source -= size
                elif not 0 <= source < size:
                    continue
                for c in range(lanes):
                    out[o, i, c] = _larger(out[o, i, c], x[o, source, c])


@numba.njit(cache=True, nogil=True)
def window_max(x: np.ndarray, radius: int, periodic: bool, out: np.ndarray) -> None:  # pragma: no cover - compiled
    """``out[o, i, c] = max_{|d| ≤ radius} x[o, i + d, c]`` for ``x``, ``out`` ``(O, n, C)``: the axis wrapped when
    ``periodic`` (``radius < n``), −inf beyond it otherwise."""
    outer, size, lanes = x.shape
    width = 2 * radius + 1
    if width <= _DIRECT_WIDTH:
        _direct(x, radius, periodic, out)
        return
    extended = size + 2 * radius
    row = np.empty((extended, lanes))
    prefix = np.empty((extended, lanes))
    for o in range(outer):
        for i in range(extended):
            source = i - radius
            if periodic:
                if source < 0:
                    source += size
                elif source >= size:
                    source -= size
            if 0 <= source < size:
                for c in range(lanes):
                    row[i, c] = x[o, source, c]
            else:
                for c in range(lanes):
                    row[i, c] = -np.inf
        block_maxima(row, width, prefix, out[o])


@numba.njit(cache=True, nogil=True, inline="always")
def block_maxima(row: np.ndarray, width: int, prefix: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover
    """Maxima over every ``width`` consecutive rows of ``row`` ``(n + width − 1, C)`` into ``out`` ``(n, C)``:
    van Herk–Gil-Werman, per block of ``width`` rows the prefix maxima into the scratch ``prefix`` and
    the suffix maxima in ``row`` itself, each window then the larger of one suffix and one prefix."""
    extended, lanes = row.shape
    for start in range(0, extended, width):
        end = min(start + width, extended)
        for c in range(lanes):
            prefix[start, c] = row[start, c]
        for e in range(start + 1, end):
            for c in range(lanes):
                prefix[e, c] = _larger(row[e, c], prefix[e - 1, c])
        for e in range(end - 2, start - 1, -1):
            for c in range(lanes):
                row[e, c] = _larger(row[e, c], row[e + 1, c])
    for i in range(out.shape[0]):
        for c in range(lanes):
            out[i, c] = _larger(row[i, c], prefix[i + width - 1, c])
