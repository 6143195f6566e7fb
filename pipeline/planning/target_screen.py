"""The joint-step screening of :func:`pipeline.planning.transitions.classify` for a few targets.

The whole-grid screening takes the parameter-window extrema of every source row of a
chunk of poses, then their tool-window extrema at every target column. When the
targets are few, this module instead gathers each target's window alone — the sources
``(a + Δa, b + Δb, k')`` of its :class:`~pipeline.planning.window_edges.WindowEdges`
that take part, their joint angles solved once each (:meth:`PathProblem.q_states`, or
read from the chunk's angles when the caller has them) — and screens it with the same
arithmetic (:mod:`pipeline.planning.target_kernels`). Every resolved target's verdict,
row codes and bits are the whole-grid screening's; the joint angles of states outside
the targets' windows are never solved.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pipeline.planning import screen_kernels, target_kernels
from pipeline.planning.problem import PathProblem
from pipeline.planning.window_edges import WindowEdges
from pipeline.types import BoolArray, FloatArray, IntArray

# Window edges of the targets per state of a chunk below which the targets' own windows are screened when the
# chunk's joint angles are given. Measured on dp_2d's problem (72 × 360 × 8 states, 55 edges per target, random
# targets, load 5.5, best of 7), one pose, whole grid against targets alone: 0.53 edges per state 80 against
# 46 ms, 1.06: 88 against 89 ms, 2.65: 96 against 137 ms.
CROSSOVER_ENTRIES_PER_STATE = 0.7
# Without the chunk's angles, solving them (one inverse kinematics per (pose, a, b), every branch at once) costs
# most in the pipeline's problems: the targets' windows are screened alone while they hold fewer (pose, a, b)
# than the chunk, so no more angles are solved than for the whole chunk (the synthetic angles of dp_2d, cheap to
# compute, would allow more: 1.06 edges per state 128 against 96 ms, 2.65: 124 against 160 ms).
CROSSOVER_ENTRIES_PER_STATE_SOLVED = 1.0


def few(targets: int, poses: int, edges: WindowEdges, *, angles_given: bool) -> bool:
    """Whether ``targets`` targets over ``poses`` poses are screened faster alone than the whole grid,
    with the chunk's joint angles given, or to be solved (then compared by (pose, a, b) solved)."""
    if angles_given:
        return targets * edges.count < CROSSOVER_ENTRIES_PER_STATE * poses * edges.problem.n_states
    rotations, parameters, _ = edges.problem.state_shape
    solved = targets * (edges.count // edges.branch_offsets.size)  # at most, each (pose, a, b) of the windows
    return solved < CROSSOVER_ENTRIES_PER_STATE_SOLVED * poses * rotations * parameters


@dataclass(frozen=True)
class ScreenedTargets:
    """The screening of the flat ``targets`` (T,) of layers ``layer_of`` (T,), ascending by (layer, target):
    ``mixed`` (T,), ``all_ok`` ``(T, K')`` (rules across branches; ``(T, 0)`` otherwise), and for mixed
    targets their row ``codes`` ``(T, I·S)`` and passing bits ``packed`` ``(T, ⌈E/8⌉)``."""

    layer_of: IntArray
    targets: IntArray
    mixed: BoolArray
    all_ok: BoolArray
    codes: NDArray[np.uint8]
    packed: NDArray[np.uint8]


def screen(
    problem: PathProblem,
    pose: int,
    ok: BoolArray,
    targets_ok: BoolArray,
    edges: WindowEdges,
    q: FloatArray | None,
    thresholds: tuple[np.float32, np.float32, bool],
) -> ScreenedTargets:
    """The screening of the transitions into poses ``pose … pose + m − 1`` at the targets ``targets_ok``
    ``(m, A, B, K)``, the sources ``ok`` ``(m + 1, A, B, K)`` taking part (as in
    :func:`~pipeline.planning.transitions.classify`, with its angles ``q`` when given, and its
    float32 thresholds ``(sure_pass, sure_fail, lanes_pass)``)."""
    rule = edges.rule
    rotations, parameters, branches = problem.state_shape
    states = problem.n_states
    layer_of, targets = np.divmod(np.flatnonzero(targets_ok), states)
    a, rest = np.divmod(targets, parameters * branches)
    b, k = np.divmod(rest, branches)
    # The window of every target (T, I, D, S): the source's state, and whether it lies on the grid and takes part.
    source_a = a[:, None, None, None] + edges.tool_offsets[None, :, None, None]
    source_b = (b[:, None, None, None] + edges.parameter_offsets[None, None, :, None]) % parameters
    source_k = edges.branch_offsets[None, None, None, :] if rule.branch_any else k[:, None, None, None]
    inside = (source_a >= 0) & (source_a < rotations)
    state = (np.where(inside, source_a, 0) * parameters + source_b) * branches + source_k
    layer = np.broadcast_to(layer_of[:, None, None, None], state.shape)
    taking_part = inside & ok[:-1].reshape(-1, states)[layer, state]
    key = layer[taking_part] * states + state[taking_part]
    unique, inverse = np.unique(key, return_inverse=True)
    index = np.full(state.shape, -1, dtype=np.int64)
    index[taking_part] = inverse
    source_layer, source_state = np.divmod(unique, states)
    source_q = _angles(problem, pose - 1, q, source_layer, source_state)
    target_q = _angles(problem, pose, None if q is None else q[1:], layer_of, targets)
    mixed = np.zeros(targets.size, dtype=np.bool_)
    all_ok = np.zeros((targets.size, branches if rule.branch_any else 0), dtype=np.bool_)
    codes = np.zeros((targets.size, edges.tool_offsets.size * edges.branch_offsets.size), dtype=np.uint8)
    packed = np.zeros((targets.size, -(-edges.count // 8)), dtype=np.uint8)
    sure_pass, sure_fail, lanes_pass = thresholds
    screen_kernels.use_threads(targets.size * edges.count)
    target_kernels.screen(
        source_q,
        index,
        target_q,
        rule.branch_any,
        sure_pass,
        sure_fail,
        lanes_pass,
        float(rule.joint_limit_rad),
        mixed,
        all_ok,
        codes,
        packed,
    )
    return ScreenedTargets(layer_of, targets, mixed, all_ok, codes, packed)


def _angles(problem: PathProblem, first: int, q: FloatArray | None, layer: IntArray, state: IntArray) -> FloatArray:
    """Joint angles ``(N, n)`` (rad, contiguous float64) of the flat ``state`` (N,) of poses ``first + layer``,
    read from the chunk's angles ``q`` (layer 0 at pose ``first``) when given, solved otherwise."""
    a, b, k = np.unravel_index(state, problem.state_shape)
    out = problem.q_states(first + layer, a, b, k) if q is None else q[layer, a, b, k]
    return np.ascontiguousarray(out, dtype=np.float64).reshape(state.size, problem.n_joints)
