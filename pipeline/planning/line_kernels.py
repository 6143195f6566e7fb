"""The compiled passes of :mod:`pipeline.planning.line_dp` (numba): one call per chunk of poses.

Shapes: ``B`` parameter values, ``K`` branches, ``n`` joints, ``W = 2r + 1`` window
edges (parameter offsets ``−r … r``, periodic, ``W < B``); flat state index ``b·K + k``.
An edge mask holds bit ``d`` for the edge from ``(b + d − r) mod B``; the all-ones mask
``full`` marks a *whole* window (every edge from a source taking part passes), any other
mask lists the passing edges. Angles in rad.
"""

from __future__ import annotations

import numba
import numpy as np

from pipeline.planning.window_kernels import window_maxima, wrapped


@numba.njit(cache=True, nogil=True, parallel=True)
def edge_masks(  # pragma: no cover - compiled
    q: np.ndarray,
    source_ok: np.ndarray,
    target_ok: np.ndarray,
    radius: int,
    limit: float,
    full: np.uint64,
    out: np.ndarray,
) -> None:
    """The edge masks ``out`` ``(m, B, K)`` of the transitions into poses ``1 … m`` of ``q`` ``(m + 1, B, K, n)``.

    ``source_ok`` ``(m, B, K)``: the states of poses ``0 … m − 1`` taking part as sources;
    ``target_ok`` ``(m, B, K)``: the targets to resolve (others get 0). An edge passes when
    its source takes part and ``|Δq_i| ≤ limit`` for every joint, in float64; every edge
    is checked, one parameter offset and branch at a time along the parameter axis (the
    angles laid out joint by joint so that the comparisons run in SIMD lanes).
    """
    layers, parameters, branches = target_ok.shape
    joints = q.shape[3]
    width = 2 * radius + 1
    extended = parameters + 2 * radius
    for m in numba.prange(layers):
        target = np.empty((joints, parameters))
        source = np.empty((joints, extended))
        present = np.empty(extended, dtype=np.uint8)
        fits = np.empty(parameters, dtype=np.uint8)
        mask = np.empty(parameters, dtype=np.uint64)
        taking_part = np.empty(parameters, dtype=np.uint64)
        for k in range(branches):
            for b in range(parameters):
                for j in range(joints):
                    target[j, b] = q[m + 1, b, k, j]
            b = parameters - radius
            for i in range(extended):
                if b >= parameters:
                    b -= parameters
                present[i] = source_ok[m, b, k]
                for j in range(joints):
                    source[j, i] = q[m, b, k, j]
                b += 1
            mask[:] = 0
            taking_part[:] = 0
            for d in range(width):
                bit = np.uint64(d)
                fits[:] = present[d : d + parameters]
                for j in range(joints):
                    row, shifted = target[j], source[j, d : d + parameters]
                    for b in range(parameters):
                        fits[b] &= np.uint8(abs(row[b] - shifted[b]) <= limit)
                for b in range(parameters):
                    mask[b] |= np.uint64(fits[b]) << bit
                    taking_part[b] |= np.uint64(present[b + d]) << bit
            for b in range(parameters):
                if not target_ok[m, b, k]:
                    out[m, b, k] = 0
                elif mask[b] == taking_part[b]:
                    out[m, b, k] = full
                else:
                    out[m, b, k] = mask[b]


@numba.njit(cache=True, nogil=True, inline="always")
def masked_best(
    last: np.ndarray, mask: np.uint64, first: int, width: int, parameters: int, branches: int, k: int
) -> float:
    """The largest ``last`` ``(B·K,)`` value (a sentinel may follow) over the edges of ``mask``
    (branch ``k``, the window from parameter ``first``, wrapped); −inf when none."""
    best = -np.inf
    source = first
    for d in range(width):
        if (mask >> np.uint64(d)) & np.uint64(1):
            candidate = last[source * branches + k]
            if candidate > best:
                best = candidate
        source += 1
        if source == parameters:
            source = 0
    return best


@numba.njit(cache=True, nogil=True, inline="always")
def masked_least(
    last: np.ndarray,
    mask: np.uint64,
    first: int,
    width: int,
    parameters: int,
    branches: int,
    k: int,
    edge_motion: np.ndarray,
) -> float:
    """The least ``last`` motion + the edge's motion over the edges of ``mask`` (as
    :func:`masked_best`); +inf when none."""
    least = np.inf
    source = first
    for d in range(width):
        if (mask >> np.uint64(d)) & np.uint64(1):
            candidate = last[source * branches + k] + edge_motion[d]
            if candidate < least:
                least = candidate
        source += 1
        if source == parameters:
            source = 0
    return least


@numba.njit(cache=True, nogil=True)
def bottleneck_run(  # pragma: no cover - compiled
    previous: np.ndarray,
    values: np.ndarray,
    valid: np.ndarray,
    sign: float,
    masks: np.ndarray,
    radius: int,
    full: np.uint64,
    out: np.ndarray,
) -> None:
    """Pass 1 over poses ``1 … m``: from the bottleneck values ``previous`` ``(B·K,)`` of the pose before,
    ``out`` ``(m, B·K)`` = min(score, largest previous value over the passing edges), score =
    ``sign·values`` ``(m, B, K)`` where ``valid``, −inf elsewhere (maxima select elements: exact)."""
    layers, parameters, branches = valid.shape
    width = 2 * radius + 1
    extended = parameters + 2 * radius
    row = np.empty((extended, branches))
    scratch = np.empty((extended, branches))
    window = np.empty((parameters, branches))
    for m in range(layers):
        last = previous if m == 0 else out[m - 1]
        wrapped(last, radius, row)
        window_maxima(row, width, scratch, window)
        for b in range(parameters):
            first = b - radius + (parameters if b < radius else 0)
            for k in range(branches):
                t = b * branches + k
                if not valid[m, b, k]:
                    out[m, t] = -np.inf
                    continue
                mask = masks[m, b, k]
                best = window[b, k] if mask == full else masked_best(last, mask, first, width, parameters, branches, k)
                out[m, t] = min(sign * values[m, b, k], best)


@numba.njit(cache=True, nogil=True)
def motion_run(  # pragma: no cover - compiled
    motion: np.ndarray,
    start: int,
    values: np.ndarray,
    valid: np.ndarray,
    sign: float,
    threshold: float,
    masks: np.ndarray,
    radius: int,
    step_cost: float,
    edge_motion: np.ndarray,
    full: np.uint64,
) -> None:
    """Pass 2 over poses ``start … start + m − 1`` of ``motion`` ``(P, B·K + 1)`` (rad; from row ``start − 1``).

    A state whose score ``sign·values`` reaches ``threshold`` (and is valid) gets the least
    previous motion + edge motion over its passing edges, others +inf. A whole window
    takes :func:`~pipeline.planning.windows.window_min_linear`'s value, by the same
    doubling of the radius in the same order (so the same bits); a partial one sums each
    edge's previous motion and ``edge_motion`` ``(W,)`` (the planner's motion of the offset).
    """
    layers, parameters, branches = valid.shape
    width = 2 * radius + 1
    extended = parameters + 2 * radius
    table = np.empty((extended, branches))
    scratch = np.empty((extended, branches))
    for m in range(layers):
        pose = start + m
        last = motion[pose - 1]
        wrapped(last, radius, table)
        size, covered = extended, 0
        current, spare = table, scratch
        while covered < radius:
            t = min(covered + 1, radius - covered)
            shift = t * step_cost
            for i in range(size - 2 * t):
                for k in range(branches):
                    side = min(current[i, k], current[i + 2 * t, k]) + shift
                    spare[i, k] = min(side, current[i + t, k])
            current, spare = spare, current
            size -= 2 * t
            covered += t
        row = current
        for b in range(parameters):
            first = b - radius + (parameters if b < radius else 0)
            for k in range(branches):
                t = b * branches + k
                value = sign * values[m, b, k]
                if not (valid[m, b, k] and value >= threshold):
                    motion[pose, t] = np.inf
                    continue
                mask = masks[m, b, k]
                least = (
                    row[b, k]
                    if mask == full
                    else masked_least(last, mask, first, width, parameters, branches, k, edge_motion)
                )
                motion[pose, t] = least + 0.0


@numba.njit(cache=True, nogil=True, inline="always")
def _predecessor(  # pragma: no cover - compiled
    previous: np.ndarray,
    target: int,
    mask: np.uint64,
    parameters: int,
    branches: int,
    radius: int,
    edge_motion: np.ndarray,
    full: np.uint64,
) -> int:
    """The passing predecessor (flat) of least ``previous`` motion + edge motion into flat ``target``
    (ties: the smallest flat index); −1 when none has a finite one."""
    b, k = target // branches, target % branches
    source = b - radius + (parameters if b < radius else 0)
    least, chosen = np.inf, -1
    for d in range(2 * radius + 1):
        if mask == full or (mask >> np.uint64(d)) & np.uint64(1):
            total = previous[source * branches + k] + edge_motion[d]
            flat = source * branches + k
            if total < least or (total == least and chosen >= 0 and flat < chosen):
                least, chosen = total, flat
        source += 1
        if source == parameters:
            source = 0
    return chosen


@numba.njit(cache=True, nogil=True)
def backtrack_run(  # pragma: no cover - compiled
    motion: np.ndarray,
    masks: np.ndarray,
    start: int,
    stop: int,
    radius: int,
    edge_motion: np.ndarray,
    full: np.uint64,
    flat: np.ndarray,
) -> None:
    """The backtracking over the line transitions into poses ``stop − 1`` down to ``start``: from
    ``flat[stop − 1]``, each ``flat[pose − 1]`` the passing predecessor of least motion (:func:`_predecessor`)
    in ``motion`` ``(P, B·K + 1)``, with the edge masks ``masks`` ``(P, B, K)``."""
    parameters, branches = masks.shape[1], masks.shape[2]
    for pose in range(stop - 1, start - 1, -1):
        target = flat[pose]
        mask = masks[pose, target // branches, target % branches]
        flat[pose - 1] = _predecessor(motion[pose - 1], target, mask, parameters, branches, radius, edge_motion, full)
