"""One layer of each dynamic-programming recursion, exact under the joint-step limit.

Both steps take the previous pose's values as a flat array ``(A·B·K + 1,)`` (flat state
index ``(a·B + b)·K + k``) whose extra last slot holds the recursion's neutral value
(−inf for the bottleneck, +inf for the motion) — the sentinel that failing edges of
mixed targets point at — and the transition's :class:`~pipeline.planning.modes.Rule`, its
:class:`~pipeline.planning.transitions.JointStepLayer` and the rule's
:class:`~pipeline.planning.window_edges.WindowEdges`. They aggregate whole windows
where every edge passes the joint step (or the rule has none), nothing where no edge
passes, and the passing edges one by one for the mixed targets; values at invalid
targets are left for the caller to mask:

* :func:`best_predecessor`: the largest previous bottleneck value over the allowed
  predecessors (−inf: none);
* :func:`least_motion`: the least previous motion + transition motion over the allowed
  predecessors (inf: none);
* :func:`least_motion_predecessor`: for the backtracking, the predecessor of one
  target that attains its least motion (ties: the smallest flat index).
"""

from __future__ import annotations

import numpy as np

from pipeline.planning import target_steps
from pipeline.planning.modes import Rule
from pipeline.planning.transitions import JointStepLayer
from pipeline.planning.window_edges import WindowEdges
from pipeline.planning.windows import window_max, window_min_linear
from pipeline.types import BoolArray, FloatArray


def best_predecessor(
    previous_ext: FloatArray, rule: Rule, layer: JointStepLayer, edges: WindowEdges, cap: FloatArray | None = None
) -> FloatArray:
    """For every state ``(A, B, K)``, the largest previous value over its allowed predecessors.

    With ``cap`` ``(A, B, K)``, a state's value is needed only up to its cap: where it reaches
    the cap, the result may be any value that does (the bottleneck pass takes the minimum
    with the state's own score). Where the states of cap > −inf are few, only they are
    evaluated (:mod:`pipeline.planning.target_steps`), to the same values.
    """
    if cap is not None:
        wanted = cap > -np.inf
        if target_steps.few(int(np.count_nonzero(wanted)), edges):
            return target_steps.best_at(previous_ext, rule, layer, edges, np.flatnonzero(wanted), cap)
    previous = previous_ext[: edges.sentinel].reshape(edges.problem.state_shape)
    row_window = window_max(previous, rule.parameter_radius, 1, True)
    window = window_max(row_window, rule.tool_radius, 0, False)
    if rule.branch_any:
        if layer.all_ok is None:
            best = np.broadcast_to(window.max(axis=2, keepdims=True), previous.shape)
        else:
            best = np.where(layer.all_ok, window[:, :, None, :], -np.inf).max(axis=3)
    else:
        best = window
    if layer.mixed.size:
        if not best.flags.writeable or np.may_share_memory(best, previous_ext):
            best = best.copy()  # never write into the caller's previous values
        bound = None if cap is None else cap.reshape(-1)[layer.mixed]
        best.reshape(-1)[layer.mixed] = layer.extreme(previous_ext, row_window, edges, minimise=False, bound=bound)
    return best


def least_motion(
    previous_ext: FloatArray, rule: Rule, layer: JointStepLayer, edges: WindowEdges, needed: BoolArray | None = None
) -> FloatArray:
    """For every state ``(A, B, K)``, the least previous + transition motion over its allowed predecessors.

    With ``needed`` ``(A, B, K)``, the states where it is False may get inf instead (the
    least-motion pass adds an infinite penalty there); where the needed states are few,
    only they are evaluated (:mod:`pipeline.planning.target_steps`), to the same values.
    """
    if needed is not None and target_steps.few(int(np.count_nonzero(needed)), edges):
        return target_steps.least_at(previous_ext, rule, layer, edges, np.flatnonzero(needed), needed)
    previous = previous_ext[: edges.sentinel].reshape(edges.problem.state_shape)
    row_window = window_min_linear(previous, rule.parameter_radius, 1, True, edges.beta_step)
    value = window_min_linear(row_window, rule.tool_radius, 0, False, edges.tool_step)
    if rule.branch_any:
        candidates = value[:, :, None, :] + edges.branch_change
        if layer.all_ok is not None:
            candidates = np.where(layer.all_ok, candidates, np.inf)
        value = candidates.min(axis=3)
    if layer.mixed.size:
        if not value.flags.writeable or np.may_share_memory(value, previous_ext):
            value = value.copy()  # never write into the caller's previous values
        bound = None if needed is None else np.where(needed.reshape(-1)[layer.mixed], -np.inf, np.inf)
        value.reshape(-1)[layer.mixed] = layer.extreme(previous_ext, row_window, edges, minimise=True, bound=bound)
    return value


def least_motion_predecessor(
    previous_ext: FloatArray, rule: Rule, layer: JointStepLayer, edges: WindowEdges, target: int
) -> int:
    """The allowed predecessor (flat index) of least previous + transition motion into flat ``target``.

    Ties go to the smallest flat index. ``target`` must have a finite least motion.
    """
    sources, allowed, motion = edges.of_target(target)
    row = int(np.searchsorted(layer.mixed, target))
    if row < layer.mixed.size and layer.mixed[row] == target:
        sources = layer.masked_sources_of(edges, row).astype(np.int64)
        allowed = sources != edges.sentinel
    elif layer.all_ok is not None:  # (A, B, K, K'): row ``target``, column the edge's source branch
        allowed = allowed & layer.all_ok.reshape(-1, edges.branches)[target][edges.dk]
    total = np.where(allowed, previous_ext.take(sources) + motion, np.inf)
    return int(sources[total == total.min()].min())
