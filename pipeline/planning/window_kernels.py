"""The compiled sliding-window maximum of :func:`pipeline.planning.windows.window_max` (numba), in a module
of its own so that loading numba waits until a DP first takes a window.

Narrow windows take every offset of each row in turn; wider ones double the span:
levels of maxima over 1, 2, 4, … consecutive rows, then each window as the larger of two
overlapping spans — ``⌈log2 W⌉`` comparisons per entry, each level one contiguous pass
over the rows laid end to end (all lanes at once).
Maxima select elements, so every method gives the same values (signed zeros aside, which
compare equal).

Index arithmetic in the contiguous passes is unsigned: numba wraps negative signed
indices, and that check keeps LLVM from vectorising a pass whose offset it cannot prove
non-negative (measured: 3.3 against 0.4 ns per entry for one level).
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
    scratch = np.empty((extended, lanes))
    for o in range(outer):
        if periodic:
            wrapped(x[o].reshape(-1), radius, row)
        else:
            row[:radius] = -np.inf
            row[radius : radius + size] = x[o]
            row[radius + size :] = -np.inf
        window_maxima(row, width, scratch, out[o])


@numba.njit(cache=True, nogil=True, inline="always")
def wrapped(flat: np.ndarray, radius: int, out: np.ndarray) -> None:  # pragma: no cover - compiled
    """``flat`` ``(B·K,)`` (a sentinel may follow) as rows ``out`` ``(B + 2·radius, K)`` of
    ``b = −radius … B − 1 + radius``, wrapped."""
    rows = out.reshape(-1)
    extended, lanes = out.shape
    size = np.uint64((extended - 2 * radius) * lanes)
    lead = np.uint64(radius * lanes)
    start = size - lead
    for j in range(lead):
        rows[j] = flat[start + j]
    for j in range(size):
        rows[lead + j] = flat[j]
    end = lead + size
    for j in range(lead):
        rows[end + j] = flat[j]


@numba.njit(cache=True, nogil=True, inline="always")
def window_maxima(row: np.ndarray, width: int, scratch: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover
    """Maxima over every ``width`` consecutive rows of ``row`` ``(n + width − 1, C)`` into ``out`` ``(n, C)``
    (any ordered dtype; ``row`` is overwritten, ``scratch`` is its size): levels over spans 1, 2, 4, … up
    to the largest power of two ``s ≤ width``, then ``out[i] = max(level[i], level[i + width − s])``."""
    extended, lanes = row.shape
    source, target = row.reshape(-1), scratch.reshape(-1)
    result = out.reshape(-1)
    filled = np.uint64(extended * lanes)
    stride = np.uint64(lanes)
    span = 1
    while 2 * span <= width:
        filled -= stride
        for j in range(filled):
            a, b = source[j], source[j + stride]
            target[j] = a if a >= b else b
        source, target = target, source
        stride += stride
        span += span
    shift = np.uint64((width - span) * lanes)
    for j in range(np.uint64(result.size)):
        a, b = source[j], source[j + shift]
        result[j] = a if a >= b else b


@numba.njit(cache=True, nogil=True, inline="always")
def window_scratch(parameters: int, branches: int, radius: int, like: np.ndarray) -> tuple:  # type: ignore[type-arg]
    """The scratch of :func:`window_of_row` for rows of ``parameters × branches`` entries of ``like``'s dtype:
    the wrapped rows, their spare and the flat window maxima."""
    extended = parameters + 2 * radius
    return (
        np.empty((extended, branches), like.dtype),
        np.empty((extended, branches), like.dtype),
        np.empty(parameters * branches, like.dtype),
    )


@numba.njit(cache=True, nogil=True, inline="always")
def window_of_row(flat: np.ndarray, radius: int, row: np.ndarray, scratch: np.ndarray, window: np.ndarray) -> None:
    """``window`` ``(B·K,)``: the maxima of ``flat`` ``(B·K,)`` over each state's periodic window of ``±radius``
    parameter steps, branch by branch (scratch from :func:`window_scratch`)."""
    wrapped(flat, radius, row)
    window_maxima(row, 2 * radius + 1, scratch, window.reshape((row.shape[0] - 2 * radius, row.shape[1])))
