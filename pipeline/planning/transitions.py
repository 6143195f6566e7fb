"""Exact joint-step structure of the transitions between consecutive poses.

For a target state ``t`` and a source branch ``k'``, the window of predecessors is
every valid source ``(a', b', k')`` inside the rule's tool and parameter windows. With
``W⁺_i`` and ``W⁻_i`` the largest and smallest ``q_i`` over that window,

    max over the window of max_i |q_i(t) − q_i(s)| = max_i max(W⁺_i − q_i(t), q_i(t) − W⁻_i),

because rounded subtraction is monotone in each argument and maxima select elements.
The windowed extrema cost ``O(log window)`` array operations
(:mod:`pipeline.planning.windows`) and sort every (target, source branch) pair into

* ``all_ok``: every edge of the window passes the joint-step limit;
* none passes: for some joint the whole window lies beyond the limit on one side;
* mixed: the rest, whose edges are checked one by one here.

The screening runs in float32 (half the memory traffic) with a proven margin. For
float64 angles ``x, y`` with ``|x|, |y| ≤ Q`` (``Q`` = ``joint_bound_rad``), the float32
difference of their float32 roundings differs from the float64 difference by at most
``4·Q·2⁻²⁴·(1 + 2⁻²⁴) + 2·Q·2⁻⁵³ < 5·Q·2⁻²⁴ = m``; float32 rounding is monotone, so the
float32 window extremum is the rounding of the float64 one. Hence a float32 extremum
``≤ L − m`` proves every float64 edge ``≤ L``, and one ``< −L − m`` proves every edge
``< −L``; anything closer to the limit is checked edge by edge, first in float32 with
the same margin and, within the margin, in float64. The classification therefore agrees
exactly with checking every edge in float64. Thresholds are float64
scalars so that comparisons run in float64.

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


def _margin(problem: PathProblem) -> float:
    """The float32 screening margin m = 5·Q·2⁻²⁴ (rad), plus the float32 subnormal spacing."""
    return 5.0 * problem.joint_bound_rad * 2.0**-24 + 2.0**-149


def classify(problem: PathProblem, pose: int, ok: BoolArray, rule: Rule) -> list[JointStepLayer]:
    """Joint-step structure of the transitions into poses ``pose … pose + m − 1``.

    ``ok`` ``(m + 1, A, B, K)`` marks the states of poses ``pose − 1 … pose + m − 1`` that
    take part, as sources of the next pose and as targets of the previous one
    (invalid states never may; narrower masks, such as the reachable states, may be used).
    """
    count = ok.shape[0] - 1
    if not rule.checks_joints:
        return [UNCHECKED] * count
    margin = _margin(problem)
    sure_pass = np.float64(rule.joint_limit_rad - margin)
    sure_fail = np.float64(-rule.joint_limit_rad - margin)
    absent = np.where(ok, np.float32(0.0), np.float32(np.nan))  # adding it marks the absent states
    block = np.empty((problem.n_joints,) + ok.shape, dtype=np.float32)
    np.add(np.moveaxis(problem.q[pose - 1 : pose + count], -1, 0), absent, out=block)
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
        every = np.maximum(up, down).max(axis=0) <= sure_pass  # NaN (no source) fails
        nothing = np.minimum(up, down).min(axis=0) < sure_fail
        at = (Ellipsis, k) if rule.branch_any else (Ellipsis,)
        all_ok[at] = every & target_ok
        mixed[at] = target_ok & ~every & ~nothing
    edges = _mixed_edges(problem, pose, block, (w_high, w_low), mixed, rule, margin)
    layers = []
    for position in range(count):
        targets, sources, motion = edges[position]
        starts = np.flatnonzero(np.r_[True, targets[1:] != targets[:-1]]) if targets.size else _EMPTY
        layers.append(JointStepLayer(all_ok[position], targets, sources, motion, starts))
    return layers


def _mixed_edges(
    problem: PathProblem,
    pose: int,
    block: FloatArray,
    windows: tuple[FloatArray, FloatArray],
    mixed: BoolArray,
    rule: Rule,
    margin: float,
) -> list[tuple[IntArray, IntArray, FloatArray]]:
    """Passing edges ``(targets, sources, motion)`` of every mixed window, per layer, by target.

    A joint whose float32 window extrema already pass (``≤ L − margin``) passes every
    edge of the window; the other joints are screened edge by edge on the float32
    ``block`` (n, m + 1, A, B, K) with the same margin, and the edges within the margin
    of the limit are checked in float64 on ``problem.q``. Absent sources are NaN in
    ``block`` and fail the screening of any binding joint, and every mixed window has one.
    Entries come from ``np.nonzero`` in C order, so the edges are already sorted by
    (layer, target).
    """
    joints, poses, rotations, parameters, branches = block.shape
    states = rotations * parameters * branches
    limit = rule.joint_limit_rad
    sure_pass, maybe_pass = np.float64(limit - margin), np.float64(limit + margin)
    entries = np.nonzero(mixed)
    layer, a, b, k = entries[:4]
    source_branch = entries[4] if rule.branch_any else k
    da = np.arange(-rule.tool_radius, rule.tool_radius + 1, dtype=np.int64)
    db = parameter_offsets(parameters, rule.parameter_radius)
    da_grid, db_grid = (g.ravel() for g in np.meshgrid(da, db, indexing="ij"))  # (O,)
    zero = np.zeros_like(da_grid)
    offset_motion = problem.motion_rad(np.stack([da_grid, db_grid, zero], axis=-1), np.zeros(3, dtype=np.int64))
    wrapped = (np.arange(parameters)[:, None] + db_grid) % parameters  # (B, O): source b per offset
    target_index = (a * parameters + b) * branches + k
    columns = block.reshape(joints, poses * states)
    q_target = np.take(columns, (layer + 1) * states + target_index, axis=1)  # (n, M)
    window_column = layer * states + (a * parameters + b) * branches + source_branch
    w_high, w_low = (w.reshape(joints, -1) for w in windows)
    high = np.take(w_high, window_column, axis=1) - q_target
    low = q_target - np.take(w_low, window_column, axis=1)
    binding = ~(np.maximum(high, low) <= sure_pass)  # (n, M); NaN binds
    src_a = a[:, None] + da_grid  # (M, O)
    inside = (src_a >= 0) & (src_a < rotations)
    src = (np.clip(src_a, 0, rotations - 1) * parameters + wrapped[b]) * branches + source_branch[:, None]
    column = src + (layer * states)[:, None]
    sure, maybe = inside.copy(), inside.copy()
    for joint in range(joints):
        rows = np.flatnonzero(binding[joint])
        if rows.size:
            step = np.abs(np.take(columns[joint], column[rows]) - q_target[joint, rows, None])
            sure[rows] &= step <= sure_pass  # NaN (absent source) fails
            maybe[rows] &= step <= maybe_pass
    close = np.flatnonzero(maybe & ~sure)
    if close.size:
        entry, offset = np.divmod(close, da_grid.size)
        source_pose = pose - 1 + layer[entry]
        q_rows = problem.q.reshape(-1, joints)  # a view: PathProblem keeps q C-contiguous
        exact_source = np.take(q_rows, source_pose * states + src[entry, offset], axis=0)
        exact_target = np.take(q_rows, (source_pose + 1) * states + target_index[entry], axis=0)
        sure.reshape(-1)[close] = np.abs(exact_target - exact_source).max(axis=1) <= limit
    entry, offset = np.divmod(np.flatnonzero(sure), da_grid.size)
    all_layer, all_target, all_source = layer[entry], target_index[entry], src[entry, offset]
    motion = offset_motion[offset] + problem.branch_change_cost_rad * (source_branch[entry] != k[entry])
    bounds = np.searchsorted(all_layer, np.arange(poses))
    return [
        (all_target[lo:hi], all_source[lo:hi], motion[lo:hi]) for lo, hi in zip(bounds[:-1], bounds[1:], strict=True)
    ]
