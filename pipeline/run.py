"""The main job: load → sample → plan → record.

:func:`plan_task` turns a validated task into a :class:`PlannedTask` (the sampled grid,
the plan and its baselines, all realised exactly); :func:`record_of` turns that into
the :class:`~pipeline.record.run_record.RunRecord` the writers read. The CLI only
wires these to files and the terminal.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pipeline import __version__
from pipeline.exceptions import InputError
from pipeline.path_problem import (
    build_problem,
    fixed_parameter_index,
    index_name,
    task_mode,
    zero_rotation_index,
)
from pipeline.planning import GridPlan, Mode, PathProblem, solve
from pipeline.record.run_record import RunRecord
from pipeline.report import (
    Realised,
    gain_percent,
    heat_map,
    limits_document,
    pose_rows,
    realise,
    run_record,
    series,
    tool_document,
)
from pipeline.robots.model import SerialArm
from pipeline.sampling import SampledGrid, TaskArrays, sample_task, task_arrays
from pipeline.tasks import Task

BASELINE_NAMES = ("standard", "best_constant", "grid_optimum", "refined", "upper_bound")


@dataclass(frozen=True)
class PlannedTask:
    """A task's grid, its plan, the baselines and how long each stage took (s)."""

    task: Task
    grid: SampledGrid
    problem: PathProblem
    plan: GridPlan
    realised: Realised  # the plan (refined where refinement helped), evaluated exactly
    baselines: dict[str, GridPlan]  # standard, best_constant, grid_optimum
    upper_bound: np.ndarray  # (P,) each pose's own best value
    seconds: dict[str, float] = field(default_factory=dict)

    @property
    def maximise(self) -> bool:
        """True when the objective's worst value is maximised."""
        return self.problem.maximise


def require_serial_arm(task: Task) -> None:
    """Raise :class:`InputError` for tasks ``plan run`` cannot record (the planar seed arm).

    The planar arm of seed 001 Fig. 3 is sampled (``plan sample``) and reproduced in
    tests; its plans have no URDF, 7-joint rows or controller conventions to record.
    """
    if not isinstance(task.robot, SerialArm):
        raise InputError(
            f"robot {task.robot.name!r} is a planar seed model: use plan sample to see its landscape; "
            "plan run records 7-DOF arms only",
            file=task.source, field="robot",
        )


def _realise_grid_plan(task: Task, arrays: TaskArrays, grid: SampledGrid, plan: GridPlan) -> Realised:
    a, b, k = plan.path[:, 0], plan.path[:, 1], plan.path[:, 2]
    return realise(task, arrays, grid.tool_rotation_rad[a], grid.parameter_rad[b], k)


def pose_upper_bounds(problem: PathProblem) -> np.ndarray:
    """Each pose's best valid value, ``(P,)`` (NaN where a pose has none)."""
    values = np.where(problem.valid, problem.values, -np.inf if problem.maximise else np.inf)
    flat = values.reshape(values.shape[0], -1)
    best = flat.max(axis=1) if problem.maximise else flat.min(axis=1)
    return np.where(np.isfinite(best), best, np.nan)


def plan_task(task: Task, progress: Callable[[int, int], None] | None = None) -> PlannedTask:
    """Sample ``task``, plan it in its mode, and plan the baselines.

    An infeasible plan is returned, not raised: the caller decides (``plan run``
    exits with code 3 and the explanation).
    """
    seconds: dict[str, float] = {}
    start = time.perf_counter()
    grid = sample_task(task, progress)
    seconds["sampling"] = time.perf_counter() - start
    start = time.perf_counter()
    problem = build_problem(task, grid)
    plan = solve(problem, task_mode(task, grid))
    baselines = {
        "standard": solve(problem, Mode.fixed(fixed_parameter_index(task, grid), zero_rotation_index(grid))),
        "best_constant": solve(problem, Mode.constant()),
        "grid_optimum": plan if task_mode(task, grid) == Mode.varying() else solve(problem, Mode.varying()),
    }
    seconds["planning"] = time.perf_counter() - start
    arrays = task_arrays(task)
    realised = _realise_grid_plan(task, arrays, grid, plan) if plan.feasible else None
    return PlannedTask(
        task=task,
        grid=grid,
        problem=problem,
        plan=plan,
        realised=realised,  # type: ignore[arg-type]
        baselines=baselines,
        upper_bound=pose_upper_bounds(problem),
        seconds=seconds,
    )


def summary_of(planned: PlannedTask) -> dict[str, Any]:
    """The ``summary.json`` document of a feasible planned task."""
    task, maximise = planned.task, planned.maximise
    name = index_name(task.objective.kind)
    count = len(task.poses)
    chosen = planned.realised.index(name)
    plans: dict[str, dict[str, Any]] = {
        key: series(plan.values if plan.feasible else None, maximise, count)
        for key, plan in planned.baselines.items()
    }
    plans["refined"] = series(chosen, maximise, count)
    plans["upper_bound"] = series(planned.upper_bound, maximise, count)
    refined_worst = plans["refined"]["worst"]
    gains = {key: gain_percent(refined_worst, plans[key]["worst"], maximise) for key in ("standard", "best_constant", "grid_optimum")}
    return {
        "poses": pose_rows(task, planned.realised),
        "baselines": {**plans, "gain_percent": gains},
        "objective": {
            "kind": task.objective.kind.value,
            "index": name,
            "sense": "maximise" if maximise else "minimise",
            "mode": task.mode.value,
            "parameterisation": task.redundancy.parameterisation.value,
            "lambda_sat_min": task.objective.lambda_sat_min,
            "condition_number_max": task.objective.condition_number_max,
            "stiffness_min_n_per_m": task.objective.stiffness_min_n_per_m,
        },
        "limits": limits_document(task),
        "tool": tool_document(task),
    }


def settings_of(planned: PlannedTask) -> dict[str, Any]:
    """The settings an archive records: grid sizes and resolution (rad)."""
    p, a, b, k = planned.grid.shape
    red = planned.task.redundancy
    return {
        "grid_shape": [p, a, b, k],
        "parameterisation": red.parameterisation.value,
        "parameter_step_rad": 2 * math.pi / b,
        "tool_rotation_step_rad": red.tool_rotation_step_rad,
        "mass_set": planned.task.masses.name,
    }


def record_of(planned: PlannedTask) -> RunRecord:
    """The run record of a feasible planned task."""
    task = planned.task
    name = index_name(task.objective.kind)
    heatmap = heat_map(task, planned.grid, name, planned.problem.valid, planned.realised, planned.plan.path[:, 1])
    return run_record(task, summary_of(planned), planned.realised, heatmap, settings_of(planned), __version__)
