"""One layer of each dynamic-programming recursion, and one step of the backtracking.

The recursions take the previous pose's array ``(A, B, K)`` (flat state index
``(a·B + b)·K + k``), the transition's :class:`~pipeline.planning.modes.Rule` and its
:class:`~pipeline.planning.transitions.JointStepLayer`, and aggregate over exactly the
allowed predecessors: whole windows where every edge passes the joint step, the
listed edges of mixed windows, nothing elsewhere.

* :func:`best_predecessor`: ``max`` of the previous bottleneck values (−inf: none).
* :func:`least_motion`: ``min`` of previous motion + transition motion (inf: none).
* :class:`PredecessorFinder`: the predecessor one target's least motion comes from,
  found by checking each of its edges; ties go to the smallest flat index.
"""

from __future__ import annotations

import numpy as np

from pipeline.planning.modes import Rule
from pipeline.planning.problem import FloatArray, PathProblem
from pipeline.planning.transitions import JointStepLayer, parameter_offsets
from pipeline.planning.windows import window_max, window_min_linear


def best_predecessor(previous: FloatArray, rule: Rule, layer: JointStepLayer) -> FloatArray:
    """For every state, the largest ``previous`` value over its allowed predecessors."""
    window = window_max(window_max(previous, rule.parameter_radius, 1, True), rule.tool_radius, 0, False)
    if rule.branch_any:
        if layer.all_ok is None:
            best = np.broadcast_to(window.max(axis=2, keepdims=True), previous.shape)
        else:
            best = np.where(layer.all_ok, window[:, :, None, :], -np.inf).max(axis=3)
    else:
        best = window if layer.all_ok is None else np.where(layer.all_ok, window, -np.inf)
    if layer.has_edges:
        best = np.array(best)
        flat = best.reshape(-1)
        targets = layer.edge_targets[layer.edge_starts]
        edge_best = np.maximum.reduceat(previous.reshape(-1)[layer.edge_sources], layer.edge_starts)
        flat[targets] = np.maximum(flat[targets], edge_best)
    return best


def least_motion(previous: FloatArray, rule: Rule, layer: JointStepLayer, problem: PathProblem) -> FloatArray:
    """For every state, the least ``previous + motion`` over its allowed predecessors."""
    window = window_min_linear(previous, rule.parameter_radius, 1, True, problem.parameter_spacing_rad)
    window = window_min_linear(window, rule.tool_radius, 0, False, problem.tool_rotation_spacing_rad)
    if rule.branch_any:
        branches = previous.shape[2]
        change = problem.branch_change_cost_rad * (1.0 - np.eye(branches))  # [target k, source k']
        candidates = window[:, :, None, :] + change
        if layer.all_ok is not None:
            candidates = np.where(layer.all_ok, candidates, np.inf)
        least = candidates.min(axis=3)
    else:
        least = window if layer.all_ok is None else np.where(layer.all_ok, window, np.inf)
    if layer.has_edges:
        least = np.array(least)
        flat = least.reshape(-1)
        targets = layer.edge_targets[layer.edge_starts]
        edge_least = np.minimum.reduceat(previous.reshape(-1)[layer.edge_sources] + layer.edge_motion, layer.edge_starts)
        flat[targets] = np.minimum(flat[targets], edge_least)
    return least


class PredecessorFinder:
    """Finds, for one target at a time, its allowed predecessor of least ``previous + motion``.

    Every edge of the target's windows is checked (joint step included); states with
    ``previous = inf`` are excluded; ties go to the smallest flat index. The window
    offsets and their motion are prepared once per rule.
    """

    def __init__(self, problem: PathProblem, rule: Rule) -> None:
        rotations, parameters, branches = problem.state_shape
        self.problem = problem
        self.rule = rule
        da = np.arange(-rule.tool_radius, rule.tool_radius + 1, dtype=np.int64)
        db = parameter_offsets(parameters, rule.parameter_radius)
        dk = np.arange(branches, dtype=np.int64) if rule.branch_any else np.zeros(1, dtype=np.int64)
        grid = [g.ravel() for g in np.meshgrid(da, db, dk, indexing="ij")]
        self.da, self.db, self.dk = grid
        periodic = np.minimum(np.abs(self.db) % parameters, parameters - np.abs(self.db) % parameters)
        self.motion = periodic * problem.parameter_spacing_rad + np.abs(self.da) * problem.tool_rotation_spacing_rad

    def __call__(self, previous: FloatArray, pose: int, target: tuple[int, int, int]) -> tuple[int, int, int]:
        """The predecessor at ``pose − 1`` of ``target`` = (a, b, k) at ``pose``."""
        problem, rule = self.problem, self.rule
        rotations, parameters, branches = problem.state_shape
        a, b, k = target
        src_a = a + self.da
        inside = (src_a >= 0) & (src_a < rotations)
        src_a = src_a[inside]
        src_b = (b + self.db[inside]) % parameters
        motion = self.motion[inside]
        if rule.branch_any:
            src_k = self.dk[inside]
            motion = motion + problem.branch_change_cost_rad * (src_k != k)
        else:
            src_k = np.full(src_a.size, k, dtype=np.int64)
        flat = (src_a * parameters + src_b) * branches + src_k
        total = previous.reshape(-1)[flat] + motion
        if rule.checks_joints:
            sources = problem.q[pose - 1].reshape(-1, problem.n_joints)[flat]
            step = np.abs(sources - problem.q[pose, a, b, k]).max(axis=1)
            total[~(step <= rule.joint_limit_rad)] = np.inf
        best = int(flat[total == total.min()].min())
        return best // (parameters * branches), (best // branches) % parameters, best % branches
