"""Convex refinement of a grid plan in the continuous redundancy space (sequential linear programs).

Starting from the grid optimum, the path's redundancy — tool rotation ``a_p`` and
parameter ``β_p`` per pose, branch ``k_p`` kept — moves off the grid to improve the
worst value. States are evaluated exactly by a caller's :data:`Evaluate`
(:mod:`pipeline.planning.refine_states`).

Each iteration linearises every term and joint angle around the current path (central
differences, one batched ``evaluate``; kept while the path does not move) and solves the
trust-region program of :mod:`pipeline.planning.refine_program` (built once, re-solved;
exactly by :mod:`pipeline.planning.exact_program` with one free coordinate). A step is accepted
only if the re-evaluated path is valid, meets every limit exactly and its true worst
value improves; otherwise — and whenever the program does not return a solution
(unbounded, infeasible, iteration limit, numerical error: each counted with its
reason) — the trust region ``ρ`` shrinks (:mod:`pipeline.planning.trust_region`).
The loop stops where the program predicts no gain above the tolerance and no exact
trial move of the worst poses' own coordinates improves
(:mod:`pipeline.planning.refine_escape`; :attr:`RefinedPlan.predicted_gain` reports
the prediction), when ``ρ`` falls below its minimum (the prediction at the smallest
region is reported), or after ``max_iterations``. The result is never worse
than the grid plan.

Terms enter the program when finite and within :data:`RELEVANT_RATIO` of the worst
value (others cannot bind within a trust region); the program is rebuilt only when
that set grows or a kept term becomes infinite.

The mode is respected: ``constant`` shares one β over the path, ``fixed`` keeps β, a
mode's fixed tool rotation is kept, and so is the tool rotation of any pose whose
valid grid states all share one (a six-DOF pose).
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from typing import Protocol

import numpy as np

from pipeline.planning.exact_program import program_for
from pipeline.planning.modes import ModeKind
from pipeline.planning.problem import PathProblem
from pipeline.planning.progress import Progress
from pipeline.planning.refine_escape import MAX_ESCAPES, escape
from pipeline.planning.refine_program import Data, Layout, Outcome
from pipeline.planning.refine_states import Evaluate, Slopes, StateEvaluator, States, rejection, worst_of
from pipeline.planning.result import GridPlan
from pipeline.planning.trust_region import next_radius, step_in_spacings
from pipeline.types import BoolArray, FloatArray, IntArray

__all__ = ["Evaluate", "Program", "RefineStatus", "RefinedPlan", "refine"]

# Slack kept below the joint-step limit in the linear program (rad), so that linearisation
# error and solver tolerance rarely push an accepted step over the true limit.
JOINT_MARGIN_RAD = 1e-7
# A term enters the program when its distance from the worst value is at most this
# multiple of max(|worst|, 1) (index units).
RELEVANT_RATIO = 1e3


class Program(Protocol):
    """What the loop needs of a linear program (:class:`LinearProgram`, or a benchmark's baseline)."""

    def solve(self, data: Data, solver_options: dict[str, float | int] | None = None) -> Outcome:
        """Solve at ``data``; never raises for a solver outcome."""


class RefineStatus(str, Enum):
    """Outcome of a refinement."""

    IMPROVED = "improved"
    NOT_IMPROVED = "not_improved"  # no step improved the true worst value: the grid plan is returned
    SKIPPED = "skipped"  # nothing to refine (infeasible plan, no free coordinate, or the plan fails evaluate)


@dataclass(frozen=True, eq=False)
class RefinedPlan:
    """A refined path, its true values and the refinement's figures.

    Per pose (P,): ``tool_rotation_rad``, ``parameter_rad`` (wrapped to the grid's
    circle), ``branch``, ``q`` (P, n) and ``values``; ``worst_value`` as evaluated.
    ``grid_worst_value`` is the grid plan's worst value from the problem's values,
    ``improvement`` how much better the refined worst value is (index units, ≥ 0).
    ``predicted_gain`` is the gain the last solved program predicted (index units; at
    convergence below the tolerance), ``rejected`` counts rejected steps by reason,
    ``statuses`` the programs' solver statuses, ``builds`` how often the program was
    built, ``escapes`` how many steps came from :func:`~pipeline.planning.refine_escape.escape`
    trial moves. Times in s: ``solver_s`` inside Clarabel, ``evaluate_s`` in ``evaluate``,
    ``total_s`` overall.
    """

    status: RefineStatus
    maximise: bool
    tool_rotation_rad: FloatArray
    parameter_rad: FloatArray
    branch: IntArray
    q: FloatArray
    values: FloatArray
    worst_value: float
    grid_worst_value: float
    improvement: float
    iterations: int
    accepted_steps: int
    solver_s: float
    evaluate_s: float
    total_s: float
    message: str
    predicted_gain: float = math.nan
    rejected: dict[str, int] = field(default_factory=dict)
    statuses: dict[str, int] = field(default_factory=dict)
    builds: int = 0
    escapes: int = 0


@dataclass
class _Run:
    """Figures of one refinement loop."""

    iterations: int = 0
    accepted: int = 0
    solver_s: float = 0.0
    builds: int = 0
    escapes: int = 0
    predicted_gain: float = math.nan
    message: str = "iteration limit reached"
    rejected: Counter[str] = field(default_factory=Counter)
    statuses: Counter[str] = field(default_factory=Counter)


def kept_rows(current: States, worst: float, sign: float) -> BoolArray:
    """Terms (P, T) that enter the program: finite, of a valid state, within reach of the worst."""
    signed = sign * current.terms
    with np.errstate(invalid="ignore"):
        near = signed - worst <= RELEVANT_RATIO * max(abs(worst), 1.0)
    out: BoolArray = np.isfinite(signed) & near & current.ok[:, None]
    return out


class PathRefinement:
    """The program of a path (one epigraph variable) and how to fill it."""

    def __init__(
        self,
        problem: PathProblem,
        evaluator: StateEvaluator,
        tool_free: BoolArray,
        kind: ModeKind,
        build: Callable[[Layout], Program],
    ) -> None:
        self.problem, self.evaluator, self.build = problem, evaluator, build
        self.tool_index = np.flatnonzero(tool_free)
        count = problem.n_poses
        self.beta_columns = 0 if kind is ModeKind.FIXED else (1 if kind is ModeKind.CONSTANT else count)
        linked = np.flatnonzero(evaluator.linked)
        self.previous, self.following = linked, linked + 1
        self.rows: BoolArray = np.zeros((0, 0), dtype=bool)
        self.program: Program | None = None

    @property
    def moves(self) -> bool:
        """True when some coordinate is free."""
        return self.tool_index.size > 0 or self.beta_columns > 0

    def ensure(self, current: States, worst: float) -> bool:
        """(Re)build the program if the kept terms changed; True when it was built."""
        wanted = kept_rows(current, worst, self.evaluator.sign)
        finite = np.isfinite(current.terms)
        if self.program is None:
            self.rows = wanted
        elif not np.any(wanted & ~self.rows) and np.all(finite[self.rows]):
            return False
        else:
            self.rows = wanted | (self.rows & finite & current.ok[:, None])
        if not self.rows.any():
            self.program = None
            return False
        pose, term = np.nonzero(self.rows)
        problem = self.problem
        self.program = self.build(
            Layout(
                poses=problem.n_poses,
                joints=current.q.shape[1],
                tool_index=self.tool_index,
                beta_columns=self.beta_columns,
                row_pose=pose,
                row_term=term,
                row_group=np.zeros(pose.size, dtype=np.int64),
                groups=1,
                previous=self.previous,
                following=self.following,
                tool_step_limited=math.isfinite(problem.max_tool_rotation_step_rad),
                beta_step_limited=math.isfinite(problem.max_parameter_step_rad),
                joint_step_limited=math.isfinite(problem.max_joint_step_rad),
            )
        )
        return True

    def data(self, current: States, slopes: Slopes, rho: float) -> Data:
        """The program's numbers at ``current`` with trust region ``rho`` (grid spacings)."""
        problem, sign = self.problem, self.evaluator.sign
        pose, term = np.nonzero(self.rows)
        tool = current.tool[self.tool_index]
        reach_tool = rho * problem.tool_rotation_spacing_rad
        reach_beta = rho * problem.parameter_spacing_rad
        p, n = self.previous, self.following
        joint_step = current.q[n] - current.q[p]
        limit = problem.max_joint_step_rad if math.isfinite(problem.max_joint_step_rad) else 0.0
        return Data(
            value=sign * current.terms[pose, term],
            slope_tool=sign * slopes.terms_tool[pose, term],
            slope_beta=sign * slopes.terms_beta[pose, term],
            q_tool=slopes.q_tool,
            q_beta=slopes.q_beta,
            tool_low=np.maximum(-reach_tool, problem.tool_rotation_rad[0] - tool),
            tool_high=np.minimum(reach_tool, problem.tool_rotation_rad[-1] - tool),
            beta_low=np.full(self.beta_columns, -reach_beta),
            beta_high=np.full(self.beta_columns, reach_beta),
            tool_step=current.tool[n] - current.tool[p],
            beta_step=np.angle(np.exp(1j * (current.beta[n] - current.beta[p]))),
            tool_room=problem.max_tool_rotation_step_rad,
            beta_room=problem.max_parameter_step_rad,
            joint_step=joint_step,
            joint_room=np.maximum(limit - JOINT_MARGIN_RAD, np.abs(joint_step)),
        )


def _tool_free(problem: PathProblem, plan: GridPlan) -> BoolArray:
    """Poses whose tool rotation may move: not held by the mode, and more than one valid rotation."""
    if problem.state_shape[0] == 1 or plan.mode.tool_rotation_index is not None:
        return np.zeros(problem.n_poses, dtype=bool)
    out: BoolArray = problem.valid.any(axis=(2, 3)).sum(axis=1) > 1
    return out


def refine(
    problem: PathProblem,
    plan: GridPlan,
    evaluate: Evaluate,
    *,
    max_iterations: int = 60,
    trust_region: float = 1.0,
    min_trust_region: float = 1e-6,
    finite_difference_rad: float = 1e-6,
    tolerance: float = 1e-9,
    solver_options: dict[str, float | int] | None = None,
    program: Callable[[Layout], Program] = program_for,
    progress: Progress | None = None,
) -> RefinedPlan:
    """Refine ``plan`` (a feasible grid plan of ``problem``) with successive linear programs.

    ``trust_region`` is the initial step bound in grid spacings (δβ for β, δa for the
    tool rotation), and its largest; after each step it is updated by
    :func:`~pipeline.planning.trust_region.next_radius` from the gain predicted and
    achieved (at most halved after a rejected step, doubled after a step achieving at
    least half the predicted gain); it halves when the program is not solved. The loop stops
    after ``max_iterations`` linear programs, when the trust region falls below
    ``min_trust_region``, or when the predicted gain is at most ``tolerance``·max(1, |worst|).
    ``solver_options`` are passed on to Clarabel; ``program`` builds the linear program
    of a :class:`Layout` (``plan bench refine_long`` swaps in its baseline).
    ``progress`` gets the linear programs solved out of ``max_iterations`` after each one.
    """
    start = time.perf_counter()
    if not plan.feasible:
        return _unchanged(problem, plan, RefineStatus.SKIPPED, "the grid plan is infeasible", _Run(), 0.0, start)
    branch = plan.path[:, 2].copy()
    evaluator = StateEvaluator(problem, branch, evaluate, ~problem.segment_break[1:], finite_difference_rad)
    current = evaluator.states(plan.tool_rotation_rad.astype(float), np.unwrap(plan.parameter_rad.astype(float)))
    run = _Run()
    if not (current.ok.all() and current.limits_ok):
        message = "the grid plan is not valid under evaluate"
        return _unchanged(problem, plan, RefineStatus.SKIPPED, message, run, evaluator.evaluate_s, start)
    refinement = PathRefinement(problem, evaluator, _tool_free(problem, plan), plan.mode.kind, program)
    if not refinement.moves:
        run.message = "no free coordinate"
        return _finish(problem, plan, evaluator, current, run, start)
    rho = trust_region
    low, high = problem.tool_rotation_rad[0], problem.tool_rotation_rad[-1]
    slopes: Slopes | None = None  # at ``current``
    while run.iterations < max_iterations:
        if rho < min_trust_region:
            run.message = "trust region below its minimum"
            break
        worst = worst_of(current)
        run.builds += refinement.ensure(current, worst)
        if refinement.program is None:
            run.message = "no term can bind: the worst value is unbounded"
            break
        run.iterations += 1
        if slopes is None:
            slopes = evaluator.slopes(current)
        outcome = refinement.program.solve(refinement.data(current, slopes, rho), solver_options)
        if progress is not None:
            progress(run.iterations, max_iterations)
        run.solver_s += outcome.seconds
        run.statuses[outcome.status] += 1
        if not outcome.usable:
            run.rejected[outcome.reason] += 1
            rho /= 2.0
            continue
        predicted = float(outcome.predicted[0])
        run.predicted_gain = evaluator.sign * (predicted - worst)
        if predicted - worst <= tolerance * max(1.0, abs(worst)):
            per_pose_beta = refinement.beta_columns == problem.n_poses
            escaped = None
            if run.escapes < MAX_ESCAPES:
                escaped = escape(evaluator, refinement.tool_index, per_pose_beta, current, worst, tolerance)
            if escaped is None:
                run.message = "converged: the linear program predicts no gain above the tolerance"
                break
            current, rho, slopes = escaped, trust_region, None
            run.accepted, run.escapes = run.accepted + 1, run.escapes + 1
            continue
        candidate = evaluator.states(np.clip(current.tool + outcome.d_tool, low, high), current.beta + outcome.d_beta)
        reason = rejection(candidate, worst)
        step = float(np.max(step_in_spacings(problem, outcome.d_tool, outcome.d_beta), initial=0.0))
        # the achieved gain is known where the candidate is valid and meets every limit
        achieved = worst_of(candidate) - worst if candidate.ok.all() and candidate.limits_ok else math.nan
        rho = float(next_radius(np.array(rho), np.array(step), np.array(predicted - worst), np.array(achieved),
                                np.array(not reason), trust_region))  # fmt: skip
        if reason:
            run.rejected[reason] += 1
            continue
        current, slopes = candidate, None
        run.accepted += 1
    return _finish(problem, plan, evaluator, current, run, start)


def _unchanged(
    problem: PathProblem,
    plan: GridPlan,
    status: RefineStatus,
    message: str,
    run: _Run,
    evaluate_s: float,
    start: float,
) -> RefinedPlan:
    """The grid plan itself, as a refinement result."""
    return RefinedPlan(
        status=status,
        maximise=problem.maximise,
        tool_rotation_rad=plan.tool_rotation_rad,
        parameter_rad=plan.parameter_rad,
        branch=plan.path[:, 2] if plan.feasible else np.zeros(0, dtype=np.int64),
        q=plan.q,
        values=plan.values,
        worst_value=plan.worst_value,
        grid_worst_value=plan.worst_value,
        improvement=0.0,
        iterations=run.iterations,
        accepted_steps=run.accepted,
        solver_s=run.solver_s,
        evaluate_s=evaluate_s,
        total_s=time.perf_counter() - start,
        message=message,
        predicted_gain=run.predicted_gain,
        rejected=dict(run.rejected),
        statuses=dict(run.statuses),
        builds=run.builds,
        escapes=run.escapes,
    )


def _finish(
    problem: PathProblem, plan: GridPlan, evaluator: StateEvaluator, current: States, run: _Run, start: float
) -> RefinedPlan:
    """The refined plan, or the grid plan itself when refining did not beat it."""
    sign = evaluator.sign
    grid_worst = plan.worst_value
    if not (run.accepted > 0 and worst_of(current) > sign * grid_worst):
        return _unchanged(problem, plan, RefineStatus.NOT_IMPROVED, run.message, run, evaluator.evaluate_s, start)
    worst = sign * worst_of(current)
    return RefinedPlan(
        status=RefineStatus.IMPROVED,
        maximise=problem.maximise,
        tool_rotation_rad=current.tool,
        parameter_rad=evaluator.wrap(current.beta),
        branch=evaluator.branch,
        q=current.q,
        values=current.values,
        worst_value=worst,
        grid_worst_value=grid_worst,
        improvement=sign * (worst - grid_worst),
        iterations=run.iterations,
        accepted_steps=run.accepted,
        solver_s=run.solver_s,
        evaluate_s=evaluator.evaluate_s,
        total_s=time.perf_counter() - start,
        message=run.message,
        predicted_gain=run.predicted_gain,
        rejected=dict(run.rejected),
        statuses=dict(run.statuses),
        builds=run.builds,
        escapes=run.escapes,
    )
