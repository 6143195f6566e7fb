"""The compiled passes of :mod:`pipeline.planning.sparse_line_dp` (numba): work per target, not per state.

Shapes and masks as in :mod:`pipeline.planning.line_kernels` (``B`` parameter values,
``K`` branches, ``W = 2r + 1`` window edges, flat state ``b·K + k``, bit ``d`` for the
edge from ``(b + d − r) mod B``, ``full`` for a whole window). The targets of a pose are
listed by ascending flat index; ``offsets`` ``(m + 1,)`` delimit each pose's list in the
flat arrays. Rows of previous values are dense ``(B·K,)``: −inf (pass 1) or +inf (pass 2)
where a state is not a target. Every value is the one the dense kernels compute, bit for bit.
"""

from __future__ import annotations

import numba
import numpy as np

from pipeline.planning.line_kernels import masked_best, masked_least
from pipeline.planning.window_kernels import window_of_row, window_scratch


@numba.njit(cache=True, nogil=True)
def gathered_states(  # pragma: no cover - compiled
    targets: np.ndarray,
    source_ok: np.ndarray,
    radius: int,
    row_of: np.ndarray,
    pose: np.ndarray,
    parameter: np.ndarray,
    branch: np.ndarray,
) -> int:
    """Numbers the states whose joint angles :func:`edge_masks` reads: the targets of poses
    ``1 … m`` (``targets`` ``(m + 1, B, K)``, poses ``0 … m``; pose 0's are not read) and the
    sources taking part (``source_ok`` ``(m, B, K)``, poses ``0 … m − 1``) in their windows, found
    per pose as the window maxima of the next pose's targets. Both as uint8. ``row_of``
    ``(m + 1, B, K)`` gets each one's row (pose by pose, ascending flat index), −1 elsewhere;
    ``pose``, ``parameter``, ``branch`` (capacity: their count) the states of the rows.
    Returns their count."""
    layers, parameters, branches = source_ok.shape
    states = parameters * branches
    words = (states + 7) // 8
    row, scratch, window = window_scratch(parameters, branches, radius, targets)
    kept = np.zeros(8 * words, dtype=np.uint8)
    packed = kept.view(np.uint64)  # eight states a word: most words of a pose hold no kept state
    count = 0
    for i in range(layers + 1):
        listed = targets[i].reshape(-1)
        if i < layers:
            window_of_row(targets[i + 1].reshape(-1), radius, row, scratch, window)
            sources = source_ok[i].reshape(-1)
            own = np.uint8(i > 0)
            for j in range(np.uint64(states)):
                kept[j] = (listed[j] & own) | (sources[j] & window[j])
        else:
            kept[:states] = listed
        rows = row_of[i].reshape(-1)
        rows[:] = -1
        for w in range(words):
            if packed[w]:
                for j in range(8 * w, 8 * w + 8):
                    if kept[j]:
                        rows[j] = count
                        pose[count], parameter[count], branch[count] = i, j // branches, j % branches
                        count += 1
    return count


@numba.njit(cache=True, nogil=True, parallel=True)
def edge_masks(  # pragma: no cover - compiled
    q: np.ndarray,
    row_of: np.ndarray,
    source_ok: np.ndarray,
    flat: np.ndarray,
    offsets: np.ndarray,
    radius: int,
    limit: float,
    full: np.uint64,
    out: np.ndarray,
) -> None:
    """The edge masks ``out`` (per listed target) of the transitions into poses ``1 … m``.

    ``q`` ``(N, n)``: the joint angles of the gathered states; ``row_of`` ``(m + 1, B, K)``: the
    row of ``q`` holding each state of poses ``0 … m`` (−1: not gathered; every target and
    every source taking part in its window are). ``source_ok`` ``(m, B, K)``: the
    states of poses ``0 … m − 1`` taking part as sources. An edge passes when its source
    takes part and ``|Δq_i| ≤ limit`` for every joint, in float64.
    """
    layers, parameters, branches = source_ok.shape
    joints = q.shape[1]
    width = 2 * radius + 1
    for i in numba.prange(layers):
        for j in range(offsets[i], offsets[i + 1]):
            target = flat[j]
            b, k = target // branches, target % branches
            row = row_of[i + 1, b, k]
            mask = np.uint64(0)
            taking_part = np.uint64(0)
            source = b - radius + (parameters if b < radius else 0)
            for d in range(width):
                if source_ok[i, source, k]:
                    bit = np.uint64(1) << np.uint64(d)
                    taking_part |= bit
                    other = row_of[i, source, k]
                    fits = True
                    for n in range(joints):
                        if not abs(q[row, n] - q[other, n]) <= limit:
                            fits = False
                            break
                    if fits:
                        mask |= bit
                source += 1
                if source == parameters:
                    source = 0
            out[j] = full if mask == taking_part else mask


@numba.njit(cache=True, nogil=True, inline="always")
def _advance(row: np.ndarray, flat: np.ndarray, offsets: np.ndarray, i: int, listed: np.ndarray, fill: float) -> None:
    """Turn the dense ``row`` of pose ``i − 1``'s values (the run's first ``row``: any) into pose ``i``'s:
    ``fill`` off its listed targets, ``listed`` ``[offsets[i] : offsets[i + 1]]`` on them. Costs per target,
    except for the first pose of the run."""
    if i == 0:
        row[:] = fill
    else:
        for j in range(offsets[i - 1], offsets[i]):
            row[flat[j]] = fill
    for j in range(offsets[i], offsets[i + 1]):
        row[flat[j]] = listed[j]


@numba.njit(cache=True, nogil=True)
def bottleneck_run(  # pragma: no cover - compiled
    previous: np.ndarray,
    score: np.ndarray,
    flat: np.ndarray,
    offsets: np.ndarray,
    masks: np.ndarray,
    parameters: int,
    radius: int,
    out: np.ndarray,
) -> float:
    """Pass 1 over the listed targets of poses ``1 … m``: ``min(score, largest previous value over
    the passing edges)``, ``score`` per target (a whole window's mask has every bit). ``previous``
    ``(B·K,)``: the values of pose 0 (dense, −inf off the targets); on return ``out`` ``(B·K,)``
    holds pose ``m``'s, dense. Returns the largest value of pose ``m`` (−inf: nothing reached)."""
    branches = previous.size // parameters
    width = 2 * radius + 1
    last = previous.copy()
    current = np.empty(flat.size)
    best_of_pose = -np.inf
    for i in range(offsets.size - 1):
        best_of_pose = -np.inf
        for j in range(offsets[i], offsets[i + 1]):
            target = flat[j]
            b, k = target // branches, target % branches
            first = b - radius + (parameters if b < radius else 0)
            current[j] = min(score[j], masked_best(last, masks[j], first, width, parameters, branches, k))
            if current[j] > best_of_pose:
                best_of_pose = current[j]
        _advance(last, flat, offsets, i, current, -np.inf)
    out[:] = last
    return best_of_pose


@numba.njit(cache=True, nogil=True)
def motion_run(  # pragma: no cover - compiled
    previous: np.ndarray,
    reaches: np.ndarray,
    flat: np.ndarray,
    offsets: np.ndarray,
    masks: np.ndarray,
    parameters: int,
    radius: int,
    step_cost: float,
    edge_motion: np.ndarray,
    full: np.uint64,
    motion: np.ndarray,
    out: np.ndarray,
) -> None:
    """Pass 2 over the listed targets of poses ``1 … m``: ``motion`` (rad, per target) the least previous
    motion + edge motion over the passing edges where ``reaches`` (the target's score reaches the
    bottleneck), +inf elsewhere. ``previous`` ``(B·K,)``: pose 0's motion (dense, +inf off the
    targets); on return ``out`` ``(B·K,)`` holds pose ``m``'s, dense.

    A whole window takes :func:`~pipeline.planning.windows.window_min_linear`'s value: its
    doubling of the radius, run on the window's ``2r + 1`` entries alone, performs the very
    operations the dense pass performs for that target (so gives the same bits).
    """
    branches = previous.size // parameters
    width = 2 * radius + 1
    last = previous.copy()
    local = np.empty(width)
    for i in range(offsets.size - 1):
        for j in range(offsets[i], offsets[i + 1]):
            target = flat[j]
            if not reaches[j]:
                motion[j] = np.inf
                continue
            b, k = target // branches, target % branches
            mask = masks[j]
            first = b - radius + (parameters if b < radius else 0)
            if mask == full:
                source = first
                for d in range(width):
                    local[d] = last[source * branches + k]
                    source += 1
                    if source == parameters:
                        source = 0
                # In place: entry e of a level reads entries e, e + t and e + 2t of the one before,
                # none of which an earlier entry of the level has overwritten.
                size, covered = width, 0
                while covered < radius:
                    t = min(covered + 1, radius - covered)
                    shift = t * step_cost
                    for e in range(size - 2 * t):
                        side = min(local[e], local[e + 2 * t]) + shift
                        local[e] = min(side, local[e + t])
                    size -= 2 * t
                    covered += t
                least = local[0]
            else:
                least = masked_least(last, mask, first, width, parameters, branches, k, edge_motion)
            motion[j] = least + 0.0
        _advance(last, flat, offsets, i, motion, np.inf)
    out[:] = last


@numba.njit(cache=True, nogil=True, inline="always")
def _motion_of(flat: np.ndarray, motion: np.ndarray, low: int, high: int, state: int) -> float:
    """The motion of ``state`` among the targets ``flat[low:high]`` (ascending), +inf if not listed."""
    position = low + np.searchsorted(flat[low:high], state)
    if position < high and flat[position] == state:
        return float(motion[position])
    return np.inf


@numba.njit(cache=True, nogil=True)
def backtrack_run(  # pragma: no cover - compiled
    flat: np.ndarray,
    offsets: np.ndarray,
    masks: np.ndarray,
    motion: np.ndarray,
    start: int,
    stop: int,
    parameters: int,
    branches: int,
    radius: int,
    edge_motion: np.ndarray,
    full: np.uint64,
    path: np.ndarray,
) -> None:
    """From ``path[stop − 1]``, each ``path[pose − 1]`` for ``pose = stop − 1 … start``: the passing
    predecessor of least motion + edge motion (ties: the smallest flat index). ``offsets`` ``(P + 1,)``
    delimit every pose's targets in ``flat``, ``masks`` and ``motion``."""
    for pose in range(stop - 1, start - 1, -1):
        target = path[pose]
        low, high = offsets[pose], offsets[pose + 1]
        row = low + np.searchsorted(flat[low:high], target)
        mask = masks[row]
        b, k = target // branches, target % branches
        source = b - radius + (parameters if b < radius else 0)
        least, chosen = np.inf, -1
        for d in range(2 * radius + 1):
            if mask == full or (mask >> np.uint64(d)) & np.uint64(1):
                state = source * branches + k
                total = _motion_of(flat, motion, offsets[pose - 1], offsets[pose], state) + edge_motion[d]
                if total < least or (total == least and chosen >= 0 and state < chosen):
                    least, chosen = total, state
            source += 1
            if source == parameters:
                source = 0
        path[pose - 1] = chosen
