"""Exact joint-step structure of the transitions between consecutive poses.

For a target state ``t`` and a source branch ``k'``, the window of predecessors is
every valid source ``(a', b', k')`` inside the rule's tool and parameter windows. With
``W⁺_i`` and ``W⁻_i`` the largest and smallest ``q_i`` over that window,

    max over the window of max_i |q_i(t) − q_i(s)| = max_i max(W⁺_i − q_i(t), q_i(t) − W⁻_i),

because float64 subtraction is monotone in each argument and maxima select elements,
so this equals what checking every edge computes. The windowed extrema cost
``O(log window)`` array operations (:mod:`pipeline.planning.windows`) and sort every
(target, branch) pair into

* ``all_ok``: every edge of the window passes the joint-step limit;
* none passes: some joint has all of its window beyond the limit on one side;
* mixed: the remaining pairs, whose edges are checked one by one here.

A whole transition needs no check at all when the extrema over the two poses are
already within the limit. The planner then aggregates windows freely where
``all_ok`` and over the listed edges where mixed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.planning.modes import Rule
from pipeline.planning.problem import BoolArray, FloatArray, IntArray
from pipeline.planning.windows import window_max, window_min

# Candidate edges gathered at once when listing the edges of mixed windows.
_EDGES_PER_BATCH = 1 << 18


@dataclass(frozen=True, eq=False)
class JointStepLayer:
    """The joint-step structure of the transition into one pose.

    ``all_ok`` is ``None`` when every edge the rule's windows allow passes the joint
    step; otherwise ``(A, B, K)`` (same-branch rules) or ``(A, B, K, K')`` (indexed by
    target branch, then source branch), True where every edge of that window passes.
    ``edge_targets`` and ``edge_sources`` (flat state indices, sorted by target then
    source) list the passing edges of the mixed windows; ``edge_starts`` is where each
    distinct target's run begins.
    """

    all_ok: BoolArray | None
    edge_targets: IntArray
    edge_sources: IntArray
    edge_starts: IntArray

    @property
    def has_edges(self) -> bool:
        """True when some mixed window has passing edges."""
        return bool(self.edge_targets.size)


_EMPTY = np.zeros(0, dtype=np.int64)
UNCHECKED = JointStepLayer(None, _EMPTY, _EMPTY, _EMPTY)


def parameter_offsets(parameters: int, radius: int) -> IntArray:
    """Distinct index offsets (mod B) of a periodic window of ``radius`` steps."""
    if 2 * radius + 1 >= parameters:
        return np.arange(parameters, dtype=np.int64)
    return np.arange(-radius, radius + 1, dtype=np.int64)


def classify(
    q_source: FloatArray,
    source_ok: BoolArray,
    q_target: FloatArray,
    target_ok: BoolArray,
    rule: Rule,
) -> list[JointStepLayer]:
    """Joint-step structure of ``m`` transitions, sources ``(m, A, B, K, n)`` → targets.

    ``source_ok`` and ``target_ok`` ``(m, A, B, K)`` mark the states that take part
    (invalid ones never do; other masks, such as the reachable states, may be used).
    """
    count = q_source.shape[0]
    if not rule.checks_joints:
        return [UNCHECKED] * count
    limit = rule.joint_limit_rad
    high = np.where(source_ok[..., None], q_source, -np.inf)
    low = np.where(source_ok[..., None], q_source, np.inf)
    target_high = np.where(target_ok[..., None], q_target, -np.inf)
    target_low = np.where(target_ok[..., None], q_target, np.inf)
    axes = (1, 2, 3)
    loose = (
        (high.max(axis=axes) - target_low.min(axis=axes) <= limit)
        & (target_high.max(axis=axes) - low.min(axis=axes) <= limit)
    ).all(axis=-1)
    layers = [UNCHECKED] * count
    tight = np.flatnonzero(~loose)
    if tight.size == 0:
        return layers
    high, low = high[tight], low[tight]
    q_target, target_ok = q_target[tight], target_ok[tight]
    # Windowed extrema over the source windows, per source branch: (m, A, B, K', n).
    w_high = window_max(window_max(high, rule.parameter_radius, 2, True), rule.tool_radius, 1, False)
    w_low = window_min(window_min(low, rule.parameter_radius, 2, True), rule.tool_radius, 1, False)
    del high, low
    branches = q_target.shape[3]
    sources = range(branches) if rule.branch_any else (None,)
    all_ok = np.zeros(target_ok.shape + ((branches,) if rule.branch_any else ()), dtype=bool)
    mixed = np.zeros_like(all_ok)
    for source in sources:
        pick = (slice(None),) * 3 + ((slice(source, source + 1),) if source is not None else (slice(None),))
        up = w_high[pick] - q_target  # max over the window of q_i(s) − q_i(t)
        down = q_target - w_low[pick]  # max over the window of q_i(t) − q_i(s)
        every = (up <= limit).all(axis=-1) & (down <= limit).all(axis=-1) & target_ok
        nothing = ((up < -limit) | (down < -limit)).any(axis=-1)
        at = (Ellipsis, source) if source is not None else (Ellipsis,)
        all_ok[at] = every
        mixed[at] = target_ok & ~every & ~nothing
    per_layer = _mixed_edges(q_source[tight], source_ok[tight], q_target, mixed, rule)
    for position, index in enumerate(tight):
        targets, sources_ = per_layer[position]
        starts = np.flatnonzero(np.r_[True, targets[1:] != targets[:-1]]) if targets.size else _EMPTY
        layers[index] = JointStepLayer(all_ok[position], targets, sources_, starts.astype(np.int64))
    return layers


def _mixed_edges(
    q_source: FloatArray,
    source_ok: BoolArray,
    q_target: FloatArray,
    mixed: BoolArray,
    rule: Rule,
) -> list[tuple[IntArray, IntArray]]:
    """Passing edges ``(targets, sources)`` of every mixed window, per layer, sorted."""
    count, rotations, parameters, branches, joints = q_source.shape
    states = rotations * parameters * branches
    entries = np.nonzero(mixed)
    layer, a, b, k = (e.astype(np.int64) for e in entries[:4])
    source_branch = entries[4].astype(np.int64) if rule.branch_any else k
    da = np.arange(-rule.tool_radius, rule.tool_radius + 1, dtype=np.int64)
    db = parameter_offsets(parameters, rule.parameter_radius)
    da_grid, db_grid = (g.ravel() for g in np.meshgrid(da, db, indexing="ij"))
    q_source_flat = q_source.reshape(count, states, joints)
    q_target_flat = q_target.reshape(count, states, joints)
    ok_flat = source_ok.reshape(count, states)
    target = (a * parameters + b) * branches + k
    found_layer, found_target, found_source = [], [], []
    batch = max(1, _EDGES_PER_BATCH // da_grid.size)
    for start in range(0, layer.size, batch):
        part = slice(start, start + batch)
        src_a = a[part, None] + da_grid[None, :]
        inside = (src_a >= 0) & (src_a < rotations)
        src_b = (b[part, None] + db_grid[None, :]) % parameters
        src = (np.clip(src_a, 0, rotations - 1) * parameters + src_b) * branches + source_branch[part, None]
        lay = layer[part, None]
        step = np.abs(q_target_flat[layer[part], target[part]][:, None, :] - q_source_flat[lay, src]).max(axis=-1)
        passing = inside & ok_flat[lay, src] & (step <= rule.joint_limit_rad)
        rows, cols = np.nonzero(passing)
        found_layer.append(layer[part][rows])
        found_target.append(target[part][rows])
        found_source.append(src[rows, cols])
    all_layer = np.concatenate(found_layer) if found_layer else _EMPTY
    all_target = np.concatenate(found_target) if found_target else _EMPTY
    all_source = np.concatenate(found_source) if found_source else _EMPTY
    order = np.argsort((all_layer * states + all_target) * states + all_source, kind="stable")
    all_layer, all_target, all_source = all_layer[order], all_target[order], all_source[order]
    bounds = np.searchsorted(all_layer, np.arange(count + 1))
    return [(all_target[bounds[i] : bounds[i + 1]], all_source[bounds[i] : bounds[i + 1]]) for i in range(count)]
