"""Exact joint-step structure of the transitions between consecutive poses.

For a target state ``t`` and a source branch ``k'``, the window of predecessors is
every valid source ``(a', b', k')`` inside the rule's tool and parameter windows. With
``W⁺_i`` and ``W⁻_i`` the largest and smallest ``q_i`` over that window,

    max over the window of max_i |q_i(t) − q_i(s)| = max_i max(W⁺_i − q_i(t), q_i(t) − W⁻_i),

because float64 subtraction is monotone in each argument and maxima select elements:
this equals what checking every edge computes, bit for bit. The windowed extrema cost
``O(log window)`` array operations (:mod:`pipeline.planning.windows`) and sort every
(target, source branch) pair into

* ``all_ok``: every edge of the window passes the joint-step limit;
* none passes: for some joint the whole window lies beyond the limit on one side;
* mixed: the rest, whose edges are checked one by one here.

Arrays are processed joint-major, ``(n, poses, A, B, K)``, with NaN marking the states
that do not take part.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.planning.modes import Rule
from pipeline.planning.problem import BoolArray, FloatArray, IntArray, PathProblem
from pipeline.planning.windows import window_extrema

@dataclass(frozen=True, eq=False)
class JointStepLayer:
    """The joint-step structure of the transition into one pose.

    ``all_ok`` is ``None`` when every edge the rule's windows allow passes the joint
    step; otherwise ``(A, B, K)`` (same-branch rules) or ``(A, B, K, K')`` (target
    branch, then source branch), True where every edge of that window passes.
    ``edge_targets`` and ``edge_sources`` (flat state indices, sorted by target) list
    the passing edges of the mixed windows, ``edge_motion`` their motion (rad);
    ``edge_starts`` is where each distinct target's run begins.
    """

    all_ok: BoolArray | None
    edge_targets: IntArray
    edge_sources: IntArray
    edge_motion: FloatArray
    edge_starts: IntArray

    @property
    def has_edges(self) -> bool:
        """True when some mixed window has passing edges."""
        return bool(self.edge_targets.size)


_EMPTY = np.zeros(0, dtype=np.int64)
UNCHECKED = JointStepLayer(None, _EMPTY, _EMPTY, np.zeros(0), _EMPTY)


def parameter_offsets(parameters: int, radius: int) -> IntArray:
    """Distinct index offsets of a periodic window of ``radius`` steps (mod B)."""
    if 2 * radius + 1 >= parameters:
        return np.arange(parameters, dtype=np.int64)
    return np.arange(-radius, radius + 1, dtype=np.int64)


def classify(problem: PathProblem, pose: int, ok: BoolArray, rule: Rule) -> list[JointStepLayer]:
    """Joint-step structure of the transitions into poses ``pose … pose + m − 1``.

    ``ok`` ``(m + 1, A, B, K)`` marks the states of poses ``pose − 1 … pose + m − 1`` that
    take part, as sources of the next pose and as targets of the previous one
    (invalid states never may; narrower masks, such as the reachable states, may be used).
    """
    count = ok.shape[0] - 1
    if not rule.checks_joints:
        return [UNCHECKED] * count
    limit = rule.joint_limit_rad
    block = np.ascontiguousarray(np.moveaxis(problem.q[pose - 1 : pose + count], -1, 0))
    np.copyto(block, np.nan, where=~ok[None])
    source, target = block[:, :-1], block[:, 1:]
    w_high, w_low = window_extrema(source, rule.parameter_radius, 3, True)
    w_high = window_extrema(w_high, rule.tool_radius, 2, False)[0]
    w_low = window_extrema(w_low, rule.tool_radius, 2, False)[1]
    target_ok = ok[1:]
    branches = ok.shape[3]
    picks = [slice(k, k + 1) for k in range(branches)] if rule.branch_any else [slice(None)]
    all_ok = np.zeros(target_ok.shape + ((branches,) if rule.branch_any else ()), dtype=bool)
    mixed = np.zeros_like(all_ok)
    for k, pick in enumerate(picks):
        up = w_high[..., pick] - target  # per joint: max over the window of q_i(s) − q_i(t)
        down = target - w_low[..., pick]  # per joint: max over the window of q_i(t) − q_i(s)
        every = np.maximum(up, down).max(axis=0) <= limit  # NaN (no source) fails
        nothing = np.minimum(up, down).min(axis=0) < -limit
        at = (Ellipsis, k) if rule.branch_any else (Ellipsis,)
        all_ok[at] = every & target_ok
        mixed[at] = target_ok & ~every & ~nothing
    edges = _mixed_edges(problem, source, target, w_high, w_low, mixed, rule)
    layers = []
    for position in range(count):
        targets, sources, motion = edges[position]
        starts = np.flatnonzero(np.r_[True, targets[1:] != targets[:-1]]) if targets.size else _EMPTY
        layers.append(JointStepLayer(all_ok[position], targets, sources, motion, starts))
    return layers


def _mixed_edges(
    problem: PathProblem,
    source: FloatArray,
    target: FloatArray,
    w_high: FloatArray,
    w_low: FloatArray,
    mixed: BoolArray,
    rule: Rule,
) -> list[tuple[IntArray, IntArray, FloatArray]]:
    """Passing edges ``(targets, sources, motion)`` of every mixed window, per layer, by target.

    Only the joints that bind somewhere in an entry's window (window extremum beyond
    the limit, or no source at all) are checked edge by edge; the others pass every edge.
    """
    joints, count, rotations, parameters, branches = source.shape
    states = rotations * parameters * branches
    entries = [e.astype(np.int64) for e in np.nonzero(mixed)]
    layer, a, b, k = entries[:4]
    source_branch = entries[4] if rule.branch_any else k
    da = np.arange(-rule.tool_radius, rule.tool_radius + 1, dtype=np.int64)
    db = parameter_offsets(parameters, rule.parameter_radius)
    da_grid, db_grid = (g.ravel() for g in np.meshgrid(da, db, indexing="ij"))
    source_flat = source.reshape(joints, count * states)
    target_index = (a * parameters + b) * branches + k
    q_target = target.reshape(joints, count * states)[:, layer * states + target_index]  # (n, M)
    window_index = layer * states + (a * parameters + b) * branches + source_branch
    high = w_high.reshape(joints, count * states)[:, window_index] - q_target
    low = q_target - w_low.reshape(joints, count * states)[:, window_index]
    binding = ~(np.maximum(high, low) <= rule.joint_limit_rad)  # (n, M); NaN binds
    src_a = a[:, None] + da_grid
    passing = (src_a >= 0) & (src_a < rotations)
    src = (np.clip(src_a, 0, rotations - 1) * parameters + (b[:, None] + db_grid) % parameters) * branches
    src += source_branch[:, None]
    src_global = layer[:, None] * states + src
    for joint in range(joints):
        rows = np.flatnonzero(binding[joint])
        if rows.size:
            step = np.abs(q_target[joint, rows, None] - source_flat[joint, src_global[rows]])
            passing[rows] &= step <= rule.joint_limit_rad  # NaN (absent source) fails
    rows, cols = np.nonzero(passing)
    all_layer, all_target, all_source = layer[rows], target_index[rows], src[rows, cols]
    order = np.argsort(all_layer * states + all_target, kind="stable")
    all_layer, all_target, all_source = all_layer[order], all_target[order], all_source[order]
    shape = (rotations, parameters, branches)
    motion = problem.motion_rad(
        np.stack(np.unravel_index(all_source, shape), axis=-1), np.stack(np.unravel_index(all_target, shape), axis=-1)
    )
    bounds = np.searchsorted(all_layer, np.arange(count + 1))
    return [
        (all_target[lo:hi], all_source[lo:hi], motion[lo:hi]) for lo, hi in zip(bounds[:-1], bounds[1:], strict=True)
    ]
