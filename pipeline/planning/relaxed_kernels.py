"""The compiled steps of :mod:`pipeline.planning.relaxed_bounds` for one redundancy parameter (numba).

Shapes: ``B`` parameter values (periodic), ``K`` branches; one transition keeps the
branch and moves the parameter by at most ``r`` grid steps. Scores are in the planner's
score units (the value, negated for a minimised index; −inf where not usable). Rows are
flat (``b·K + k``, all branches at once) with unsigned indices (see
:mod:`~pipeline.planning.window_kernels`).
"""

from __future__ import annotations

import numba
import numpy as np

from pipeline.planning.window_kernels import window_of_row, window_scratch


@numba.njit(cache=True, nogil=True)
def relaxed_run(  # pragma: no cover - compiled
    previous: np.ndarray,
    values: np.ndarray,
    usable: np.ndarray,
    sign: float,
    radius: int,
    start: int,
    stride: int,
    sample: np.ndarray,
    last: np.ndarray,
) -> None:
    """The relaxed values ``F`` of poses ``0 … m − 1`` of ``values`` ``(m, B, K)``, from ``previous`` ``(B, K)``,
    the pose before's: ``F_i(b, k) = min(score_i, max_{|d| ≤ r} F_{i−1}((b + d) mod B, k))``.

    Only a sample is kept: the state of flat index ``start + i·B·K + j`` (``start``: the run's first
    state in the whole problem) goes to ``sample[index // stride]`` when ``index`` is a multiple of
    ``stride``. ``last`` ``(B, K)`` gets pose ``m − 1``'s values; ``usable`` as uint8. Maxima and minima
    select elements, so the values are exact.
    """
    layers, parameters, branches = values.shape
    states = parameters * branches
    current = previous.copy().reshape(-1)
    row, scratch, window = window_scratch(parameters, branches, radius, current)
    for i in range(layers):
        window_of_row(current, radius, row, scratch, window)
        score, ok = values[i].reshape(-1), usable[i].reshape(-1)
        for j in range(np.uint64(states)):
            current[j] = min(sign * score[j] if ok[j] else -np.inf, window[j])
        first = start + i * states
        j = (-first) % stride
        while j < states:
            sample[(first + j) // stride] = current[j]
            j += stride
    last[:] = current.reshape((parameters, branches))


@numba.njit(cache=True, nogil=True)
def reached_forward(  # pragma: no cover - compiled
    previous: np.ndarray,
    values: np.ndarray,
    usable: np.ndarray,
    sign: float,
    threshold: float,
    radius: int,
    out: np.ndarray,
) -> None:
    """Which states of poses ``0 … m − 1`` a relaxed path reaches from the first pose through states that
    *qualify* — usable, score above −inf and ≥ ``threshold`` — given ``previous`` ``(B, K)``, the pose
    before's: ``out`` ``(m, B, K)`` (0 or 1). A state is reached when it qualifies and some state of
    its window at the pose before is reached (the window's maximum). ``previous``, ``usable`` and
    ``out`` as uint8 (views of the boolean arrays)."""
    layers, parameters, branches = values.shape
    last = previous.reshape(-1)
    row, scratch, window = window_scratch(parameters, branches, radius, last)
    for i in range(layers):
        window_of_row(last, radius, row, scratch, window)
        score, ok = values[i].reshape(-1), usable[i].reshape(-1)
        reached = out[i].reshape(-1)
        for j in range(np.uint64(reached.size)):
            # Without short cuts (no branches to mispredict): usable, score, and a window hit.
            value = sign * score[j]
            reached[j] = ok[j] & (value >= threshold) & (value > -np.inf) & window[j]
        last = reached


@numba.njit(cache=True, nogil=True)
def reached_backward(following: np.ndarray, radius: int, out: np.ndarray) -> None:  # pragma: no cover - compiled
    """Keeps of the states ``out`` ``(m, B, K)`` (0 or 1, in place) those from which a relaxed path through
    kept states reaches the end: pose ``i``'s where some state of its window at pose ``i + 1`` is kept,
    from pose ``m − 1`` (against ``following`` ``(B, K)``, the pose after) down to 0. All uint8."""
    layers, parameters, branches = out.shape
    last = following.reshape(-1)
    row, scratch, window = window_scratch(parameters, branches, radius, last)
    for i in range(layers - 1, -1, -1):
        window_of_row(last, radius, row, scratch, window)
        kept = out[i].reshape(-1)
        for j in range(np.uint64(kept.size)):
            kept[j] &= window[j]
        last = kept
