"""The recursions' steps of :mod:`pipeline.planning.steps` evaluated at a few targets only.

When the targets whose value a step needs are few (the states left in the search by a
bound, such as :func:`~pipeline.planning.dp.solve`'s ``at_least``), each target's window
is gathered on its own — the previous values of its ``(2ra + 1) × (2rb + 1)`` sources per
source branch, off the grid at the neutral sentinel — and aggregated exactly as the
whole-grid step does: maxima select elements, so the best predecessor is the same in any
order, and the least motion runs :func:`~pipeline.planning.windows.doubling` (the
whole-grid step's arithmetic, entry by entry) on the gathered window, first along the
parameter, then along the tool rotation. Every target's value is therefore the
whole-grid step's bit for bit; states that are not targets get the neutral value (the
callers' contract lets them). Mixed targets take the whole-grid step's edge-by-edge
aggregation, reading the parameter-window values of the rows gathered here.

Which way is cheaper depends on the number of gathered window entries against the
states of a pose: :func:`few` decides, by a crossover measured on ``plan bench dp_2d``'s
problem.
"""

from __future__ import annotations

import numpy as np

from pipeline.planning.mixed_edges import mixed_extreme
from pipeline.planning.modes import Rule
from pipeline.planning.transitions import JointStepLayer
from pipeline.planning.window_edges import WindowEdges
from pipeline.planning.windows import clamped_radius, doubling
from pipeline.types import BoolArray, FloatArray, IntArray

# Window edges of the targets per state of a pose below which the targets' own windows are cheaper than
# the whole-grid step. Measured on dp_2d's problem (72 × 360 × 8 states, 55 edges per target, load 2.8),
# best predecessor / least motion per pose, whole grid against targets alone: 0.27 edges per state
# 3.1 / 5.8 ms against 3.1 / 3.4 ms, 0.80 edges per state 3.4 / 6.9 ms against 6.3 / 7.8 ms.
CROSSOVER_ENTRIES_PER_STATE = 0.4


def few(targets: int, edges: WindowEdges) -> bool:
    """Whether ``targets`` targets are evaluated faster alone than the whole grid of ``edges``' problem."""
    return targets * edges.count < CROSSOVER_ENTRIES_PER_STATE * edges.problem.n_states


def _gathered(
    previous_ext: FloatArray, targets: IntArray, rule: Rule, edges: WindowEdges
) -> tuple[FloatArray, IntArray, IntArray]:
    """The previous values ``(2rb' + 1, I, T, S)`` of the targets' windows (parameter offsets
    ``−rb' … rb'`` with ``rb'`` the clamped radius, tool offsets, targets, source branches), off
    the grid at the sentinel; the flat rows ``(I, T, S)`` they belong to (off the grid: the
    sentinel); and the targets' branches ``(T,)``."""
    rotations, parameters, branches = edges.problem.state_shape
    a, rest = np.divmod(targets, parameters * branches)
    b, k = np.divmod(rest, branches)
    radius = clamped_radius(rule.parameter_radius, parameters, True)
    source_k = edges.branch_offsets[None, :] if rule.branch_any else k[:, None]  # (T or 1, S)
    source_a = a[None, :] + edges.tool_offsets[:, None]  # (I, T)
    inside = (source_a >= 0) & (source_a < rotations)
    rows = (np.where(inside, source_a, 0) * parameters + b)[:, :, None] * branches + source_k  # (I, T, S)
    rows = np.where(inside[:, :, None], rows, edges.sentinel)
    shift = np.arange(-radius, radius + 1)[:, None]  # (D, 1)
    source_b = (b[None, :] + shift) % parameters - b[None, :]  # (D, T): the offset, wrapped onto the grid
    flat = rows[None] + (source_b * branches)[:, None, :, None]
    flat = np.where(inside[None, :, :, None], flat, edges.sentinel)
    values: FloatArray = previous_ext.take(flat)
    return values, rows, k


def _with_mixed(
    values: FloatArray,
    targets: IntArray,
    rows: IntArray,
    row_values: FloatArray,
    layer: JointStepLayer,
    edges: WindowEdges,
    previous_ext: FloatArray,
    neutral: float,
    bound: FloatArray,
) -> FloatArray:
    """The step's result ``(A, B, K)``: ``values`` at ``targets``, the neutral value elsewhere, and the
    mixed targets among them aggregated edge by edge (up to their ``bound`` (M,), the whole-grid step's)
    from the gathered rows' parameter-window values."""
    out = np.full(edges.sentinel, neutral)
    out[targets] = values
    keep = np.flatnonzero(bound != neutral)  # the mixed targets among the targets
    if keep.size:
        # Read only at the rows of these targets, all gathered (in calloc's zeroed pages: no write elsewhere).
        row_window = np.zeros(edges.sentinel + 1)
        row_window[rows] = row_values
        out[layer.mixed[keep]] = mixed_extreme(
            previous_ext,
            row_window[:-1],
            layer.mixed[keep],
            layer.packed[keep],
            layer.codes[keep],
            edges,
            minimise=neutral > 0,
            bound=bound[keep],
        )
    return out.reshape(edges.problem.state_shape)


def best_at(
    previous_ext: FloatArray,
    rule: Rule,
    layer: JointStepLayer,
    edges: WindowEdges,
    targets: IntArray,
    cap: FloatArray,
) -> FloatArray:
    """:func:`~pipeline.planning.steps.best_predecessor` at the flat ``targets`` (−inf elsewhere), ``cap`` its cap."""
    gathered, rows, _ = _gathered(previous_ext, targets, rule, edges)
    row_values = gathered.max(axis=0)  # (I, T, S)
    window = row_values.max(axis=0)  # (T, S)
    if not rule.branch_any:
        best = window[:, 0]
    elif layer.all_ok is None:
        best = window.max(axis=1)
    else:
        best = np.where(layer.all_ok.reshape(-1, edges.branches)[targets], window, -np.inf).max(axis=1)
    bound = cap.reshape(-1)[layer.mixed]
    return _with_mixed(best, targets, rows, row_values, layer, edges, previous_ext, -np.inf, bound)


def least_at(
    previous_ext: FloatArray,
    rule: Rule,
    layer: JointStepLayer,
    edges: WindowEdges,
    targets: IntArray,
    needed: BoolArray,
) -> FloatArray:
    """:func:`~pipeline.planning.steps.least_motion` at the flat ``targets`` (inf elsewhere), the
    states of ``needed`` (A, B, K)."""
    rotations, parameters, _ = edges.problem.state_shape
    gathered, rows, k = _gathered(previous_ext, targets, rule, edges)
    row_values = doubling(gathered, clamped_radius(rule.parameter_radius, parameters, True), edges.beta_step)[0]
    tool_radius = clamped_radius(rule.tool_radius, rotations, False)
    value = doubling(row_values, tool_radius, edges.tool_step)[0]  # (T, S)
    if rule.branch_any:
        candidates = value + edges.branch_change[k]
        if layer.all_ok is not None:
            candidates = np.where(layer.all_ok.reshape(-1, edges.branches)[targets], candidates, np.inf)
        least = candidates.min(axis=1)
    else:
        least = value[:, 0]
    bound = np.where(needed.reshape(-1)[layer.mixed], -np.inf, np.inf)
    return _with_mixed(least, targets, rows, row_values, layer, edges, previous_ext, np.inf, bound)
