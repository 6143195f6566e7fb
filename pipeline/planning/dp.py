"""Globally optimal paths on the grid by dynamic programming over the poses.

The objective is lexicographic:

1. the bottleneck — the worst value along the path (maximised for a maximised index,
   minimised for a minimised one), exactly optimal on the grid;
2. among bottleneck-optimal paths, the least total motion (:mod:`pipeline.planning.problem`);
3. ties resolved deterministically: the last state with the smallest flat index
   ``(a·B + b)·K + k``, each predecessor the smallest index among the least-motion ones
   as the recursion evaluates them.

Pass 1 computes ``f_p(s) = min(score_p(s), max_{s' → s allowed} f_{p−1}(s'))`` (score =
value, negated for a minimised index, −inf where not valid); the bottleneck is
``V* = max f_{P−1}``. The bottleneck-optimal paths are exactly the allowed paths through
states with score ≥ V*, so pass 2 is a least-motion recursion restricted to them, with
back-pointers. Both passes aggregate over the joint-step structure of
:mod:`pipeline.planning.transitions`, computed once per transition in chunks of poses.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from pipeline.exceptions import InputError
from pipeline.planning.infeasible import explain
from pipeline.planning.modes import Mode, Rule, transition_rule
from pipeline.planning.problem import BoolArray, FloatArray, IntArray, PathProblem
from pipeline.planning.result import GridPlan, Timings
from pipeline.planning.steps import PredecessorFinder, best_predecessor, least_motion
from pipeline.planning.transitions import JointStepLayer, classify

# Joint-angle elements (states × joints × poses) classified per chunk of poses.
_CLASSIFY_ELEMENTS_PER_CHUNK = 1 << 17


@dataclass
class _Transitions:
    """Rules and lazily computed joint-step structure of every transition."""

    problem: PathProblem
    valid: BoolArray
    rules: tuple[Rule, ...]  # rules[p - 1] governs the transition into pose p
    layers: list[JointStepLayer | None] = field(default_factory=list)
    seconds: float = 0.0

    def __post_init__(self) -> None:
        self.layers = [None] * self.problem.n_poses

    def layer(self, pose: int) -> JointStepLayer:
        """The structure of the transition into ``pose``, classifying a chunk when needed."""
        cached = self.layers[pose]
        if cached is not None:
            return cached
        start = time.perf_counter()
        problem = self.problem
        per_pose = problem.n_states * problem.n_joints
        end = pose + 1
        limit = pose + max(1, _CLASSIFY_ELEMENTS_PER_CHUNK // per_pose)
        rule = self.rules[pose - 1]
        while end < min(limit, problem.n_poses) and self.rules[end - 1] == rule:
            end += 1
        chunk = classify(problem, pose, self.valid[pose - 1 : end], rule)
        self.layers[pose:end] = chunk
        self.seconds += time.perf_counter() - start
        return chunk[0]


@dataclass(frozen=True)
class _Scores:
    """Per-pose scores: the value (negated for a minimised index), −inf where not valid."""

    problem: PathProblem
    valid: BoolArray

    def __call__(self, pose: int) -> FloatArray:
        sign = 1.0 if self.problem.maximise else -1.0
        out: FloatArray = np.where(self.valid[pose], sign * self.problem.values[pose], -np.inf)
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


def solve(problem: PathProblem, mode: Mode | None = None, *, restrict: BoolArray | None = None) -> GridPlan:
    """The bottleneck-optimal, least-motion path of ``problem`` under ``mode``.

    ``restrict`` (P, A, B, K) optionally removes further states (as a task constraint
    would). An infeasible problem returns a plan with status ``infeasible`` and an
    explanation; it does not raise.
    """
    mode = Mode.varying() if mode is None else mode
    start = time.perf_counter()
    valid = plan_valid(problem, mode, restrict)
    poses = problem.n_poses

    scores = _Scores(problem, valid)
    rules = tuple(transition_rule(problem, mode, p) for p in range(1, poses))
    transitions = _Transitions(problem, valid, rules)
    best = scores(0)
    for pose in range(poses):
        if pose:
            reached = np.minimum(scores(pose), best_predecessor(best, rules[pose - 1], transitions.layer(pose)))
        else:
            reached = best
        if not np.any(reached > -np.inf):
            base = problem.valid if restrict is None else problem.valid & restrict
            explanation = explain(problem, mode, valid, base, pose, best > -np.inf if pose else None)
            elapsed = time.perf_counter() - start
            return GridPlan.infeasible(problem, mode, explanation, Timings(transitions.seconds, elapsed, 0.0, elapsed))
        best = reached
    bottleneck = float(best.max())
    bottleneck_s = time.perf_counter() - start
    path = _least_motion_path(problem, transitions, scores, bottleneck)
    total = time.perf_counter() - start
    return GridPlan.from_path(problem, mode, path, Timings(transitions.seconds, bottleneck_s, total - bottleneck_s, total))


def _least_motion_path(problem: PathProblem, transitions: _Transitions, scores: _Scores, bottleneck: float) -> IntArray:
    """Pass 2: least-motion path through the states whose score reaches ``bottleneck``.

    The forward pass keeps every pose's least motion; the backtracking then checks the
    edges of one state per pose to find its predecessor.
    """
    poses = problem.n_poses
    motion = np.empty((poses,) + problem.state_shape)
    motion[0] = np.where(scores(0) >= bottleneck, 0.0, np.inf)
    for pose in range(1, poses):
        least = least_motion(motion[pose - 1], transitions.rules[pose - 1], transitions.layer(pose), problem)
        motion[pose] = np.where(scores(pose) >= bottleneck, least, np.inf)
    finders: dict[Rule, PredecessorFinder] = {}
    state = np.unravel_index(int(np.argmin(motion[-1])), problem.state_shape)
    path = [(int(state[0]), int(state[1]), int(state[2]))]
    for pose in range(poses - 1, 0, -1):
        rule = transitions.rules[pose - 1]
        if rule not in finders:
            finders[rule] = PredecessorFinder(problem, rule)
        finder = finders[rule]
        path.append(finder(motion[pose - 1], pose, path[-1]))
    return np.array(path[::-1], dtype=np.int64)
