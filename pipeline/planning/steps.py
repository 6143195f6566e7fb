"""One layer of each dynamic-programming recursion: the best predecessor of every state.

Both take the previous layer's array ``(A, B, K)`` (flat state index ``(a·B + b)·K + k``),
the transition's :class:`~pipeline.planning.modes.Rule` and its
:class:`~pipeline.planning.transitions.JointStepLayer`, and aggregate over exactly the
allowed predecessors: windows where every edge passes the joint step, the listed
edges of mixed windows, nothing elsewhere.

* :func:`best_predecessor`: ``max`` of the previous bottleneck values (−inf: none).
* :func:`least_predecessor`: ``min`` of previous motion + transition motion, with the
  predecessor's flat index; ties keep the smaller index as each stage sees them
  (tool-rotation window, parameter window, branch, listed edges).
"""

from __future__ import annotations

import numpy as np

from pipeline.planning.modes import Rule
from pipeline.planning.problem import FloatArray, IntArray, PathProblem
from pipeline.planning.transitions import JointStepLayer
from pipeline.planning.windows import NO_PAYLOAD, window_argmin, window_max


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


def least_predecessor(
    previous: FloatArray,
    rule: Rule,
    layer: JointStepLayer,
    problem: PathProblem,
) -> tuple[FloatArray, IntArray]:
    """For every state, the least ``previous + motion`` over its allowed predecessors.

    Returns the values (inf: no predecessor) and the predecessors' flat indices
    (:data:`~pipeline.planning.windows.NO_PAYLOAD` where none).
    """
    shape = previous.shape
    flat_index = np.arange(previous.size, dtype=np.int64).reshape(shape)
    value, source = window_argmin(
        previous, flat_index, rule.parameter_radius, 1, True, problem.parameter_spacing_rad
    )
    value, source = window_argmin(value, source, rule.tool_radius, 0, False, problem.tool_rotation_spacing_rad)
    if rule.branch_any:
        branches = shape[2]
        change = problem.branch_change_cost_rad * (1.0 - np.eye(branches))  # [target k, source k']
        candidates = value[:, :, None, :] + change
        origins = np.broadcast_to(source[:, :, None, :], candidates.shape)
        if layer.all_ok is not None:
            candidates = np.where(layer.all_ok, candidates, np.inf)
        value = candidates.min(axis=3)
        source = np.where(candidates == value[..., None], origins, NO_PAYLOAD).min(axis=3)
    elif layer.all_ok is not None:
        value = np.where(layer.all_ok, value, np.inf)
        source = np.where(layer.all_ok, source, NO_PAYLOAD)
    if layer.has_edges:
        value, source = _merge_edges(previous, value, source, layer, problem)
    return value, source


def _merge_edges(
    previous: FloatArray,
    value: FloatArray,
    source: IntArray,
    layer: JointStepLayer,
    problem: PathProblem,
) -> tuple[FloatArray, IntArray]:
    """Fold the listed edges of mixed windows into the window candidates."""
    rotations, parameters, branches = problem.state_shape
    targets, sources, starts = layer.edge_targets, layer.edge_sources, layer.edge_starts
    target_state = np.stack(np.unravel_index(targets, (rotations, parameters, branches)), axis=-1)
    source_state = np.stack(np.unravel_index(sources, (rotations, parameters, branches)), axis=-1)
    edge_value = previous.reshape(-1)[sources] + problem.motion_rad(source_state, target_state)
    run_best = np.minimum.reduceat(edge_value, starts)
    run_length = np.diff(np.r_[starts, targets.size])
    is_best = edge_value == np.repeat(run_best, run_length)
    # Sources ascend within a run, so the first best edge has the smallest index.
    run_source = np.minimum.reduceat(np.where(is_best, sources, NO_PAYLOAD), starts)
    value = np.array(value)
    source = np.array(source)
    flat_value, flat_source = value.reshape(-1), source.reshape(-1)
    run_target = targets[starts]
    old_value, old_source = flat_value[run_target], flat_source[run_target]
    better = (run_best < old_value) | ((run_best == old_value) & (run_source < old_source))
    flat_value[run_target] = np.where(better, run_best, old_value)
    flat_source[run_target] = np.where(better, run_source, old_source)
    return value, source
