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
def line_run(  # pragma: no cover - compiled
    previous: np.ndarray,
    values: np.ndarray,
    usable: np.ndarray,
    sign: float,
    radius: int,
    backwards: bool,
    bounds: np.ndarray,
    last: np.ndarray,
) -> None:
    """The relaxed bottleneck values of ``m`` consecutive poses, from ``previous`` ``(B, K)``.

    Pose ``i``'s value is ``min(score_i, max_{|d| ≤ r} v[(b + d) mod B, k])`` with ``v`` the
    values of the pose before it in the pass's order (``previous`` for the first):
    forwards from pose 0 to ``m − 1``, backwards from ``m − 1`` to 0. Each value, rounded
    up to float32, goes to ``bounds`` ``(m, B, K)`` — as it is backwards, as the minimum
    with what ``bounds`` holds forwards; ``last`` ``(B, K)`` gets the values of the pose the
    run ends at. Branches run in parallel; maxima and minima select elements, so the
    values are exact.
    """
    layers, parameters, branches = values.shape
    width = 2 * radius + 1
    extended = parameters + 2 * radius
    for k in numba.prange(branches):
        row = np.empty(extended)
        prefix = np.empty(extended)
        current = previous[:, k].copy()
        bits = np.empty(1, dtype=np.float32)
        ints = bits.view(np.int32)
        for step in range(layers):
            i = layers - 1 - step if backwards else step
            b = parameters - radius
            for e in range(extended):
                if b >= parameters:
                    b -= parameters
                row[e] = current[b]
                b += 1
            # van Herk–Gil-Werman over blocks of ``width``: prefix maxima, then suffix maxima in place.
            for first in range(0, extended, width):
                end = min(first + width, extended)
                prefix[first] = row[first]
                for e in range(first + 1, end):
                    prefix[e] = max(row[e], prefix[e - 1])
                for e in range(end - 2, first - 1, -1):
                    row[e] = max(row[e], row[e + 1])
            for b in range(parameters):
                score = sign * values[i, b, k] if usable[i, b, k] else -np.inf
                value = min(score, max(row[b], prefix[b + width - 1]))
                current[b] = value
                up = _rounded_up(value, bits, ints)
                if backwards or up < bounds[i, b, k]:
                    bounds[i, b, k] = up
        last[:, k] = current
