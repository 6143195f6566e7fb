"""The window edges of mixed targets checked one by one, compiled.

A *mixed* target (:mod:`pipeline.planning.transitions`) has a window in which some
edges pass the joint-step limit and others do not, so each of its ``E`` edges is
checked: the source lies on the grid, takes part (``ok``), and
``max_i |q_i(t) − q_i(s)| ≤ L`` in float64 — the exact test that the float32
screening of the other targets reproduces. One compiled loop over targets and edges,
leaving a target's edge as soon as one joint fails.
"""

from __future__ import annotations

import numba
import numpy as np

from pipeline.planning.window_edges import WindowEdges
from pipeline.types import BoolArray, FloatArray, IntArray


@numba.njit(cache=True, nogil=True)
def _check(  # pragma: no cover - compiled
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
    for m in range(targets.size):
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


def mixed_passing(
    exact: FloatArray, ok: BoolArray, layer_of: IntArray, targets: IntArray, edges: WindowEdges
) -> tuple[BoolArray, IntArray]:
    """Which window edges ``(E, M)`` of the mixed ``targets`` pass, exactly, and their flat sources ``(E, M)``.

    ``exact`` ``(m + 1, A, B, K, n)`` are the joint angles (rad) of poses ``pose − 1 …
    pose + m − 1`` and ``ok`` ``(m + 1, A, B, K)`` the states taking part; target
    ``targets[i]`` (flat) belongs to pose ``pose + layer_of[i]``, its sources to the pose
    before.
    """
    q = np.ascontiguousarray(exact, dtype=float).reshape(-1, exact.shape[-1])
    flags = np.ascontiguousarray(ok, dtype=np.bool_).reshape(-1)
    count = edges.count
    passing = np.zeros((count, targets.size), dtype=np.bool_)
    sources = np.zeros((count, targets.size), dtype=np.int64)
    per_branch = edges.rule.branch_any
    _check(
        q,
        flags,
        np.ascontiguousarray(layer_of, dtype=np.int64),
        np.ascontiguousarray(targets, dtype=np.int64),
        *edges.lookup_tables(),
        per_branch,
        np.asarray(edges.problem.state_shape, dtype=np.int64),
        float(edges.rule.joint_limit_rad),
        passing,
        sources,
    )
    return passing, sources
