"""The explicit edges of a transition rule's windows, for states resolved edge by edge.

Every target state has the same ``E`` candidate edges, in a fixed order: tool offsets
``−ra … ra`` × parameter offsets ``−rb … rb`` (every index once when the window covers
the circle) × source branches (only the target's own for same-branch rules).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pipeline.planning.modes import Rule
from pipeline.planning.problem import PathProblem
from pipeline.types import BoolArray, FloatArray, IntArray


class WindowEdges:
    """The ``E`` window edges of every target under one rule, with their motion (rad).

    ``sources`` and ``motion`` serve many targets at once, ``of_target`` one.
    """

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
        # The offsets of each axis, in the order the edges run through them (tool, parameter, branch).
        self.tool_offsets, self.parameter_offsets, self.branch_offsets = (
            np.ascontiguousarray(d, dtype=np.int64) for d in (da, db, dk)
        )
        grid = np.meshgrid(self.tool_offsets, self.parameter_offsets, self.branch_offsets, indexing="ij")
        self.da, self.db, self.dk = (g.ravel() for g in grid)
        zero = np.zeros_like(self.da)
        self.offset_motion = problem.motion_rad(np.stack([self.da, self.db, zero], axis=-1), np.zeros(3, np.int64))
        # The motion of each tool offset alone (rad), added to a whole row's least motion.
        self.tool_motion = np.abs(self.tool_offsets) * problem.tool_rotation_spacing_rad
        # Lookup tables (E, A) and (E, B) by target a and b: source a (clipped onto the grid)
        # and its on-grid flag, source b.
        tool = self.da[:, None] + np.arange(rotations)
        self._inside = (tool >= 0) & (tool < rotations)
        self._source_a = np.where(self._inside, tool, 0) * (parameters * branches)
        self._source_b = ((self.db[:, None] + np.arange(parameters)) % parameters) * branches
        self._source_k = self.dk if rule.branch_any else None
        self.parameters, self.branches = parameters, branches
        # Failing edges point at this extra slot, which holds the recursion's neutral value.
        self.sentinel = problem.n_states
        self.index_type: type[np.unsignedinteger[Any]] = (
            np.uint16 if self.sentinel <= np.iinfo(np.uint16).max else np.uint32
        )
        # Constants of the least-motion recursion.
        self.beta_step = problem.parameter_spacing_rad
        self.tool_step = problem.tool_rotation_spacing_rad
        self.branch_change = problem.branch_change_cost_rad * (1.0 - np.eye(branches))  # [target k, source k']

    @property
    def count(self) -> int:
        """E, the number of candidate edges of a target."""
        return int(self.da.size)

    def sources(self, targets: IntArray) -> tuple[IntArray, BoolArray]:
        """Flat sources ``(E, F)`` of flat ``targets`` (F,) and whether each lies on the grid."""
        rotations, parameters, branches = self.problem.state_shape
        a, rest = np.divmod(targets, parameters * branches)
        b, k = np.divmod(rest, branches)
        sources = self._source_b.take(b, axis=1)
        sources += k if self._source_k is None else self._source_k[:, None]
        if rotations == 1:
            return sources, np.broadcast_to(self._inside[:, :1], sources.shape)
        sources += self._source_a.take(a, axis=1)
        return sources, self._inside.take(a, axis=1)

    def of_target(self, target: int) -> tuple[IntArray, BoolArray, FloatArray]:
        """Sources (E,), on-grid flags and motion of the edges into one flat ``target``."""
        a, rest = divmod(target, self.parameters * self.branches)
        b, k = divmod(rest, self.branches)
        sources = self._source_a[:, a] + self._source_b[:, b] + (self.dk if self.rule.branch_any else k)
        motion = self.offset_motion
        if self.rule.branch_any:
            motion = motion + self.problem.branch_change_cost_rad * (self.dk != k)
        return sources, self._inside[:, a], motion
