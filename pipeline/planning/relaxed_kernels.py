"""The compiled step of :mod:`pipeline.planning.relaxed_bounds` for one redundancy parameter (numba).

Shapes: ``B`` parameter values (periodic), ``K`` branches; one transition keeps the
branch and moves the parameter by at most ``r`` grid steps. Scores are in the planner's
score units (the value, negated for a minimised index; −inf where not usable).
"""

from __future__ import annotations

import numba
import numpy as np

from pipeline.planning.line_kernels import wrapped
from pipeline.planning.window_kernels import block_maxima


@numba.njit(cache=True, nogil=True)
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

    ``G_i(b, k) = min(score_i, max_{|d| ≤ r} G_{i+1}((b + d) mod B, k))``; each, rounded to the
    nearest float32, goes to ``bounds`` ``(m, B, K)``; ``first`` ``(B, K)`` gets pose 0's (float64).
    Rows of all branches at once (branches innermost, as laid out); maxima and minima select
    elements, so the values are exact.
    """
    layers, parameters, branches = values.shape
    width = 2 * radius + 1
    extended = parameters + 2 * radius
    row = np.empty((extended, branches))
    prefix = np.empty((extended, branches))
    window = np.empty((parameters, branches))
    current = following.copy()
    for i in range(layers - 1, -1, -1):
        wrapped(current.reshape(-1), radius, row)
        block_maxima(row, width, prefix, window)
        for b in range(parameters):
            for k in range(branches):
                score = sign * values[i, b, k] if usable[i, b, k] else -np.inf
                value = min(score, window[b, k])
                current[b, k] = value
                bounds[i, b, k] = value
    first[:] = current


@numba.njit(cache=True, nogil=True)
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
    *qualify* — usable, score ≥ ``threshold`` and ``bounds`` (G as float32) ≥ ``floor`` — given
    ``previous`` ``(B, K)``, the pose before's: ``out`` ``(m, B, K)``. A state is reached when it
    qualifies and some state of its window at the pose before is reached (a running count over
    the window, all branches at once)."""
    layers, parameters, branches = values.shape
    width = 2 * radius + 1
    extended = parameters + 2 * radius
    row = np.empty((extended, branches), dtype=np.int64)
    current = np.empty((parameters, branches), dtype=np.int64)
    count = np.empty(branches, dtype=np.int64)
    for b in range(parameters):
        for k in range(branches):
            current[b, k] = previous[b, k]
    for i in range(layers):
        wrapped(current.reshape(-1), radius, row)
        count[:] = 0
        for e in range(width - 1):
            for k in range(branches):
                count[k] += row[e, k]
        for b in range(parameters):
            for k in range(branches):
                count[k] += row[b + width - 1, k]  # the window rows b … b + 2r
                # Without short cuts (no branches to mispredict): usable, score and bound, and a window hit.
                reached = (
                    usable[i, b, k]
                    & (sign * values[i, b, k] >= threshold)
                    & (bounds[i, b, k] >= floor)
                    & (count[k] > 0)
                )
                count[k] -= row[b, k]
                current[b, k] = reached
                out[i, b, k] = reached
