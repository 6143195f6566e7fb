"""The explicit edges of a transition rule's windows, for states resolved edge by edge.

Every target state has the same ``E`` candidate edges, in a fixed order: tool offsets
``−ra … ra`` × parameter offsets ``−rb … rb`` (every index once when the window covers
the circle) × source branches (only the target's own for same-branch rules).
"""

from __future__ import annotations

import numpy as np

from pipeline.planning.modes import Rule
from pipeline.planning.problem import BoolArray, FloatArray, IntArray, PathProblem


def _largest_step(q_target: FloatArray, q_source: FloatArray) -> FloatArray:
    """``max_i |q_target_i − q_source_i|`` over the last axis (rad)."""
    step = np.abs(q_target - q_source)
    out: FloatArray = step[..., 0].copy()
    for joint in range(1, step.shape[-1]):
        np.maximum(out, step[..., joint], out=out)
    return out


class WindowEdges:
    """The ``E`` window edges of every target under one rule, with their motion."""

    def __init__(self, problem: PathProblem, rule: Rule) -> None:
        rotations, parameters, branches = problem.state_shape
        self.problem = problem
        self.rule = rule
        da = np.arange(-min(rule.tool_radius, rotations - 1), min(rule.tool_radius, rotations - 1) + 1)
        if 2 * rule.parameter_radius + 1 >= parameters:
            db = np.arange(parameters)
        else:
            db = np.arange(-rule.parameter_radius, rule.parameter_radius + 1)
        dk = np.arange(branches) if rule.branch_any else np.zeros(1, dtype=np.int64)
        grid = np.meshgrid(da.astype(np.int64), db.astype(np.int64), dk.astype(np.int64), indexing="ij")
        self.da, self.db, self.dk = (g.ravel() for g in grid)
        zero = np.zeros_like(self.da)
        self.offset_motion = problem.motion_rad(np.stack([self.da, self.db, zero], axis=-1), np.zeros(3, np.int64))
        # Lookup tables by target a and b: source a (clipped onto the grid), on-grid flag, source b.
        tool = np.arange(rotations)[:, None] + self.da
        self._inside = (tool >= 0) & (tool < rotations)
        self._source_a = np.where(self._inside, tool, 0) * (parameters * branches)
        self._source_b = ((np.arange(parameters)[:, None] + self.db) % parameters) * branches
        self._source_k = self.dk if rule.branch_any else None
        # Constants of the least-motion recursion.
        self.state_index = np.arange(problem.n_states, dtype=np.int64).reshape(problem.state_shape)
        self.beta_step = problem.parameter_spacing_rad
        self.tool_step = problem.tool_rotation_spacing_rad
        self.branch_change = problem.branch_change_cost_rad * (1.0 - np.eye(branches))  # [target k, source k']

    @property
    def count(self) -> int:
        """E, the number of candidate edges of a target."""
        return int(self.da.size)

    def sources(self, targets: IntArray) -> tuple[IntArray, BoolArray]:
        """Flat sources ``(F, E)`` of flat ``targets`` (F,) and whether each lies on the grid."""
        rotations, parameters, branches = self.problem.state_shape
        a, rest = np.divmod(targets, parameters * branches)
        b, k = np.divmod(rest, branches)
        sources = np.take(self._source_b, b, axis=0)
        sources += k[:, None] if self._source_k is None else self._source_k
        if rotations == 1:
            return sources, np.broadcast_to(self._inside[0], sources.shape)
        sources += np.take(self._source_a, a, axis=0)
        return sources, np.take(self._inside, a, axis=0)

    def motion(self, targets: IntArray, sources: IntArray) -> FloatArray:
        """Motion (rad) of the edges ``sources`` (F, E) → ``targets`` (F,)."""
        if not self.rule.branch_any:
            return np.broadcast_to(self.offset_motion, sources.shape)
        branches = self.problem.state_shape[2]
        change = self.dk != (targets % branches)[:, None]
        out: FloatArray = self.offset_motion + self.problem.branch_change_cost_rad * change
        return out

    def passing(self, pose: int, targets: IntArray, sources: IntArray, inside: BoolArray) -> BoolArray:
        """Edges ``(F, E)`` into ``pose`` that lie on the grid and pass the joint step (float64)."""
        joints = self.problem.n_joints
        q_source = np.take(self.problem.q[pose - 1].reshape(-1, joints), sources, axis=0)
        q_target = np.take(self.problem.q[pose].reshape(-1, joints), targets, axis=0)[:, None, :]
        return inside & (_largest_step(q_target, q_source) <= self.rule.joint_limit_rad)
