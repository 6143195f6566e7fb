"""The compiled step of :mod:`pipeline.planning.relaxed_bounds` for one redundancy parameter (numba).

Shapes: ``B`` parameter values (periodic), ``K`` branches; one transition keeps the
branch and moves the parameter by at most ``r`` grid steps. Scores are in the planner's
score units (the value, negated for a minimised index; −inf where not usable).
"""

from __future__ import annotations

import numba
import numpy as np

from pipeline.planning.window_kernels import window_maxima, wrapped


@numba.njit(cache=True, nogil=True, inline="always")
def _codes(values: np.ndarray, rounded: np.ndarray, base: int, shift: int, out: np.ndarray) -> None:  # pragma: no cover
    """The codes of :mod:`pipeline.planning.bound_codes` of ``values`` ``(n,)`` into ``out`` (uint16), given
    ``rounded``, the values + 0 as float32."""
    keys = rounded.view(np.int32)
    for j in range(np.uint64(out.size)):
        key = int(keys[j])
        key ^= (key >> 63) & 0x7FFFFFFF  # negative floats: magnitude bits reversed, so keys sort as values
        code = max(1, min(((key - base) >> shift) + 1, 65535))
        out[j] = 0 if values[j] == -np.inf else code


@numba.njit(cache=True, nogil=True)
def encode_row(values: np.ndarray, base: int, shift: int, out: np.ndarray) -> None:  # pragma: no cover - compiled
    """The codes of ``values`` ``(n,)`` into ``out`` ``(n,)`` (uint16)."""
    rounded = np.empty(values.size, dtype=np.float32)
    for j in range(np.uint64(values.size)):
        rounded[j] = values[j] + 0.0
    _codes(values, rounded, base, shift, out)


@numba.njit(cache=True, nogil=True)
def backward_run(  # pragma: no cover - compiled
    following: np.ndarray,
    values: np.ndarray,
    usable: np.ndarray,
    sign: float,
    radius: int,
    base: int,
    shift: int,
    codes: np.ndarray,
    first: np.ndarray,
) -> None:
    """The relaxed values ``G`` of poses ``m − 1`` down to 0, from ``following`` ``(B, K)`` (the pose after).

    ``G_i(b, k) = min(score_i, max_{|d| ≤ r} G_{i+1}((b + d) mod B, k))``; their codes (``base``,
    ``shift``: :mod:`pipeline.planning.bound_codes`) go to ``codes`` ``(m, B, K)``; ``first`` ``(B, K)``
    gets pose 0's values. Rows of all branches at once (flat ``b·K + k``, unsigned indices: see
    :mod:`~pipeline.planning.window_kernels`); maxima and minima select elements, so the values are exact.
    """
    layers, parameters, branches = values.shape
    width = 2 * radius + 1
    extended = parameters + 2 * radius
    row = np.empty((extended, branches))
    scratch = np.empty((extended, branches))
    window = np.empty(parameters * branches)
    rounded = np.empty(parameters * branches, dtype=np.float32)
    current = following.copy().reshape(-1)
    for i in range(layers - 1, -1, -1):
        wrapped(current, radius, row)
        window_maxima(row, width, scratch, window.reshape((parameters, branches)))
        score, ok = values[i].reshape(-1), usable[i].reshape(-1)
        for j in range(np.uint64(current.size)):
            value = min(sign * score[j] if ok[j] else -np.inf, window[j])
            current[j] = value
            rounded[j] = value + 0.0
        _codes(current, rounded, base, shift, codes[i].reshape(-1))
    first[:] = current.reshape((parameters, branches))


@numba.njit(cache=True, nogil=True)
def forward_run(  # pragma: no cover - compiled
    previous: np.ndarray,
    values: np.ndarray,
    usable: np.ndarray,
    sign: float,
    threshold: float,
    codes: np.ndarray,
    floor: int,
    radius: int,
    out: np.ndarray,
) -> None:
    """Which states of poses ``0 … m − 1`` a relaxed path reaches from the first pose through states that
    *qualify* — usable, score ≥ ``threshold`` and ``codes`` (of G) ≥ ``floor`` — given
    ``previous`` ``(B, K)``, the pose before's: ``out`` ``(m, B, K)`` (0 or 1). A state is reached when it
    qualifies and some state of its window at the pose before is reached (the window's maximum).
    ``previous``, ``usable`` and ``out`` as uint8 (views of the boolean arrays)."""
    layers, parameters, branches = values.shape
    width = 2 * radius + 1
    extended = parameters + 2 * radius
    row = np.empty((extended, branches), dtype=np.uint8)
    scratch = np.empty((extended, branches), dtype=np.uint8)
    window = np.empty(parameters * branches, dtype=np.uint8)
    last = previous.reshape(-1)
    for i in range(layers):
        wrapped(last, radius, row)
        window_maxima(row, width, scratch, window.reshape((parameters, branches)))
        score, ok, bound = values[i].reshape(-1), usable[i].reshape(-1), codes[i].reshape(-1)
        reached = out[i].reshape(-1)
        for j in range(np.uint64(reached.size)):
            # Without short cuts (no branches to mispredict): usable, score and bound, and a window hit.
            reached[j] = ok[j] & (sign * score[j] >= threshold) & (bound[j] >= floor) & window[j]
        last = reached
