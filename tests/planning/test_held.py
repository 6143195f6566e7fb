"""Held modes planned as restrictions of the grid agree with the planner on the whole grid."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.planning import Mode, solve
from pipeline.planning.held import _column_angles, explain_held, solve_held

from .planning_instances import modes_for, random_problem


@pytest.mark.parametrize("seed", range(150))
def test_held_modes_equal_the_whole_grid_plan(seed: int) -> None:
    problem = random_problem(seed, max_poses=6, max_rotations=3, max_branches=3)
    for mode in modes_for(problem, seed):
        if not mode.holds_parameter:
            continue
        whole = solve(problem, mode)
        held = solve_held(problem, mode)
        if held is None:
            assert not whole.feasible
            # explained on the restriction as on the whole grid: the same pose, limit and relaxations
            assert explain_held(problem, mode).explanation == whole.explanation
            continue
        assert whole.feasible
        assert np.array_equal(held.path, whole.path)  # ties broken the same way
        assert held.worst_value == whole.worst_value
        assert held.total_motion_rad == whole.total_motion_rad


def test_varying_mode_is_refused() -> None:
    with pytest.raises(ValueError, match="constant and fixed modes only"):
        solve_held(random_problem(0), Mode.varying())
    with pytest.raises(ValueError, match="constant and fixed modes only"):
        explain_held(random_problem(0), Mode.varying())


def test_progress_reports_every_pose() -> None:
    problem = random_problem(3, max_poses=6)
    seen: dict[str, list[tuple[int, int]]] = {}

    def stages(name: str):  # type: ignore[no-untyped-def]
        return lambda done, total: seen.setdefault(name, []).append((done, total))

    solve(problem, progress=stages)
    if solve(problem).feasible:
        assert seen["bottleneck pass"][-1] == (problem.n_poses, problem.n_poses)
        assert seen["least-motion pass"][-1][0] == seen["least-motion pass"][-1][1]


@pytest.mark.parametrize("seed", range(5))
def test_column_angles_state_by_state_equal_the_whole_pose_block(seed: int) -> None:
    problem = random_problem(seed, max_poses=6, max_rotations=3, max_branches=3)
    parameters, branches = problem.state_shape[1:]
    rng = np.random.default_rng(seed)
    b = rng.integers(parameters, size=max(1, parameters - 1))  # fewer columns than parameters: state by state
    k = rng.integers(branches, size=b.size)
    rotation = problem.state_shape[0] - 1
    expected = problem.q_block(0, problem.n_poses, rotation)[:, 0][:, b, k]
    np.testing.assert_array_equal(_column_angles(problem, 0, problem.n_poses, rotation, b, k), expected)
    wide_b, wide_k = np.repeat(np.arange(parameters), 2), np.tile([0, branches - 1], parameters)  # ≥ parameters
    np.testing.assert_array_equal(
        _column_angles(problem, 1, problem.n_poses, rotation, wide_b, wide_k),
        problem.q_block(1, problem.n_poses, rotation)[:, 0][:, wide_b, wide_k],
    )
