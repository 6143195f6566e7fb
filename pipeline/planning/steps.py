"""One layer of each dynamic-programming recursion, and one step of the backtracking.

The recursions take the previous pose's array ``(A, B, K)`` (flat state index
``(a·B + b)·K + k``), the transition's :class:`~pipeline.planning.modes.Rule` and its
:class:`~pipeline.planning.transitions.JointStepLayer`, and aggregate over exactly the
allowed predecessors: whole windows where every edge passes the joint step, the
listed edges of mixed windows, nothing elsewhere.

* :func:`best_predecessor`: ``max`` of the previous bottleneck values (−inf: none).
* :func:`least_motion`: ``min`` of previous motion + transition motion (inf: none).
* :func:`least_motion_predecessor`: the predecessor one target's least motion comes
  from, found by checking each of its edges; ties go to the smallest flat index.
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


def least_motion_predecessor(
    problem: PathProblem,
    rule: Rule,
    previous: FloatArray,
    pose: int,
    target: tuple[int, int, int],
) -> tuple[int, int, int]:
    """The allowed predecessor at ``pose − 1`` of least ``previous + motion`` into ``target``.

    Every edge of the target's windows is checked (joint step included); states with
    ``previous = inf`` are excluded. Ties go to the smallest flat index.
    """
    rotations, parameters, branches = problem.state_shape
    a, b, k = target
    da = np.arange(max(0, a - rule.tool_radius), min(rotations, a + rule.tool_radius + 1), dtype=np.int64)
    db = (b + parameter_offsets(parameters, rule.parameter_radius)) % parameters
    dk = np.arange(branches, dtype=np.int64) if rule.branch_any else np.array([k], dtype=np.int64)
    grid = np.stack([g.ravel() for g in np.meshgrid(da, db, dk, indexing="ij")], axis=-1)
    flat = (grid[:, 0] * parameters + grid[:, 1]) * branches + grid[:, 2]
    order = np.argsort(flat)
    grid, flat = grid[order], flat[order]
    total = previous.reshape(-1)[flat] + problem.motion_rad(grid, np.array(target))
    if rule.checks_joints:
        step = np.abs(problem.q[pose, a, b, k] - problem.q[pose - 1, grid[:, 0], grid[:, 1], grid[:, 2]]).max(axis=-1)
        total = np.where(step <= rule.joint_limit_rad, total, np.inf)
    best = int(np.argmin(total))
    return int(grid[best, 0]), int(grid[best, 1]), int(grid[best, 2])
