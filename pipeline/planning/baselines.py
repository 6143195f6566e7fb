"""Bounds and baselines of a path problem, and the plan's gain over the standard scenario.

* ``per_pose_grid_best``: the worst over poses of each pose's own best valid grid
  value — no grid path does better, whatever its limits or mode; a plan off the grid
  may (so it is not called a bound).
* ``per_pose_continuous_best`` (with an ``evaluate``): the same with each pose refined
  alone off the grid (:mod:`pipeline.planning.pose_bests`), and never below the refined
  plan's value at that pose — no plan this module reports beats it. It is a local
  search, not a certified bound.
* ``standard``: the fixed mode at the given parameter index with the tool rotation
  held (seed 001 §4's "standard scenario": β = 0 and a fully constrained orientation).
* ``best_constant``: the constant mode (seed 002 §IV: the min over b of the max along
  the path, for a minimised index).
* ``grid_optimum``: the plan in the chosen mode (default varying); ``refined`` its
  convex refinement when an ``evaluate`` is given.

The held modes (the standard scenario, the best constant, and a held chosen mode) are
planned as restrictions of the same grid (:mod:`pipeline.planning.held`), not by
dynamic programmes over the whole grid; only an infeasible one is solved on the whole
grid, for its explanation. A chosen mode equal to ``constant`` reuses the best constant.
* ``gain_percent`` of the plan (refined when available) over the standard scenario, as
  seed 001 reports it: ``(plan / standard − 1)·100`` for a maximised index and
  ``(standard / plan − 1)·100`` for a minimised one (how many percent better); NaN
  when either is infeasible or the ratio is undefined (non-positive values), the one
  rule of :func:`pipeline.indices.registry.gain_percent`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pipeline.indices.registry import gain_percent, worst
from pipeline.planning.dp import solve
from pipeline.planning.held import explain_held, solve_held
from pipeline.planning.modes import Mode
from pipeline.planning.pose_bests import better_of, per_pose_continuous_best, per_pose_grid_best
from pipeline.planning.problem import PathProblem
from pipeline.planning.progress import Progress, Stages, stage
from pipeline.planning.refine import Evaluate, RefinedPlan, RefineStatus, refine
from pipeline.planning.result import GridPlan
from pipeline.types import FloatArray


@dataclass(frozen=True, eq=False)
class Baselines:
    """Every reference value of one problem (index units; NaN where infeasible)."""

    maximise: bool
    per_pose_grid_best: float
    per_pose_continuous_best: float
    grid_best_by_pose: FloatArray  # (P,)
    continuous_best_by_pose: FloatArray  # (P,), NaN without an evaluate
    standard: GridPlan
    best_constant: GridPlan
    grid_optimum: GridPlan
    refined: RefinedPlan | None
    gain_percent: float  # NaN: undefined

    @property
    def plan_value(self) -> float:
        """The worst value of the best plan: refined when available, else the grid optimum."""
        return self.refined.worst_value if self.refined is not None else self.grid_optimum.worst_value


def plan_mode(
    problem: PathProblem, mode: Mode, progress: Stages | None = None, within: Sequence[GridPlan] = ()
) -> GridPlan:
    """The grid plan of ``problem`` under ``mode``: a held mode as a restriction of the grid (and
    explained on it when infeasible).

    ``within``: plans already made; the best worst value of the feasible ones under a mode that
    ``mode`` includes bounds the search (the states below it are left out: the plan is the
    same, found faster).
    """
    known = [plan.worst_value for plan in within if plan.feasible and mode.includes(plan.mode)]
    at_least = (max(known) if problem.maximise else min(known)) if known else None
    if mode.holds_parameter:
        plan = solve_held(problem, mode, progress, at_least)
        return plan if plan is not None else explain_held(problem, mode, progress)
    return solve(problem, mode, progress=progress, at_least=at_least)


def _prefixed(progress: Stages | None, plan: str) -> Stages | None:
    if progress is None:
        return None
    stages = progress

    def named(name: str) -> Progress | None:
        return stages(f"{plan}: {name}")

    return named


def compare_baselines(
    problem: PathProblem,
    *,
    standard_parameter_index: int,
    standard_tool_rotation_index: int | None = None,
    mode: Mode | None = None,
    evaluate: Evaluate | None = None,
    progress: Stages | None = None,
) -> Baselines:
    """All bounds and baselines of ``problem`` (see the module docstring).

    ``standard_tool_rotation_index`` defaults to the tool rotation nearest 0 rad.
    ``progress`` reports each plan's stages as ``"<plan>: <stage>"`` (plans ``standard``,
    ``best constant``, ``plan``) and the ``refinement`` (linear programs solved).
    """
    tool_index = (
        problem.nearest_tool_rotation_index(0.0)
        if standard_tool_rotation_index is None
        else standard_tool_rotation_index
    )
    standard = plan_mode(problem, Mode.fixed(standard_parameter_index, tool_index), _prefixed(progress, "standard"))
    best_constant = plan_mode(problem, Mode.constant(), _prefixed(progress, "best constant"), (standard,))
    mode = Mode.varying() if mode is None else mode
    grid_optimum = (
        best_constant
        if mode == Mode.constant()
        else plan_mode(problem, mode, _prefixed(progress, "plan"), (standard, best_constant))
    )
    refined = None
    if evaluate is not None and grid_optimum.feasible:
        report = stage(progress, "refinement")
        refined = refine(problem, grid_optimum, evaluate, progress=report)
        if report is not None:
            report(1, 1)  # converged before max_iterations: the bar ends full
    plan_value = refined.worst_value if refined is not None else grid_optimum.worst_value
    grid_best = per_pose_grid_best(problem)
    continuous_best = np.full(problem.n_poses, np.nan)
    if evaluate is not None:
        report = stage(progress, "per-pose continuous best")
        if report is not None:
            report(0, 1)
        continuous_best = per_pose_continuous_best(problem, evaluate, grid_best=grid_best)
        if refined is not None and refined.status is RefineStatus.IMPROVED:
            values = np.asarray(refined.values, dtype=float)
            continuous_best = better_of(continuous_best, values, problem.maximise)
        if report is not None:
            report(1, 1)
    return Baselines(
        maximise=problem.maximise,
        per_pose_grid_best=worst(grid_best, problem.maximise),
        per_pose_continuous_best=worst(continuous_best, problem.maximise),
        grid_best_by_pose=grid_best,
        continuous_best_by_pose=continuous_best,
        standard=standard,
        best_constant=best_constant,
        grid_optimum=grid_optimum,
        refined=refined,
        gain_percent=gain_percent(plan_value, standard.worst_value, problem.maximise),
    )
