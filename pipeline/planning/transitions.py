"""Exact joint-step structure of the transitions between consecutive poses.

For a target state ``t`` and a source branch ``k'``, the window of predecessors is
every valid source ``(a', b', k')`` inside the rule's tool and parameter windows. With
``W⁺_i`` and ``W⁻_i`` the largest and smallest ``q_i`` over that window,

    max over the window of max_i |q_i(t) − q_i(s)| = max_i max(W⁺_i − q_i(t), q_i(t) − W⁻_i),

because rounded subtraction is monotone in each argument and maxima select elements.
The windowed extrema cost ``O(log window)`` array operations
(:mod:`pipeline.planning.windows`), vectorised over a chunk of poses, and sort every
(target, source branch) pair into: every edge passes the joint-step limit, or — for
pairs across branches, where it is common — none does (for some joint the whole window
lies beyond the limit on one side), or mixed. Targets with a mixed pair are resolved
edge by edge over all their :class:`~pipeline.planning.window_edges.WindowEdges`.

The screening runs in float32 (half the memory traffic), joints last and padded to 8
lanes so that a state's comparisons read as one 64-bit word, with a proven margin. For
float64 angles ``x, y`` with ``|x|, |y| ≤ Q`` (``Q`` = ``joint_bound_rad``), the float32
difference of their float32 roundings differs from the float64 difference by at most
``4·Q·2⁻²⁴·(1 + 2⁻²⁴) + 2·Q·2⁻⁵³ < 5·Q·2⁻²⁴ = m``; float32 rounding is monotone, so the
float32 window extremum is the rounding of the float64 one. Hence a float32 extremum
``≤ L − m`` proves every float64 edge ``≤ L``, and one ``< −L − m`` proves every edge
``< −L``. The thresholds are the largest float32 values not above ``L − m`` and
``−L − m``, so float32 comparisons with them are exact and no weaker than the bounds.
Edges of mixed targets are checked one by one in float64
(:mod:`pipeline.planning.mixed_edges`), so the result agrees exactly with checking
every edge in float64.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pipeline.planning.mixed_edges import mixed_extreme, mixed_passing
from pipeline.planning.modes import Rule
from pipeline.planning.problem import PathProblem
from pipeline.planning.window_edges import WindowEdges
from pipeline.planning.windows import window_extrema
from pipeline.types import BoolArray, FloatArray, IntArray

# The most edges per layer kept as source indices (larger layers keep one bit per edge).
_KEPT_EDGES = 1 << 14
_ALL_TRUE = np.frombuffer(np.ones(8, dtype=np.bool_).tobytes(), dtype=np.uint64)[0]


@dataclass(frozen=True, eq=False)
class JointStepLayer:
    """The joint-step structure of the transition into one pose.

    ``mixed`` (M,) lists the flat targets (ascending) resolved edge by edge. For every
    other valid target: with ``all_ok`` ``None`` (same-branch rules, or no joint-step
    limit) every edge of its window passes; with ``all_ok`` ``(A, B, K, K')`` (rules
    across branches: target branch, then source branch) the window of a pair passes
    wholly where True and not at all where False. Invalid targets are never resolved.
    Their window edges ``(E, M)`` are kept either as flat ``sources`` with every edge
    that fails (off the grid or over the joint-step limit) replaced by the sentinel
    index ``n_states``, or — for large layers — as ``packed`` bits of which edges pass.
    """

    all_ok: BoolArray | None
    mixed: IntArray
    sources: NDArray[np.integer[Any]] | None
    packed: NDArray[np.uint8] | None

    def extreme(self, previous_ext: FloatArray, edges: WindowEdges, *, minimise: bool) -> FloatArray:
        """Per mixed target, the largest previous value over its passing edges (−inf: none), or with
        ``minimise`` the least previous motion + edge motion (inf: none); see
        :func:`~pipeline.planning.mixed_edges.mixed_extreme`."""
        if self.sources is None and self.packed is None:
            raise ValueError("a joint-step layer keeps either its sources or its packed edges")
        return mixed_extreme(previous_ext, self.mixed, self.sources, self.packed, edges, minimise=minimise)

    def masked_sources_of(self, edges: WindowEdges, row: int) -> IntArray:
        """The sources (E,) of the mixed target ``mixed[row]``, failing edges at the sentinel ``n_states``."""
        if self.sources is not None:
            return self.sources[:, row].astype(np.int64)
        if self.packed is None:
            raise ValueError("a joint-step layer keeps either its sources or its packed edges")
        sources, _ = edges.sources(self.mixed[row : row + 1])
        passing = np.unpackbits(self.packed[:, row : row + 1], axis=0, count=edges.count).astype(bool)
        out: IntArray = np.where(passing, sources, edges.sentinel)[:, 0]
        return out


UNCHECKED = JointStepLayer(None, np.zeros(0, dtype=np.int64), np.zeros((0, 0), dtype=np.int64), None)


def _float32_at_most(value: float) -> np.float32:
    """The largest float32 not above ``value``: comparing float32 arrays with it stays exact."""
    out = np.float32(value)
    return np.nextafter(out, np.float32(-np.inf)) if float(out) > value else out


def screening_margin(problem: PathProblem) -> float:
    """The float32 screening margin m = 5·Q·2⁻²⁴ (rad), plus the float32 subnormal spacing."""
    return 5.0 * problem.joint_bound_rad * 2.0**-24 + 2.0**-149


def _all_lanes(mask: BoolArray) -> BoolArray:
    """True where every lane of the last axis (a multiple of 8 booleans) is True."""
    words = mask.view(np.uint64)
    if words.shape[-1] == 1:
        single: BoolArray = words[..., 0] == _ALL_TRUE
        return single
    out: BoolArray = (words == _ALL_TRUE).all(axis=-1)
    return out


def _any_lane(mask: BoolArray) -> BoolArray:
    """True where some lane of the last axis (a multiple of 8 booleans) is True."""
    out: BoolArray = (mask.view(np.uint64) != 0).any(axis=-1)
    return out


def classify(problem: PathProblem, pose: int, ok: BoolArray, rule: Rule, edges: WindowEdges) -> list[JointStepLayer]:
    """Joint-step structure of the transitions into poses ``pose … pose + m − 1``.

    ``ok`` ``(m + 1, A, B, K)`` marks the states of poses ``pose − 1 … pose + m − 1`` that
    take part, as sources of the next pose and as targets of the previous one
    (invalid states never may; narrower masks, such as the reachable states, may be
    used). ``edges`` belongs to ``rule``.
    """
    count = ok.shape[0] - 1
    if not rule.checks_joints:
        return [UNCHECKED] * count
    margin = screening_margin(problem)
    sure_pass = _float32_at_most(rule.joint_limit_rad - margin)
    sure_fail = _float32_at_most(-rule.joint_limit_rad - margin)
    # Joint angles in float32, padded with zero lanes (which pass every test) to a
    # multiple of 8 so that 8 comparisons read as one 64-bit word; NaN marks absent states.
    lanes = 8 * -(-problem.n_joints // 8)
    exact = problem.q_block(pose - 1, pose + count)
    block = np.zeros(ok.shape + (lanes,), dtype=np.float32)
    with np.errstate(over="ignore", invalid="ignore"):  # whatever absent states hold is masked next
        block[..., : problem.n_joints] = exact
    block[~ok] = np.nan
    source, target = block[:-1], block[1:]
    w_high, w_low = window_extrema(source, rule.parameter_radius, 2, True)
    w_high = window_extrema(w_high, rule.tool_radius, 1, False)[0]
    w_low = window_extrema(w_low, rule.tool_radius, 1, False)[1]
    target_ok = ok[1:]
    up, down = np.empty_like(target), np.empty_like(target)
    all_ok: BoolArray | None = None  # every valid target not listed as mixed passes its whole window
    if rule.branch_any:
        branches = ok.shape[3]
        all_ok = np.zeros(target_ok.shape + (branches,), dtype=bool)
        mixed = np.zeros(target_ok.shape, dtype=bool)
        for k in range(branches):
            np.subtract(w_high[:, :, :, k : k + 1], target, out=up)  # per joint: max over the window of q_i(s) − q_i(t)
            np.subtract(
                target, w_low[:, :, :, k : k + 1], out=down
            )  # per joint: max over the window of q_i(t) − q_i(s)
            every = _all_lanes(np.maximum(up, down) <= sure_pass)  # NaN (no source) fails
            nothing = _any_lane(np.minimum(up, down) < sure_fail)  # other branches are often wholly out of reach
            all_ok[..., k] = every & target_ok
            mixed |= target_ok & ~every & ~nothing
    else:
        np.subtract(w_high, target, out=up)
        np.subtract(target, w_low, out=down)
        mixed = target_ok & ~_all_lanes(np.maximum(up, down) <= sure_pass)
    layer_of, targets = np.divmod(np.flatnonzero(mixed), problem.n_states)
    passing, sources = mixed_passing(exact, ok, layer_of, targets, edges)
    bounds = np.searchsorted(layer_of, np.arange(count + 1))
    small = np.diff(bounds) * edges.count <= _KEPT_EDGES
    kept = np.where(passing, sources, edges.sentinel).astype(edges.index_type) if small.any() else sources
    layers = []
    for i, (lo, hi) in enumerate(itertools.pairwise(bounds)):
        pairs = None if all_ok is None else all_ok[i]
        if small[i]:
            layers.append(JointStepLayer(pairs, targets[lo:hi], kept[:, lo:hi], None))
        else:
            layers.append(JointStepLayer(pairs, targets[lo:hi], None, np.packbits(passing[:, lo:hi], axis=0)))
    return layers
