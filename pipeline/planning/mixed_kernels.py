"""The compiled loops of :mod:`pipeline.planning.mixed_edges` (numba), in a module of their own
so that loading numba (about a second) waits until a DP first resolves mixed targets.

``check`` and ``extreme`` take flat arrays only; their callers in
:mod:`pipeline.planning.mixed_edges` document the arguments. The targets are shared out
among numba's threads; each target's result depends on that target alone.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, parallel=True)
def check(  # pragma: no cover - compiled
    q: np.ndarray,
    ok: np.ndarray,
    layer_of: np.ndarray,
    targets: np.ndarray,
    source_a: np.ndarray,
    inside: np.ndarray,
    source_b: np.ndarray,
    source_k: np.ndarray,
    per_branch: bool,
    shape: np.ndarray,
    limit: float,
    passing: np.ndarray,
    sources: np.ndarray,
) -> None:
    parameters, branches = shape[1], shape[2]
    states = shape[0] * parameters * branches
    joints = q.shape[1]
    for m in numba.prange(targets.size):
        target = targets[m]
        a = target // (parameters * branches)
        b = (target // branches) % parameters
        k = target % branches
        target_row = (layer_of[m] + 1) * states + target
        source_base = layer_of[m] * states
        for e in range(source_b.shape[0]):
            source = source_a[e, a] + source_b[e, b] + (source_k[e] if per_branch else k)
            sources[e, m] = source
            if not inside[e, a] or not ok[source_base + source]:
                continue
            row = source_base + source
            fits = True
            for j in range(joints):
                if not abs(q[target_row, j] - q[row, j]) <= limit:
                    fits = False
                    break
            passing[e, m] = fits


@numba.njit(cache=True, nogil=True, parallel=True)
def extreme(  # pragma: no cover - compiled
    previous: np.ndarray,
    targets: np.ndarray,
    kept: np.ndarray,
    packed: np.ndarray,
    source_a: np.ndarray,
    source_b: np.ndarray,
    source_k: np.ndarray,
    per_branch: bool,
    shape: np.ndarray,
    motion: np.ndarray,
    branch_change_rad: float,
    minimise: bool,
    out: np.ndarray,
) -> None:
    parameters, branches = shape[1], shape[2]
    sentinel = shape[0] * parameters * branches
    from_kept = kept.shape[0] > 0
    for m in numba.prange(targets.size):
        target = targets[m]
        a = target // (parameters * branches)
        b = (target // branches) % parameters
        k = target % branches
        best = np.inf if minimise else -np.inf
        for e in range(source_b.shape[0]):
            if from_kept:
                source = kept[e, m]
                if source == sentinel:
                    continue
            else:
                if not (packed[e >> 3, m] >> (7 - (e & 7))) & 1:
                    continue
                source = source_a[e, a] + source_b[e, b] + (source_k[e] if per_branch else k)
            if minimise:
                # The offset's motion, plus the cost of a branch change (the planner's motion).
                step = motion[e] + (branch_change_rad if source_k[e] != k else 0.0) if per_branch else motion[e]
                value = previous[source] + step
                if value < best:
                    best = value
            elif previous[source] > best:
                best = previous[source]
        out[m] = best
