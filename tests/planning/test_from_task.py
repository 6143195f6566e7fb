"""From a task and a sampled grid to the path problem: values, the constraint mask, limits and modes."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from pipeline.indices.registry import LAMBDA_UNBOUNDED
from pipeline.planning.from_task import build_problem, fixed_parameter_index, task_mode, zero_rotation_index
from pipeline.planning.modes import ModeKind
from pipeline.tasks.task import ObjectiveKind, PlanMode, Task, parse_task

from ..sampling.grids import random_grid
from ..tasks.task_texts import MINIMAL, SECOND_POSE

SHAPE = (3, 2, 4, 2)  # poses × tool rotations × parameters × branches


def _task() -> Task:
    second = SECOND_POSE + "    segment_break: true\n"
    return parse_task(MINIMAL + second + SECOND_POSE.replace("p2", "p3").replace("0.1, 0.5", "0.2, 0.5"))


@pytest.mark.parametrize("seed", range(10))
@pytest.mark.parametrize("kind", [ObjectiveKind.LAMBDA_SAT, ObjectiveKind.CONDITION_NUMBER])
def test_values_are_the_index_where_every_constraint_holds(seed: int, kind: ObjectiveKind) -> None:
    task = _task()
    task = dataclasses.replace(
        task,
        objective=dataclasses.replace(task.objective, lambda_sat_min=0.5, condition_number_max=40.0,
                                      stiffness_min_n_per_m=2e4),
        limits=dataclasses.replace(task.limits, min_clearance_m=0.0),
    )  # fmt: skip
    grid = random_grid(seed)
    problem = build_problem(task, grid, kind)
    assert problem.maximise is (kind is ObjectiveKind.LAMBDA_SAT)
    for state in itertools.product(*map(range, SHAPE)):
        lam = grid.lambda_sat[state]
        allowed = bool(
            grid.valid[state]
            and not grid.gravity_infeasible[state]
            and lam >= 0.5  # False for NaN
            and grid.condition_number[state] <= 40.0
            and grid.stiffness_n_per_m[state] >= 2e4
            and grid.clearance_m is not None
            and grid.clearance_m[state] >= 0.0
        )
        value = grid.lambda_sat[state] if kind is ObjectiveKind.LAMBDA_SAT else grid.condition_number[state]
        if kind is ObjectiveKind.LAMBDA_SAT and value == math.inf:
            value = LAMBDA_UNBOUNDED  # the planner's finite stand-in
        assert problem.valid[state] == (allowed and math.isfinite(value)), state
        if problem.valid[state]:
            assert problem.values[state] == value
        else:
            assert math.isnan(problem.values[state])
    assert problem.q is grid.q
    np.testing.assert_array_equal(problem.parameter_rad, grid.parameter_rad)
    np.testing.assert_array_equal(problem.segment_break, [False, True, False])
    assert problem.max_joint_step_rad == task.limits.max_joint_step_rad == math.radians(20)
    assert problem.max_parameter_step_rad == math.radians(10)
    assert problem.allow_branch_change == task.limits.allow_branch_change


def test_without_constraints_only_validity_gravity_and_finite_values_mask() -> None:
    task, grid = _task(), random_grid(4)
    problem = build_problem(task, grid)  # lambda_sat, no bounds, no environment
    expected = grid.valid & ~grid.gravity_infeasible & ~np.isnan(grid.lambda_sat)
    np.testing.assert_array_equal(problem.valid, expected)


def test_columns_and_modes_of_the_task() -> None:
    task, grid = _task(), random_grid(0)
    assert zero_rotation_index(grid) == 1  # 0.1 rad is nearer 0 than -0.4 rad
    # parameters -π, -π/2, 0, π/2: a fixed value just below +π is nearest to -π on the circle
    assert fixed_parameter_index(dataclasses.replace(task, fixed_value_rad=math.pi - 0.1), grid) == 0
    assert fixed_parameter_index(dataclasses.replace(task, fixed_value_rad=-1.4), grid) == 1
    assert task_mode(dataclasses.replace(task, mode=PlanMode.VARYING), grid).kind is ModeKind.VARYING
    fixed = task_mode(dataclasses.replace(task, mode=PlanMode.FIXED, fixed_value_rad=0.2), grid)
    assert fixed.kind is ModeKind.FIXED and fixed.parameter_index == 2
    for held in (PlanMode.CONSTANT_BETA, PlanMode.CONSTANT_E1):
        assert task_mode(dataclasses.replace(task, mode=held), grid).kind is ModeKind.CONSTANT
