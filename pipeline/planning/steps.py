"""One layer of each dynamic-programming recursion, exact under the joint-step limit.

Both steps take the previous pose's array ``(A, B, K)`` (flat state index
``(a·B + b)·K + k``), the transition's :class:`~pipeline.planning.modes.Rule`, its
:class:`~pipeline.planning.transitions.JointStepLayer` and the rule's
:class:`~pipeline.planning.window_edges.WindowEdges`. They aggregate whole windows
where every edge passes the joint step (or the rule has none), nothing where no edge
passes, and the passing edges one by one for the mixed targets:

* :func:`best_predecessor`: the largest previous bottleneck value over the allowed
  predecessors (−inf: none);
* :func:`least_motion`: the least previous motion + transition motion over the allowed
  predecessors (inf: none);
* :func:`least_motion_predecessor`: for the backtracking, the predecessor of one
  target that attains its least motion (ties: the smallest flat index).
"""

from __future__ import annotations

import numpy as np

from pipeline.planning.modes import Rule
from pipeline.planning.problem import FloatArray
from pipeline.planning.transitions import JointStepLayer
from pipeline.planning.window_edges import WindowEdges
from pipeline.planning.windows import window_max, window_min_linear


def best_predecessor(previous: FloatArray, rule: Rule, layer: JointStepLayer, edges: WindowEdges) -> FloatArray:
    """For every state, the largest ``previous`` value over its allowed predecessors."""
    window = window_max(window_max(previous, rule.parameter_radius, 1, True), rule.tool_radius, 0, False)
    if rule.branch_any:
        if layer.all_ok is None:
            best = np.broadcast_to(window.max(axis=2, keepdims=True), previous.shape)
        else:
            best = np.where(layer.all_ok, window[:, :, None, :], -np.inf).max(axis=3)
    else:
        best = window if layer.all_ok is None else np.where(layer.all_ok, window, -np.inf)
    if layer.mixed.size:
        best = np.array(best)
        sources = layer.sources if layer.sources is not None else edges.sources(layer.mixed)[0]
        values = np.where(layer.passing, np.take(previous.reshape(-1), sources), -np.inf)
        best.reshape(-1)[layer.mixed] = values.max(axis=0)
    return best


def least_motion(previous: FloatArray, rule: Rule, layer: JointStepLayer, edges: WindowEdges) -> FloatArray:
    """For every state, the least ``previous + motion`` over its allowed predecessors."""
    value = window_min_linear(previous, rule.parameter_radius, 1, True, edges.beta_step)
    value = window_min_linear(value, rule.tool_radius, 0, False, edges.tool_step)
    if rule.branch_any:
        candidates = value[:, :, None, :] + edges.branch_change
        if layer.all_ok is not None:
            candidates = np.where(layer.all_ok, candidates, np.inf)
        value = candidates.min(axis=3)
    elif layer.all_ok is not None:
        value = np.where(layer.all_ok, value, np.inf)
    if layer.mixed.size:
        value = np.array(value)
        sources = layer.sources if layer.sources is not None else edges.sources(layer.mixed)[0]
        total = np.take(previous.reshape(-1), sources) + edges.motion(layer.mixed)
        value.reshape(-1)[layer.mixed] = np.where(layer.passing, total, np.inf).min(axis=0)
    return value


def least_motion_predecessor(
    previous: FloatArray, rule: Rule, layer: JointStepLayer, edges: WindowEdges, target: int
) -> int:
    """The allowed predecessor (flat index) of least ``previous + motion`` into flat ``target``.

    Ties go to the smallest flat index. ``target`` must have a finite least motion.
    """
    sources, allowed, motion = edges.of_target(target)
    row = int(np.searchsorted(layer.mixed, target))
    if row < layer.mixed.size and layer.mixed[row] == target:
        allowed = layer.passing[:, row]
    elif layer.all_ok is not None:
        if rule.branch_any:  # all_ok (A, B, K, K'): row ``target``, column the edge's source branch
            allowed = allowed & layer.all_ok.reshape(-1, edges.branches)[target][edges.dk]
        else:
            allowed = allowed & layer.all_ok.reshape(-1)[target]
    total = np.where(allowed, np.take(previous.reshape(-1), sources) + motion, np.inf)
    return int(sources[total == total.min()].min())
