"""Globally optimal paths on the grid by dynamic programming over the poses.

The objective is lexicographic:

1. the bottleneck — the worst value along the path (maximised for a maximised index,
   minimised for a minimised one), exactly optimal on the grid;
2. among bottleneck-optimal paths, the least total motion (:mod:`pipeline.planning.problem`);
3. ties resolved deterministically by index: the last state of least motion with the
   smallest flat index ``(a·B + b)·K + k``, then, backwards, each predecessor the
   smallest flat index among the allowed ones of least ``motion + transition motion``.

Pass 1 computes ``f_p(s) = min(score_p(s), max_{s' → s allowed} f_{p−1}(s'))`` (score =
value, negated for a minimised index, −inf where not valid); the bottleneck is
``V* = max f_{P−1}``. The bottleneck-optimal paths are exactly the allowed paths through
states with score ≥ V*, so pass 2 is a least-motion recursion restricted to them,
followed by backtracking. Both passes aggregate each transition with
:mod:`pipeline.planning.steps` over the joint-step structure of
:mod:`pipeline.planning.transitions`, computed once per transition in chunks of poses
and kept for pass 2. Problems with one redundancy parameter (A = 1) take the compiled
passes of :mod:`pipeline.planning.line_dp` instead, with the same plans.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from pipeline.exceptions import InputError
from pipeline.planning import line_dp, sparse_line_dp
from pipeline.planning.infeasible import explain
from pipeline.planning.modes import Mode, Rule, RuleRuns, distinct_rules, transition_rules
from pipeline.planning.problem import PathProblem
from pipeline.planning.progress import Progress, Stages, stage
from pipeline.planning.relaxed_bounds import RelaxedBounds
from pipeline.planning.result import GridPlan, Timings
from pipeline.planning.steps import (
    best_predecessor,
    least_motion,
    least_motion_predecessor,
)
from pipeline.planning.transitions import JointStepLayer, classify, resolves_alone
from pipeline.planning.window_edges import WindowEdges
from pipeline.types import BoolArray, FloatArray, IntArray

# Float32 joint-angle elements (poses × states × padded joints) classified per chunk
# (at most 512 KB: measured faster by half than larger blocks), and state values
# scored per chunk: small enough to stay in cache, large enough to amortise the
# per-call overhead.
_CLASSIFY_ELEMENTS = 1 << 17
_SCORE_ELEMENTS = 1 << 15


@dataclass
class _Transitions:
    """Rules, window edges and lazily computed joint-step structure of every transition."""

    problem: PathProblem
    valid: BoolArray
    rules: tuple[Rule, ...]  # rules[p - 1] governs the transition into pose p
    # The states taking part as sources in the classification: ``valid`` (the targets), or more
    # when states are left out of the search only (a threshold's targets, ``solve``).
    sources: BoolArray

    def __post_init__(self) -> None:
        self.edges = {rule: WindowEdges(self.problem, rule) for rule in distinct_rules(self.rules)}
        self.runs = RuleRuns(self.rules)
        self.layers: list[JointStepLayer | None] = [None] * self.problem.n_poses
        # The joint angles of the last pose classified, the first source pose of the next chunk:
        # solved once instead of once per chunk it belongs to.
        self.last: tuple[int, FloatArray] | None = None

    def layer(self, pose: int) -> JointStepLayer:
        """The structure of the transition into ``pose``, classifying a chunk when needed."""
        cached = self.layers[pose]
        if cached is not None:
            return cached
        problem = self.problem
        rule = self.rules[pose - 1]
        lanes = 8 * -(-problem.n_joints // 8)  # as transitions.classify pads them
        limit = min(problem.n_poses, pose + max(1, _CLASSIFY_ELEMENTS // (problem.n_states * lanes) - 1))
        end = max(pose + 1, min(self.runs.end(pose - 1) + 1, limit))
        q = None
        # A chunk whose targets are screened each alone solves only their windows' angles.
        alone = resolves_alone(problem, self.valid[pose:end], self.edges[rule], angles_given=False)
        if rule.checks_joints and not alone:
            if self.last is not None and self.last[0] == pose - 1:
                q = np.concatenate([self.last[1], problem.q_block(pose, end)])
            else:
                q = problem.q_block(pose - 1, end)
            self.last = (end - 1, q[-1:].copy())
        chunk = classify(problem, pose, self.sources[pose - 1 : end], rule, self.edges[rule], q, self.valid[pose:end])
        self.layers[pose:end] = chunk
        return chunk[0]


class _Scores:
    """Per-pose scores (the value, negated for a minimised index; −inf where not valid), by chunks.

    With a ``threshold``, the scores are replaced by 0 where they reach it and +inf
    elsewhere: the penalty pass 2 adds to exclude the states below the bottleneck.
    """

    def __init__(self, problem: PathProblem, valid: BoolArray, threshold: float | None = None) -> None:
        self.problem, self.valid, self.threshold = problem, valid, threshold
        self.chunk = max(1, _SCORE_ELEMENTS // problem.n_states)
        self.start, self.block = -1, np.zeros(0)

    def __call__(self, pose: int) -> FloatArray:
        if not self.start <= pose < self.start + self.block.shape[0]:
            self.start = pose
            stop = pose + self.chunk
            values, valid = self.problem.values[pose:stop], self.valid[pose:stop]
            if self.threshold is None:
                self.block = np.where(valid, values if self.problem.maximise else -values, -np.inf)
            else:
                reach = values >= self.threshold if self.problem.maximise else values <= -self.threshold
                self.block = np.where(valid & reach, 0.0, np.inf)
        out: FloatArray = self.block[pose - self.start]
        return out


def plan_valid(problem: PathProblem, mode: Mode, restrict: BoolArray | None = None) -> BoolArray:
    """States a plan may use: valid, allowed by the mode and by ``restrict`` (P, A, B, K)."""
    valid = problem.valid
    mask = mode.state_mask(problem)
    if mask is not None:
        valid = valid & mask
    if restrict is not None:
        restrict = np.asarray(restrict, dtype=bool)
        if restrict.shape != valid.shape:
            raise InputError(f"restrict must have shape {valid.shape}, got {restrict.shape}", field="restrict")
        valid = valid & restrict
    return valid


def reaching(problem: PathProblem, value: float) -> BoolArray:
    """States ``(P, A, B, K)`` whose value reaches ``value`` (≥ it for a maximised index, ≤ for a minimised one)."""
    with np.errstate(invalid="ignore"):
        out: BoolArray = problem.values >= value if problem.maximise else problem.values <= value
    return out


def solve(
    problem: PathProblem,
    mode: Mode | None = None,
    *,
    restrict: BoolArray | None = None,
    progress: Stages | None = None,
    at_least: float | None = None,
) -> GridPlan:
    """The bottleneck-optimal, least-motion path of ``problem`` under ``mode``.

    ``restrict`` (P, A, B, K) optionally removes further states (as a task constraint
    would). An infeasible problem returns a plan with status ``infeasible`` and an
    explanation; it does not raise. ``progress`` reports the poses done of the
    ``bottleneck pass`` and of the ``least-motion pass`` (with its backtracking).

    The recursions resolve only the states whose relaxed bound
    (:mod:`pipeline.planning.relaxed_bounds`) reaches a threshold, first the relaxed
    optimum ``U``, then lower ones until the optimum reaches the threshold. A state an
    optimal path uses reaches the optimum, and so does every predecessor of such a state
    with a finite value in either recursion, so the plan is the same, ties included: the
    states left out still take part as sources of the joint-step screening, so every
    value the recursions compute for the states kept is the same, in the same order.

    ``at_least``: a worst value (index units) that some plan under ``mode`` is known to
    reach, such as a plan's under a mode this one :meth:`~Mode.includes`: no threshold
    below it is tried. Should no plan reach it after all, the whole problem is solved.
    """
    mode = Mode.varying() if mode is None else mode
    start = time.perf_counter()
    sources = plan_valid(problem, mode, restrict)
    rules = transition_rules(problem, mode)
    bounds = RelaxedBounds(problem, rules, sources)
    if bounds.upper > -np.inf:
        sign = 1.0 if problem.maximise else -1.0
        floor = -np.inf if at_least is None else sign * at_least
        thresholds = bounds.thresholds(floor) + ([-np.inf] if floor > -np.inf else [])
        for threshold in thresholds:
            plan = _attempt(problem, mode, rules, sources, bounds.targets(threshold), threshold, progress, start)
            if plan is not None:
                return plan
    # Infeasible: the general passes over every usable state find the first pose that nothing reaches.
    scores = _Scores(problem, sources)
    transitions = _Transitions(problem, sources, rules, sources)
    base = problem.valid if restrict is None else problem.valid & restrict
    blocked, reachable = _first_unreached(problem, _bottleneck_layers(transitions, scores))
    explanation = explain(problem, mode, sources, base, blocked, reachable)
    elapsed = time.perf_counter() - start
    return GridPlan.infeasible(problem, mode, explanation, Timings(elapsed, 0.0, elapsed))


def _attempt(
    problem: PathProblem,
    mode: Mode,
    rules: tuple[Rule, ...],
    sources: BoolArray,
    targets: BoolArray,
    threshold: float,
    progress: Stages | None,
    start: float,
) -> GridPlan | None:
    """The optimal plan when its worst score reaches ``threshold`` (score units), found over ``targets``
    alone (``sources`` take part in the screening); ``None`` otherwise."""
    if line_dp.applies(problem, rules):
        few = np.count_nonzero(targets) <= sparse_line_dp.DENSE_SHARE * targets.size
        passes: line_dp.LinePasses | sparse_line_dp.SparseLinePasses = (
            sparse_line_dp.SparseLinePasses(problem, rules, sources, targets)
            if few
            else line_dp.LinePasses(problem, rules, sources, targets)
        )
        bottleneck = passes.bottleneck(stage(progress, "bottleneck pass"))
        if not (bottleneck > -np.inf and bottleneck >= threshold):
            return None
        bottleneck_s = time.perf_counter() - start
        path = passes.least_motion_path(bottleneck, stage(progress, "least-motion pass"))
        return _optimal(problem, mode, path, start, bottleneck_s)
    scores = _Scores(problem, targets)
    transitions = _Transitions(problem, targets, rules, sources)
    for best in _bottleneck_layers(transitions, scores, stage(progress, "bottleneck pass")):
        if best.max() == -np.inf:
            return None  # −inf propagates: no later pose is reached either, so their transitions are not classified
    bottleneck = float(best.max())
    if bottleneck < threshold:
        return None
    bottleneck_s = time.perf_counter() - start
    path = _least_motion_path(
        problem, transitions, _Scores(problem, targets, bottleneck), stage(progress, "least-motion pass")
    )
    return _optimal(problem, mode, path, start, bottleneck_s)


def _optimal(problem: PathProblem, mode: Mode, path: IntArray, start: float, bottleneck_s: float) -> GridPlan:
    """The plan of ``path`` (P, 3), timed from ``start`` (``time.perf_counter``) with the bottleneck pass's share."""
    total = time.perf_counter() - start
    return GridPlan.from_path(problem, mode, path, Timings(bottleneck_s, total - bottleneck_s, total))


def first_unreached(problem: PathProblem, mode: Mode, progress: Stages | None = None) -> tuple[int, BoolArray | None]:
    """The first pose that no plan of ``problem`` under ``mode`` reaches, and the states ``(A, B, K)``
    reached at the pose before (``None`` when it is the first pose); ``ValueError`` when every pose is reached.

    ``progress`` reports the poses done of the ``bottleneck pass``.
    """
    valid = plan_valid(problem, mode)
    transitions = _Transitions(problem, valid, transition_rules(problem, mode), valid)
    layers = _bottleneck_layers(transitions, _Scores(problem, valid), stage(progress, "bottleneck pass"))
    return _first_unreached(problem, layers)


def _first_unreached(problem: PathProblem, layers: Iterator[FloatArray]) -> tuple[int, BoolArray | None]:
    """The first pose no state of which is reached, and the states reached at the pose before
    (``None`` when it is the first pose)."""
    reachable = None
    for pose, layer in enumerate(layers):
        if layer.max() == -np.inf:
            return pose, reachable
        reachable = layer[: problem.n_states].reshape(problem.state_shape) > -np.inf
    raise ValueError("every pose is reached: the problem is feasible")


def _bottleneck_layers(
    transitions: _Transitions, scores: _Scores, progress: Progress | None = None
) -> Iterator[FloatArray]:
    """Pass 1: the bottleneck values of every pose in turn, flat with the −inf sentinel last.

    Each yielded array is overwritten two poses later. ``progress`` gets the poses done.
    """
    problem = transitions.problem
    states = problem.n_states
    buffers = [np.full(states + 1, -np.inf), np.full(states + 1, -np.inf)]
    previous = buffers[0]
    previous[:states] = scores(0).reshape(-1)
    yield previous
    for pose in range(1, problem.n_poses):
        rule = transitions.rules[pose - 1]
        score = scores(pose)
        candidate = best_predecessor(previous, rule, transitions.layer(pose), transitions.edges[rule], cap=score)
        current = buffers[pose % 2]
        np.minimum(score, candidate, out=current[:states].reshape(problem.state_shape))
        previous = current
        if progress is not None:
            progress(pose + 1, problem.n_poses)
        yield previous


def _least_motion_path(
    problem: PathProblem, transitions: _Transitions, penalty: _Scores, progress: Progress | None = None
) -> IntArray:
    """Pass 2: least-motion path through the states whose score reaches the bottleneck.

    ``penalty`` is 0 at those states and +inf elsewhere.

    The forward pass keeps every pose's least motion (P, A·B·K + 1); the backtracking
    then checks the edges of one state per pose to find its predecessor.
    """
    poses, states = problem.n_poses, problem.n_states
    motion = np.empty((poses, states + 1))  # last column: the sentinel
    motion[:, states] = np.inf
    motion[0, :states] = penalty(0).reshape(-1)
    for pose in range(1, poses):
        rule = transitions.rules[pose - 1]
        added = penalty(pose)
        least = least_motion(motion[pose - 1], rule, transitions.layer(pose), transitions.edges[rule], added == 0.0)
        np.add(least, added, out=motion[pose, :states].reshape(problem.state_shape))
        if progress is not None:
            progress(pose, 2 * poses - 1)
    flat = np.empty(poses, dtype=np.int64)
    flat[-1] = int(np.argmin(motion[-1, :states]))
    for pose in range(poses - 1, 0, -1):
        rule = transitions.rules[pose - 1]
        layer = transitions.layer(pose)
        flat[pose - 1] = least_motion_predecessor(
            motion[pose - 1], rule, layer, transitions.edges[rule], int(flat[pose])
        )
        if progress is not None:
            progress(2 * poses - pose, 2 * poses - 1)
    return np.stack(np.unravel_index(flat, problem.state_shape), axis=-1).astype(np.int64)
