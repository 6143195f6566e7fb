"""The compiled step of :mod:`pipeline.planning.relaxed_bounds` for one redundancy parameter (numba).

Shapes: ``B`` parameter values (periodic), ``K`` branches; one transition keeps the
branch and moves the parameter by at most ``r`` grid steps. Scores are in the planner's
score units (the value, negated for a minimised index; −inf where not usable).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, inline="always")
def _rounded_up(x: float, bits: np.ndarray, ints: np.ndarray) -> float:
    """The smallest float32 not below ``x`` (as a float); ``bits``: a float32 scratch of one element,
    ``ints`` its int32 view."""
    bits[0] = x  # rounded to nearest
    if bits[0] < x:  # then x > -inf and the float32 is finite: the next one up, by its bit pattern
        if bits[0] > 0:
            ints[0] += 1
        elif bits[0] < 0:
            ints[0] -= 1
        else:
            ints[0] = 1  # the smallest subnormal
    return float(bits[0])


@numba.njit(cache=True, nogil=True, parallel=True)
def backward_run(  # pragma: no cover - compiled
    following: np.ndarray,
    values: np.ndarray,
    usable: np.ndarray,
    sign: float,
    radius: int,
    bounds: np.ndarray,
    first: np.ndarray,
) -> None:
    """The relaxed values ``G`` of poses ``m − 1`` down to 0, from ``following`` ``(B, K)`` (the pose after).

    ``G_i(b, k) = min(score_i, max_{|d| ≤ r} G_{i+1}((b + d) mod B, k))``; each, rounded up to
    float32, goes to ``bounds`` ``(m, B, K)``; ``first`` ``(B, K)`` gets pose 0's (float64).
    Branches run in parallel; maxima and minima select elements, so the values are exact.
    """
    layers, parameters, branches = values.shape
    width = 2 * radius + 1
    extended = parameters + 2 * radius
    for k in numba.prange(branches):
        row = np.empty(extended)
        prefix = np.empty(extended)
        current = following[:, k].copy()
        bits = np.empty(1, dtype=np.float32)
        ints = bits.view(np.int32)
        for i in range(layers - 1, -1, -1):
            b = parameters - radius
            for e in range(extended):
                if b >= parameters:
                    b -= parameters
                row[e] = current[b]
                b += 1
            # van Herk–Gil-Werman over blocks of ``width``: prefix maxima, then suffix maxima in place.
            for start in range(0, extended, width):
                end = min(start + width, extended)
                prefix[start] = row[start]
                for e in range(start + 1, end):
                    prefix[e] = max(row[e], prefix[e - 1])
                for e in range(end - 2, start - 1, -1):
                    row[e] = max(row[e], row[e + 1])
            for b in range(parameters):
                score = sign * values[i, b, k] if usable[i, b, k] else -np.inf
                value = min(score, max(row[b], prefix[b + width - 1]))
                current[b] = value
                bounds[i, b, k] = _rounded_up(value, bits, ints)
        first[:, k] = current


@numba.njit(cache=True, nogil=True, parallel=True)
def forward_run(  # pragma: no cover - compiled
    previous: np.ndarray,
    values: np.ndarray,
    usable: np.ndarray,
    sign: float,
    threshold: float,
    bounds: np.ndarray,
    floor: float,
    radius: int,
    out: np.ndarray,
) -> None:
    """Which states of poses ``0 … m − 1`` a relaxed path reaches from the first pose through states that
    *qualify* — usable, score ≥ ``threshold`` and ``bounds`` (G rounded up) ≥ ``floor`` — given
    ``previous`` ``(B, K)``, the pose before's: ``out`` ``(m, B, K)``. A state is reached when it
    qualifies and some state of its window at the pose before is reached. Branches run in parallel.
    """
    layers, parameters, branches = values.shape
    width = 2 * radius + 1
    extended = parameters + 2 * radius
    for k in numba.prange(branches):
        row = np.empty(extended, dtype=np.int64)
        current = np.empty(parameters, dtype=np.int64)
        for b in range(parameters):
            current[b] = 1 if previous[b, k] else 0
        for i in range(layers):
            b = parameters - radius
            for e in range(extended):
                if b >= parameters:
                    b -= parameters
                row[e] = current[b]
                b += 1
            count = 0
            for e in range(width - 1):
                count += row[e]
            for b in range(parameters):
                count += row[b + width - 1]  # the window rows b … b + 2r
                qualifies = usable[i, b, k] and sign * values[i, b, k] >= threshold and bounds[i, b, k] >= floor
                reached = qualifies and count > 0
                count -= row[b]
                current[b] = 1 if reached else 0
                out[i, b, k] = reached
