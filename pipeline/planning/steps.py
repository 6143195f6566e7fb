"""One layer of each dynamic-programming recursion, exact under the joint-step limit.

Both steps take the previous pose's array ``(A, B, K)`` (flat state index
``(a·B + b)·K + k``) and the transition's :class:`~pipeline.planning.modes.Rule`:

* :func:`best_predecessor`: for every state, the largest previous bottleneck value over
  its allowed predecessors (−inf: none);
* :func:`least_motion`: the least previous motion + transition motion over its allowed
  predecessors (inf: none), and that predecessor's flat index.

Without a joint-step limit the windows are aggregated directly
(:mod:`pipeline.planning.windows`). With one, the window's best element is found
first, together with its origin, and that single edge is checked: when it passes, the
window's best is the best over the allowed edges — the window holds every allowed
edge, and the best one is allowed. Only the targets whose best edge fails are
resolved edge by edge (:class:`WindowEdges`), so the result is exactly what checking
every edge gives, at the cost of one joint-step check per state where the limit
rarely binds.
"""

from __future__ import annotations

import numpy as np

from pipeline.planning.modes import Rule
from pipeline.planning.problem import BoolArray, FloatArray, IntArray, PathProblem
from pipeline.planning.windows import window_argmax, window_argmin_linear, window_max


def _largest_step(q_target: FloatArray, q_source: FloatArray) -> FloatArray:
    """``max_i |q_target_i − q_source_i|`` over the last axis (rad)."""
    step = np.abs(q_target - q_source)
    out: FloatArray = np.maximum(step[..., 0], step[..., 1 % step.shape[-1]])
    for joint in range(2, step.shape[-1]):
        np.maximum(out, step[..., joint], out=out)
    return out


class WindowEdges:
    """Every edge of a rule's windows, for resolving targets edge by edge.

    ``E`` edges per target: tool offsets × parameter offsets × source branches (one,
    the target's own, for same-branch rules), with their motion without the branch term.
    """

    def __init__(self, problem: PathProblem, rule: Rule) -> None:
        rotations, parameters, branches = problem.state_shape
        self.problem = problem
        self.rule = rule
        da = np.arange(-rule.tool_radius, rule.tool_radius + 1, dtype=np.int64)
        if 2 * rule.parameter_radius + 1 >= parameters:
            db = np.arange(parameters, dtype=np.int64)
        else:
            db = np.arange(-rule.parameter_radius, rule.parameter_radius + 1, dtype=np.int64)
        dk = np.arange(branches, dtype=np.int64) if rule.branch_any else np.zeros(1, dtype=np.int64)
        self.da, self.db, self.dk = (g.ravel() for g in np.meshgrid(da, db, dk, indexing="ij"))
        zero = np.zeros_like(self.da)
        self.motion = problem.motion_rad(np.stack([self.da, self.db, zero], axis=-1), np.zeros(3, dtype=np.int64))

    def edges(self, targets: IntArray) -> tuple[IntArray, BoolArray, FloatArray]:
        """Sources ``(F, E)`` of flat ``targets`` (F,), whether they lie on the grid, their motion."""
        problem = self.problem
        rotations, parameters, branches = problem.state_shape
        a, rest = np.divmod(targets, parameters * branches)
        b, k = np.divmod(rest, branches)
        src_a = a[:, None] + self.da
        inside = (src_a >= 0) & (src_a < rotations)
        src_b = (b[:, None] + self.db) % parameters
        src_k = self.dk if self.rule.branch_any else k[:, None]
        sources = (np.clip(src_a, 0, rotations - 1) * parameters + src_b) * branches + src_k
        motion = self.motion + problem.branch_change_cost_rad * (src_k != k[:, None])
        return sources, inside, motion

    def allowed(self, pose: int, targets: IntArray, sources: IntArray, inside: BoolArray) -> BoolArray:
        """Edges ``(F, E)`` into ``pose`` that lie on the grid and pass the joint step."""
        joints = self.problem.n_joints
        q_source = np.take(self.problem.q[pose - 1].reshape(-1, joints), sources, axis=0)
        q_target = np.take(self.problem.q[pose].reshape(-1, joints), targets, axis=0)[:, None, :]
        return inside & (_largest_step(q_target, q_source) <= self.rule.joint_limit_rad)


def _flat_index(shape: tuple[int, ...]) -> IntArray:
    return np.arange(int(np.prod(shape)), dtype=np.int64).reshape(shape)


def _failing(problem: PathProblem, pose: int, rule: Rule, origin: IntArray, needed: BoolArray) -> IntArray:
    """Flat targets where ``needed`` and the edge from ``origin`` fails the joint step."""
    joints = problem.n_joints
    q_target = problem.q[pose].reshape(-1, joints)
    q_source = np.take(problem.q[pose - 1].reshape(-1, joints), origin.reshape(-1), axis=0)
    passes = _largest_step(q_target, q_source) <= rule.joint_limit_rad
    return np.flatnonzero(needed.reshape(-1) & ~passes)


def best_predecessor(
    previous: FloatArray, rule: Rule, problem: PathProblem, pose: int, needed: BoolArray, edges: WindowEdges
) -> FloatArray:
    """For every state, the largest ``previous`` value over its allowed predecessors.

    Exact wherever ``needed`` (A, B, K); elsewhere it may exceed the true value.
    ``edges`` must belong to ``rule``.
    """
    if not rule.checks_joints:
        window = window_max(window_max(previous, rule.parameter_radius, 1, True), rule.tool_radius, 0, False)
        if rule.branch_any:
            return np.broadcast_to(window.max(axis=2, keepdims=True), previous.shape)
        return window
    value, origin = window_argmax(previous, _flat_index(previous.shape), rule.parameter_radius, 1, True)
    value, origin = window_argmax(value, origin, rule.tool_radius, 0, False)
    if rule.branch_any:
        branch = np.argmax(value, axis=2)[..., None]
        value = np.broadcast_to(np.take_along_axis(value, branch, axis=2), previous.shape)
        origin = np.broadcast_to(np.take_along_axis(origin, branch, axis=2), previous.shape)
    failing = _failing(problem, pose, rule, origin, needed & (value > -np.inf))
    if failing.size:
        value = np.array(value)
        sources, inside, _ = edges.edges(failing)
        allowed = edges.allowed(pose, failing, sources, inside)
        value.reshape(-1)[failing] = np.where(allowed, previous.reshape(-1)[sources], -np.inf).max(axis=1)
    return value


def least_motion(
    previous: FloatArray, rule: Rule, problem: PathProblem, pose: int, needed: BoolArray, edges: WindowEdges
) -> tuple[FloatArray, IntArray]:
    """For every state, the least ``previous + motion`` over its allowed predecessors, and its flat index.

    Exact wherever ``needed`` (A, B, K). Predecessors resolved edge by edge break ties
    by the smallest flat index. ``edges`` must belong to ``rule``.
    """
    value, origin = window_argmin_linear(
        previous, _flat_index(previous.shape), rule.parameter_radius, 1, True, problem.parameter_spacing_rad
    )
    value, origin = window_argmin_linear(value, origin, rule.tool_radius, 0, False, problem.tool_rotation_spacing_rad)
    if rule.branch_any:
        branches = previous.shape[2]
        change = problem.branch_change_cost_rad * (1.0 - np.eye(branches))  # [target k, source k']
        candidates = value[:, :, None, :] + change
        branch = np.argmin(candidates, axis=3)[..., None]
        value = np.take_along_axis(candidates, branch, axis=3)[..., 0]
        origin = np.take_along_axis(np.broadcast_to(origin[:, :, None, :], candidates.shape), branch, axis=3)[..., 0]
    if not rule.checks_joints:
        return value, origin
    failing = _failing(problem, pose, rule, origin, needed & (value < np.inf))
    if failing.size:
        value, origin = np.array(value), np.array(origin)
        sources, inside, motion = edges.edges(failing)
        allowed = edges.allowed(pose, failing, sources, inside)
        total = np.where(allowed, previous.reshape(-1)[sources] + motion, np.inf)
        least = total.min(axis=1)
        first = np.where(total == least[:, None], sources, np.iinfo(np.int64).max).min(axis=1)
        value.reshape(-1)[failing] = least
        origin.reshape(-1)[failing] = np.where(np.isfinite(least), first, 0)
    return value, origin
