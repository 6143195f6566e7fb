"""The compiled step of :mod:`pipeline.planning.relaxed_bounds` for one redundancy parameter (numba).

Shapes: ``B`` parameter values (periodic), ``K`` branches; one transition keeps the
branch and moves the parameter by at most ``r`` grid steps. Scores are in the planner's
score units (the value, negated for a minimised index; −inf where not usable).
"""

from __future__ import annotations

import numba
import numpy as np

from pipeline.planning.window_kernels import window_maxima, wrapped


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
    Rows of all branches at once (flat ``b·K + k``, unsigned indices: see
    :mod:`~pipeline.planning.window_kernels`); maxima and minima select elements, so the values are exact.
    """
    layers, parameters, branches = values.shape
    width = 2 * radius + 1
    extended = parameters + 2 * radius
    row = np.empty((extended, branches))
    scratch = np.empty((extended, branches))
    window = np.empty(parameters * branches)
    current = following.copy().reshape(-1)
    for i in range(layers - 1, -1, -1):
        wrapped(current, radius, row)
        window_maxima(row, width, scratch, window.reshape((parameters, branches)))
        score, ok, bound = values[i].reshape(-1), usable[i].reshape(-1), bounds[i].reshape(-1)
        for j in range(np.uint64(current.size)):
            value = min(sign * score[j] if ok[j] else -np.inf, window[j])
            current[j] = value
            bound[j] = value
    first[:] = current.reshape((parameters, branches))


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
        score, ok, bound = values[i].reshape(-1), usable[i].reshape(-1), bounds[i].reshape(-1)
        reached = out[i].reshape(-1)
        for j in range(np.uint64(reached.size)):
            # Without short cuts (no branches to mispredict): usable, score and bound, and a window hit.
            reached[j] = ok[j] & (sign * score[j] >= threshold) & (bound[j] >= floor) & window[j]
        last = reached
