"""The compiled aggregation of :mod:`pipeline.planning.mixed_edges` (numba), in a module of its own
so that loading numba (about a second) waits until a DP first resolves mixed targets.

``extreme`` takes flat arrays only; its caller in :mod:`pipeline.planning.mixed_edges`
documents the arguments. The targets are shared out among numba's threads; each
target's result depends on that target alone.
"""

from __future__ import annotations

import numba
import numpy as np

from pipeline.planning.screen_kernels import PARTIAL_ROW, WHOLE_ROW


@numba.njit(cache=True, nogil=True, inline="always")
def _reached(best: float, bound: float, minimise: bool) -> bool:
    return best <= bound if minimise else best >= bound


@numba.njit(cache=True, nogil=True, parallel=True)
def extreme(  # pragma: no cover - compiled
    previous: np.ndarray,
    row_window: np.ndarray,
    targets: np.ndarray,
    bound: np.ndarray,
    packed: np.ndarray,
    codes: np.ndarray,
    tool_offsets: np.ndarray,
    parameter_offsets: np.ndarray,
    branch_offsets: np.ndarray,
    per_branch: bool,
    shape: np.ndarray,
    motion: np.ndarray,
    tool_motion: np.ndarray,
    branch_change_rad: float,
    minimise: bool,
    out: np.ndarray,
) -> None:
    rotations, parameters, branches = shape[0], shape[1], shape[2]
    sources = branch_offsets.size
    row_edges = parameter_offsets.size * sources
    for m in numba.prange(targets.size):
        target = targets[m]
        a = target // (parameters * branches)
        b = (target // branches) % parameters
        k = target % branches
        best = np.inf if minimise else -np.inf
        if _reached(best, bound[m], minimise):
            out[m] = best  # not needed
            continue
        # Whole rows first: one read each.
        for i in range(tool_offsets.size):
            source_a = a + tool_offsets[i]
            if source_a < 0 or source_a >= rotations:
                continue  # no edge of this row passes
            for s in range(sources):
                if codes[m, i * sources + s] != WHOLE_ROW:
                    continue
                source_k = branch_offsets[s] if per_branch else k
                value = row_window[(source_a * parameters + b) * branches + source_k]
                if minimise:
                    value += tool_motion[i]
                    if source_k != k:
                        value += branch_change_rad
                    if value < best:
                        best = value
                elif value > best:
                    best = value
        # Then partial rows edge by edge, until the bound is reached.
        for i in range(tool_offsets.size):
            if _reached(best, bound[m], minimise):
                break
            source_a = a + tool_offsets[i]
            partial = False
            for s in range(sources):
                partial = partial or codes[m, i * sources + s] == PARTIAL_ROW
            if not partial or source_a < 0 or source_a >= rotations:
                continue
            source_b = (b + parameter_offsets[0]) % parameters
            for d in range(parameter_offsets.size):  # the offsets ascend by one
                first = i * row_edges + d * sources
                for s in range(sources):
                    e = first + s
                    if not (packed[m, e >> 3] >> (7 - (e & 7))) & 1:
                        continue  # only partial rows have bits
                    source_k = branch_offsets[s] if per_branch else k
                    source = (source_a * parameters + source_b) * branches + source_k
                    if minimise:
                        # The offset's motion, plus the cost of a branch change (the planner's motion).
                        step = motion[e] + (branch_change_rad if source_k != k else 0.0) if per_branch else motion[e]
                        value = previous[source] + step
                        if value < best:
                            best = value
                    elif previous[source] > best:
                        best = previous[source]
                source_b += 1
                if source_b == parameters:
                    source_b = 0
        out[m] = best
