"""The window edges of mixed targets, compiled: checked one by one, then aggregated.

A *mixed* target (:mod:`pipeline.planning.transitions`) has a window in which some
edges pass the joint-step limit and others do not.

* :func:`mixed_passing` checks each of its ``E`` edges: the source lies on the grid,
  takes part (``ok``), and ``max_i |q_i(t) − q_i(s)| ≤ L`` in float64 — the exact
  test that the float32 screening of the other targets reproduces — leaving an edge
  as soon as one joint fails.
* :func:`mixed_extreme` aggregates the passing edges of every mixed target for one
  step of the recursions (:mod:`pipeline.planning.steps`): the largest previous value,
  or the least previous motion plus the edge's motion, reading the edges as the layer
  keeps them (flat sources with failing ones at the sentinel, or one bit per edge with
  the sources derived from the window tables) without building an ``(E, M)`` array.

Both are single compiled loops over targets and edges.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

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


@numba.njit(cache=True, nogil=True)
def _extreme(  # pragma: no cover - compiled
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
    for m in range(targets.size):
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


def mixed_extreme(
    previous_ext: FloatArray,
    targets: IntArray,
    kept: NDArray[np.integer[Any]] | None,
    packed: np.ndarray | None,
    edges: WindowEdges,
    *,
    minimise: bool,
) -> FloatArray:
    """Per mixed target (flat ``targets`` (M,)): the largest ``previous_ext[s]`` over its passing edges
    (−inf: none), or with ``minimise`` the least ``previous_ext[s]`` + the edge's motion (rad; inf: none).

    The passing edges are ``kept`` ``(E, M)`` flat sources (failing ones at the sentinel
    ``n_states``) or ``packed`` ``(⌈E/8⌉, M)`` bits (:func:`numpy.packbits` along the edges).
    """
    source_a, _, source_b, source_k = edges.lookup_tables()
    out = np.empty(targets.size)
    no_sources = np.zeros((0, 0), dtype=np.int64)
    no_bits = np.zeros((0, 0), dtype=np.uint8)
    _extreme(
        np.ascontiguousarray(previous_ext, dtype=float),
        np.ascontiguousarray(targets, dtype=np.int64),
        no_sources if kept is None else np.ascontiguousarray(kept, dtype=np.int64),
        no_bits if packed is None else np.ascontiguousarray(packed, dtype=np.uint8),
        source_a,
        source_b,
        source_k,
        edges.rule.branch_any,
        np.asarray(edges.problem.state_shape, dtype=np.int64),
        np.ascontiguousarray(edges.offset_motion, dtype=float),
        float(edges.problem.branch_change_cost_rad),
        minimise,
        out,
    )
    return out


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
