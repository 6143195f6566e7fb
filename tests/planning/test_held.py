"""Held modes planned as restrictions of the grid agree with the planner on the whole grid."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.planning import Mode, PathProblem, held, solve
from pipeline.planning.dp import first_unreached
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


@pytest.mark.parametrize("seed", range(200))
def test_column_sweep_finds_the_first_unreached_pose_of_the_column_problem(
    seed: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    problem = random_problem(seed, max_poses=8, max_rotations=3, max_parameters=5, max_branches=3)
    rotations, parameters, branches = problem.state_shape
    rng = np.random.default_rng(seed)
    rotation = int(rng.integers(rotations))
    columns_b, columns_k = np.repeat(np.arange(parameters), branches), np.tile(np.arange(branches), parameters)
    if seed % 2:
        monkeypatch.setattr(held, "_COLUMN_STATES_PER_CHUNK", 1)  # one pose per chunk
    restricted = held._columns(problem, problem.valid, columns_b, columns_k, rotation)
    try:
        expected_pose, expected = first_unreached(restricted, Mode.constant())
    except ValueError:
        with pytest.raises(ValueError, match="every pose is reached"):
            held._first_unreached_column(problem, rotation, columns_b, columns_k, None)
        return
    pose, reached = held._first_unreached_column(problem, rotation, columns_b, columns_k, None)
    assert pose == expected_pose
    if expected is None:
        assert reached is None
    else:
        assert reached is not None and np.array_equal(reached, expected[0, 0])


def test_column_sweep_decides_steps_at_the_limit_in_float64() -> None:
    q = np.zeros((3, 1, 2, 1, 1))
    q[1, 0, 0, 0, 0] = 0.1  # exactly the limit: reached
    q[1, 0, 1, 0, 0] = np.nextafter(0.1, 1.0)  # just beyond: not reached
    q[2, 0, 0, 0, 0] = 0.3
    problem = PathProblem(
        values=np.ones((3, 1, 2, 1)),
        maximise=True,
        valid=np.ones((3, 1, 2, 1), dtype=bool),
        q=q,
        parameter_rad=np.array([-np.pi, 0.0]),
        tool_rotation_rad=np.zeros(1),
        max_parameter_step_rad=0.0,
        max_tool_rotation_step_rad=0.0,
        max_joint_step_rad=0.1,
        allow_branch_change=False,
        segment_break=np.zeros(3, dtype=bool),
    )
    pose, reached = held._first_unreached_column(problem, 0, np.array([0, 1]), np.array([0, 0]), None)
    assert pose == 2 and reached is not None and reached.tolist() == [True, False]
    assert first_unreached(problem, Mode.constant())[0] == 2


@pytest.mark.parametrize("seed", range(120))
def test_a_known_worst_value_leaves_the_held_plan_unchanged(seed: int) -> None:
    """States below the standard scenario's worst value are left out: the same plan, ties included."""
    problem = random_problem(seed, max_poses=6, max_rotations=3, max_branches=3)
    rng = np.random.default_rng(seed)
    fixed = Mode.fixed(int(rng.integers(problem.state_shape[1])), int(rng.integers(problem.state_shape[0])))
    within = solve(problem, fixed)
    if not within.feasible:
        return
    for mode in (Mode.constant(), Mode.fixed(fixed.parameter_index)):
        whole = solve_held(problem, mode)
        bounded = solve_held(problem, mode, at_least=within.worst_value)
        assert whole is not None and bounded is not None
        assert np.array_equal(bounded.path, whole.path)
        assert bounded.total_motion_rad == whole.total_motion_rad
    beyond = within.worst_value + (10.0 if problem.maximise else -10.0)  # no plan reaches it: checked again
    again = solve_held(problem, Mode.constant(), at_least=beyond)
    assert again is not None and np.array_equal(again.path, solve_held(problem, Mode.constant()).path)


@pytest.mark.parametrize("failing", [0, 1, 2, 5, 11, 12])
def test_joint_steps_are_checked_in_the_answer_s_order_until_a_column_meets_them(failing: int) -> None:
    """The ``failing`` best columns jump beyond the joint-step limit: the next one is the plan (none when
    every column jumps), as on the whole grid."""
    poses, parameters, branches = 5, 6, 2
    rng = np.random.default_rng(failing)
    columns = parameters * branches
    worst = rng.permutation(columns).astype(float)  # distinct worst values per column
    values = np.broadcast_to(worst.reshape(1, 1, parameters, branches) + 1.0, (poses, 1, parameters, branches)).copy()
    values[2, 0] = worst.reshape(parameters, branches)  # each column's worst at pose 2
    q = np.zeros((poses, 1, parameters, branches, 3))
    best_first = np.argsort(-worst, kind="stable")
    jumping = np.zeros(columns, dtype=bool)
    jumping[best_first[:failing]] = True
    q[3, 0, ..., 1] = np.where(jumping, 0.5, 0.05).reshape(parameters, branches)
    problem = PathProblem(
        values=values,
        maximise=True,
        valid=np.ones(values.shape, dtype=bool),
        q=q,
        parameter_rad=-np.pi + 2 * np.pi * np.arange(parameters) / parameters,
        tool_rotation_rad=np.zeros(1),
        max_parameter_step_rad=0.0,
        max_tool_rotation_step_rad=0.0,
        max_joint_step_rad=0.1,
        allow_branch_change=False,
        segment_break=np.zeros(poses, dtype=bool),
    )
    plan = solve_held(problem, Mode.constant())
    whole = solve(problem, Mode.constant())
    if failing == columns:
        assert plan is None and not whole.feasible
        return
    assert plan is not None and np.array_equal(plan.path, whole.path)
    expected = best_first[failing]
    assert (plan.path[0, 1], plan.path[0, 2]) == divmod(int(expected), branches)
