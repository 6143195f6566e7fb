"""GridPlan: a plan's fields read off its problem at its path, and the infeasible plan's contract."""

from __future__ import annotations

import itertools
import math
import re

import numpy as np
import pytest

from pipeline.exceptions import InfeasiblePlanError
from pipeline.planning.infeasible import Infeasibility, Limit
from pipeline.planning.modes import Mode
from pipeline.planning.result import GridPlan, Status, Timings

from .planning_instances import random_problem

TIMINGS = Timings(bottleneck_s=0.25, tie_break_s=0.5, total_s=1.0)


def _valid_path(problem_valid: np.ndarray, rng: np.random.Generator) -> np.ndarray | None:
    """A random (a, b, k) per pose among its valid states; None when a pose has none."""
    rows = []
    for valid in problem_valid:
        states = np.argwhere(valid)
        if states.size == 0:
            return None
        rows.append(states[rng.integers(len(states))])
    return np.array(rows, dtype=np.int64)


@pytest.mark.parametrize("seed", range(60))
def test_from_path_reads_every_field_off_the_problem(seed: int) -> None:
    problem = random_problem(seed, max_poses=6, max_rotations=3, max_branches=3)
    path = _valid_path(problem.valid, np.random.default_rng(seed))
    if path is None:
        pytest.skip("a pose without valid states")
    mode = Mode.varying()
    plan = GridPlan.from_path(problem, mode, path, TIMINGS)
    assert plan.status is Status.OPTIMAL and plan.feasible and plan.explanation is None
    plan.raise_if_infeasible()  # a feasible plan raises nothing
    assert plan.mode is mode and plan.maximise == problem.maximise and plan.timings is TIMINGS
    np.testing.assert_array_equal(plan.path, path)
    values = [problem.values[p, a, b, k] for p, (a, b, k) in enumerate(path)]
    np.testing.assert_array_equal(plan.values, values)
    worst = min(values) if problem.maximise else max(values)
    assert plan.worst_value == worst
    assert plan.bottleneck_pose == values.index(worst)  # the first pose where the worst value is reached
    np.testing.assert_array_equal(plan.tool_rotation_rad, [problem.tool_rotation_rad[a] for a, _, _ in path])
    np.testing.assert_array_equal(plan.parameter_rad, [problem.parameter_rad[b] for _, b, _ in path])
    np.testing.assert_array_equal(plan.q, [problem.q[p, a, b, k] for p, (a, b, k) in enumerate(path)])
    # Motion: circular parameter steps × spacing + tool rotation steps × spacing + the branch change cost.
    n_params = problem.parameter_rad.size
    rotation_spacing = np.diff(problem.tool_rotation_rad)[0] if problem.tool_rotation_rad.size > 1 else 0.0
    motion = 0.0
    for (a0, b0, k0), (a1, b1, k1) in itertools.pairwise(path):
        steps = abs(int(b1) - int(b0)) % n_params
        motion += min(steps, n_params - steps) * 2 * math.pi / n_params
        motion += abs(int(a1) - int(a0)) * rotation_spacing
        motion += problem.branch_change_cost_rad if k1 != k0 else 0.0
    assert plan.total_motion_rad == pytest.approx(motion, rel=1e-12, abs=1e-12)


def test_the_infeasible_plan_is_empty_and_raises_its_explanation() -> None:
    problem = random_problem(3, max_poses=4, joints=5)
    why = Infeasibility(pose_index=2, transition=True, limit=Limit.JOINT_STEP, relaxations=(), reachable_states=4)
    plan = GridPlan.infeasible(problem, Mode.constant(), why, TIMINGS)
    assert plan.status is Status.INFEASIBLE and not plan.feasible and plan.explanation is why
    assert plan.path.shape == (0, 3) and plan.path.dtype == np.int64
    assert plan.values.shape == plan.tool_rotation_rad.shape == plan.parameter_rad.shape == (0,)
    assert plan.q.shape == (0, 5)
    assert math.isnan(plan.worst_value) and math.isnan(plan.total_motion_rad) and plan.bottleneck_pose == -1
    with pytest.raises(InfeasiblePlanError, match=f"^{re.escape(why.describe())}$") as caught:
        plan.raise_if_infeasible()
    assert caught.value.exit_code == 3 and caught.value.pose_index == 2
