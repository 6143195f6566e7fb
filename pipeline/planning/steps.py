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
  predecessors (inf: none) and the predecessor's flat index; mixed targets break ties
  by the smallest flat index, windows as :mod:`pipeline.planning.windows` states.
"""

from __future__ import annotations

import numpy as np

from pipeline.planning.modes import Rule
from pipeline.planning.problem import FloatArray, IntArray
from pipeline.planning.transitions import JointStepLayer
from pipeline.planning.window_edges import WindowEdges
from pipeline.planning.windows import window_argmin_linear, window_max

_NO_SOURCE = np.iinfo(np.int64).max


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
        best.reshape(-1)[layer.mixed] = values.max(axis=1)
    return best


def least_motion(
    previous: FloatArray, rule: Rule, layer: JointStepLayer, edges: WindowEdges
) -> tuple[FloatArray, IntArray]:
    """For every state, the least ``previous + motion`` over its allowed predecessors, and its flat index."""
    value, origin = window_argmin_linear(previous, edges.state_index, rule.parameter_radius, 1, True, edges.beta_step)
    value, origin = window_argmin_linear(value, origin, rule.tool_radius, 0, False, edges.tool_step)
    if rule.branch_any:
        candidates = value[:, :, None, :] + edges.branch_change
        if layer.all_ok is not None:
            candidates = np.where(layer.all_ok, candidates, np.inf)
        branch = np.argmin(candidates, axis=3)[..., None]
        value = np.take_along_axis(candidates, branch, axis=3)[..., 0]
        origin = np.take_along_axis(np.broadcast_to(origin[:, :, None, :], candidates.shape), branch, axis=3)[..., 0]
    elif layer.all_ok is not None:
        value = np.where(layer.all_ok, value, np.inf)
    if layer.mixed.size:
        value, origin = np.array(value), np.array(origin)
        sources = layer.sources if layer.sources is not None else edges.sources(layer.mixed)[0]
        total = np.where(layer.passing, np.take(previous.reshape(-1), sources) + edges.motion(layer.mixed, sources), np.inf)
        least = total.min(axis=1)
        value.reshape(-1)[layer.mixed] = least
        origin.reshape(-1)[layer.mixed] = np.where(total == least[:, None], sources, _NO_SOURCE).min(axis=1)
    return value, origin
