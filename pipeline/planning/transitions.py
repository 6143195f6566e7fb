"""Exact joint-step structure of the transitions between consecutive poses.

For a target state ``t`` and a source branch ``k'``, the window of predecessors is
every valid source ``(a', b', k')`` inside the rule's tool and parameter windows. With
``W⁺_i`` and ``W⁻_i`` the largest and smallest ``q_i`` over that window,

    max over the window of max_i |q_i(t) − q_i(s)| = max_i max(W⁺_i − q_i(t), q_i(t) − W⁻_i),

because rounded subtraction is monotone in each argument and maxima select elements.
The windowed extrema (sliding windows along the parameter, then the tool rotation,
:mod:`pipeline.planning.screen_kernels`) sort every (target, source branch) pair into:
every edge passes the joint-step limit, or — for pairs across branches, where it is
common — none does (for some joint the whole window lies beyond the limit on one side),
or mixed. Targets with a mixed pair are resolved edge by edge over all their
:class:`~pipeline.planning.window_edges.WindowEdges`.

The verdict per target is the float32 screening's, with a proven margin. For float64
angles ``x, y`` with ``|x|, |y| ≤ Q`` (``Q`` = ``joint_bound_rad``), the float32
difference of their float32 roundings differs from the float64 difference by at most
``4·Q·2⁻²⁴·(1 + 2⁻²⁴) + 2·Q·2⁻⁵³ < 5·Q·2⁻²⁴ = m``; float32 rounding is monotone, so the
float32 window extremum is the rounding of the float64 one. Hence a float32 extremum
``≤ L − m`` proves every float64 edge ``≤ L``, and one ``< −L − m`` proves every edge
``< −L``. The thresholds are the largest float32 values not above ``L − m`` and
``−L − m``, so float32 comparisons with them are exact and no weaker than the bounds.
(The extrema are now taken in float64 and rounded, which gives the same verdicts; the
set of targets resolved edge by edge, and so every value the recursions compute, is
the one the float32 arrays gave.)

The edges of mixed targets are decided exactly in float64, one row of the window at a
time (one tool offset and source branch): the row's own parameter-window extrema prove
that all its edges pass or none does, or name the joints that can fail, and only those
are checked edge by edge. The result agrees exactly with checking every edge in float64.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from pipeline.planning.mixed_edges import mixed_extreme
from pipeline.planning.modes import Rule
from pipeline.planning.problem import PathProblem
from pipeline.planning.window_edges import WindowEdges
from pipeline.types import BoolArray, FloatArray, IntArray

if TYPE_CHECKING:
    from pipeline.planning.target_screen import ScreenedTargets

# Lanes of the float32 screening's layout: joints padded with zeros to a multiple of 8.
_LANES = 8


@dataclass(frozen=True, eq=False)
class JointStepLayer:
    """The joint-step structure of the transition into one pose.

    ``mixed`` (M,) lists the flat targets (ascending) resolved edge by edge. For every
    other valid target: with ``all_ok`` ``None`` (same-branch rules, or no joint-step
    limit) every edge of its window passes; with ``all_ok`` ``(A, B, K, K')`` (rules
    across branches: target branch, then source branch) the window of a pair passes
    wholly where True and not at all where False. Invalid targets are never resolved.
    A mixed target's window is made of rows, one per tool offset and source branch
    (``i·S + s``): ``codes`` ``(M, T·S)`` says of each whether no edge passes, every edge
    from a source taking part (``source_ok`` ``(A, B, K)``, the previous pose's) passes, or
    some do; ``packed`` ``(M, ⌈E/8⌉)`` holds one bit per window edge of the partial rows
    (:func:`numpy.packbits` order): set where the edge passes (on the grid, source taking
    part, joint step within the limit).
    """

    all_ok: BoolArray | None
    mixed: IntArray
    packed: NDArray[np.uint8]
    codes: NDArray[np.uint8]
    source_ok: BoolArray | None

    def extreme(
        self,
        previous_ext: FloatArray,
        row_window: FloatArray,
        edges: WindowEdges,
        *,
        minimise: bool,
        bound: FloatArray | None = None,
    ) -> FloatArray:
        """Per mixed target, the largest previous value over its passing edges (−inf: none), or with
        ``minimise`` the least previous motion + edge motion (inf: none), needed up to ``bound``; see
        :func:`~pipeline.planning.mixed_edges.mixed_extreme`."""
        return mixed_extreme(
            previous_ext, row_window, self.mixed, self.packed, self.codes, edges, minimise=minimise, bound=bound
        )

    def passing_of(self, edges: WindowEdges, row: int) -> BoolArray:
        """Which of the ``E`` window edges of the mixed target ``mixed[row]`` pass."""
        from pipeline.planning.screen_kernels import WHOLE_ROW

        passing = np.unpackbits(self.packed[row], count=edges.count).astype(bool)
        whole = self.codes[row].reshape(edges.tool_offsets.size, 1, edges.branch_offsets.size) == WHOLE_ROW
        if self.source_ok is not None and whole.any():
            sources, inside = edges.sources(self.mixed[row : row + 1])
            taking_part = inside[:, 0] & self.source_ok.reshape(-1)[np.where(inside[:, 0], sources[:, 0], 0)]
            passing |= (
                np.broadcast_to(whole, (whole.shape[0], edges.parameter_offsets.size, whole.shape[2])).reshape(-1)
                & taking_part
            )
        return passing

    def masked_sources_of(self, edges: WindowEdges, row: int) -> IntArray:
        """The sources (E,) of the mixed target ``mixed[row]``, failing edges at the sentinel ``n_states``."""
        sources, _ = edges.sources(self.mixed[row : row + 1])
        out: IntArray = np.where(self.passing_of(edges, row), sources[:, 0], edges.sentinel)
        return out


UNCHECKED = JointStepLayer(
    None, np.zeros(0, dtype=np.int64), np.zeros((0, 0), dtype=np.uint8), np.zeros((0, 0), dtype=np.uint8), None
)


def _float32_at_most(value: float) -> np.float32:
    """The largest float32 not above ``value``: comparing float32 arrays with it stays exact."""
    out = np.float32(value)
    return np.nextafter(out, np.float32(-np.inf)) if float(out) > value else out


def screening_margin(problem: PathProblem) -> float:
    """The float32 screening margin m = 5·Q·2⁻²⁴ (rad), plus the float32 subnormal spacing."""
    return 5.0 * problem.joint_bound_rad * 2.0**-24 + 2.0**-149


def classify(
    problem: PathProblem,
    pose: int,
    ok: BoolArray,
    rule: Rule,
    edges: WindowEdges,
    q: FloatArray | None = None,
    targets_ok: BoolArray | None = None,
) -> list[JointStepLayer]:
    """Joint-step structure of the transitions into poses ``pose … pose + m − 1``.

    ``ok`` ``(m + 1, A, B, K)`` marks the states of poses ``pose − 1 … pose + m − 1`` that
    take part, as sources of the next pose and as targets of the previous one
    (invalid states never may; narrower masks, such as the reachable states, may be
    used). ``edges`` belongs to ``rule``. ``q`` ``(m + 1, A, B, K, n)``: the joint angles
    (rad) of those poses when the caller has them (default: ``problem.q_block``).
    ``targets_ok`` ``(m, A, B, K)``: fewer targets to resolve (default: ``ok[1:]``), the
    sources and so every resolved target's verdict, codes and bits unchanged. When they are
    few (:func:`resolves_alone`), each target's window is screened alone
    (:mod:`pipeline.planning.target_screen`), ``q`` is read only there and, when not given,
    only the angles of those windows are solved.
    """
    count = ok.shape[0] - 1
    if not rule.checks_joints:
        return [UNCHECKED] * count
    from pipeline.planning import screen_kernels  # loads numba on first use

    margin = screening_margin(problem)
    sure_pass = _float32_at_most(rule.joint_limit_rad - margin)
    sure_fail = _float32_at_most(-rule.joint_limit_rad - margin)
    rotations, parameters, branches = problem.state_shape
    joints, states = problem.n_joints, problem.n_states
    lanes_pass = bool(joints % _LANES == 0 or sure_pass >= 0)
    ok = np.ascontiguousarray(ok, dtype=np.bool_)
    if targets_ok is not None and resolves_alone(problem, targets_ok, edges, angles_given=q is not None):
        from pipeline.planning import target_screen  # loads numba on first use

        screened = target_screen.screen(problem, pose, ok, targets_ok, edges, q, (sure_pass, sure_fail, lanes_pass))
        return _layers(ok, rule, screened)
    q = np.ascontiguousarray(problem.q_block(pose - 1, pose + count) if q is None else q, dtype=np.float64)
    lanes = branches * joints
    screen_kernels.use_threads(count * states)
    row_high = np.empty((count, rotations, parameters, branches, joints))
    row_low = np.empty_like(row_high)
    screen_kernels.parameter_extrema(
        q[:-1].reshape(-1, parameters, lanes),
        ok[:-1].reshape(-1, parameters, branches),
        joints,
        rule.parameter_radius,
        row_high.reshape(-1, parameters, lanes),
        row_low.reshape(-1, parameters, lanes),
    )
    mixed = np.zeros((count, rotations, parameters, branches), dtype=np.bool_)
    all_ok = np.zeros(mixed.shape + (branches if rule.branch_any else 0,), dtype=np.bool_)
    screen_kernels.classify_targets(
        q[1:],
        ok[1:] if targets_ok is None else np.ascontiguousarray(targets_ok, dtype=np.bool_),
        row_high,
        row_low,
        min(rule.tool_radius, rotations - 1),
        rule.branch_any,
        sure_pass,
        sure_fail,
        lanes_pass,
        mixed,
        all_ok,
    )
    layer_of, targets = np.divmod(np.flatnonzero(mixed), states)
    packed = np.zeros((targets.size, -(-edges.count // 8)), dtype=np.uint8)
    codes = np.empty((targets.size, edges.tool_offsets.size * edges.branch_offsets.size), dtype=np.uint8)
    screen_kernels.use_threads(targets.size * edges.count)
    screen_kernels.mixed_bits(
        q,
        ok,
        row_high,
        row_low,
        layer_of,
        targets,
        edges.tool_offsets,
        edges.parameter_offsets,
        edges.branch_offsets,
        rule.branch_any,
        float(rule.joint_limit_rad),
        packed,
        codes,
    )
    bounds = np.searchsorted(layer_of, np.arange(count + 1))
    layers = []
    for i, (lo, hi) in enumerate(itertools.pairwise(bounds)):
        pairs = all_ok[i] if rule.branch_any else None
        layers.append(JointStepLayer(pairs, targets[lo:hi], packed[lo:hi], codes[lo:hi], ok[i]))
    return layers


def resolves_alone(problem: PathProblem, targets_ok: BoolArray, edges: WindowEdges, *, angles_given: bool) -> bool:
    """Whether :func:`classify` screens the targets ``targets_ok`` ``(m, A, B, K)`` of a chunk each alone
    with the chunk's angles given (``angles_given``) or not. Without them it then solves only the
    windows' angles: a caller that would solve a chunk's angles for ``classify`` need not where this
    is True with ``angles_given=False``."""
    from pipeline.planning.target_screen import few

    return few(int(np.count_nonzero(targets_ok)), targets_ok.shape[0], edges, angles_given=angles_given)


def _layers(ok: BoolArray, rule: Rule, screened: ScreenedTargets) -> list[JointStepLayer]:
    """The layers of a chunk from the screening of its targets alone, as :func:`classify` forms them."""
    count = ok.shape[0] - 1
    chosen = np.flatnonzero(screened.mixed)
    layer_of, mixed = screened.layer_of[chosen], screened.targets[chosen]
    packed, codes = screened.packed[chosen], screened.codes[chosen]
    all_ok = None
    if rule.branch_any:
        branches = screened.all_ok.shape[1]
        all_ok = np.zeros(ok[1:].shape + (branches,), dtype=np.bool_)
        all_ok.reshape(count, -1, branches)[screened.layer_of, screened.targets] = screened.all_ok
    bounds = np.searchsorted(layer_of, np.arange(count + 1))
    return [
        JointStepLayer(None if all_ok is None else all_ok[i], mixed[lo:hi], packed[lo:hi], codes[lo:hi], ok[i])
        for i, (lo, hi) in enumerate(itertools.pairwise(bounds))
    ]
