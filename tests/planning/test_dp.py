"""The grid planner against exhaustive enumeration and against the edge-by-edge reference."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from pipeline.planning import Mode, PathProblem, Status, solve
from pipeline.planning.edgewise import solve_edgewise

from .planning_instances import modes_for, random_problem
from .planning_oracle import enumerate_paths, path_is_allowed

MOTION_TOLERANCE_RAD = 1e-9  # sums of the same grid steps in a different order


@pytest.mark.parametrize("seed", range(120))
def test_matches_exhaustive_enumeration(seed: int) -> None:
    problem = random_problem(seed)
    for mode in modes_for(problem, seed):
        paths = enumerate_paths(problem, mode)
        plan = solve(problem, mode)
        if paths.worst.size == 0:
            assert plan.status is Status.INFEASIBLE
            assert plan.explanation is not None
            continue
        best = paths.worst.max() if problem.maximise else paths.worst.min()
        assert plan.status is Status.OPTIMAL
        assert plan.worst_value == best  # exact: both are grid values
        least = paths.motion[paths.worst == best].min()
        assert abs(plan.total_motion_rad - least) <= MOTION_TOLERANCE_RAD
        assert path_is_allowed(problem, mode, plan.path)
        assert np.array_equal(plan.values, problem.values[np.arange(problem.n_poses), *plan.path.T])


@pytest.mark.parametrize("seed", range(40))
def test_restrict_acts_as_a_constraint_mask(seed: int) -> None:
    problem = random_problem(seed)
    restrict = np.random.default_rng(1000 + seed).random(problem.values.shape) < 0.7
    paths = enumerate_paths(problem, Mode.varying(), restrict)
    plan = solve(problem, Mode.varying(), restrict=restrict)
    if paths.worst.size == 0:
        assert not plan.feasible
        return
    best = paths.worst.max() if problem.maximise else paths.worst.min()
    assert plan.worst_value == best
    assert restrict[np.arange(problem.n_poses), *plan.path.T].all()


@pytest.mark.parametrize("seed", range(12))
def test_matches_edgewise_reference_on_larger_instances(seed: int) -> None:
    """Many mixed windows: q varies smoothly with β, the joint limit cuts through windows."""
    rng = np.random.default_rng(seed)
    poses, rotations, parameters, branches, joints = 12, 3, 36, 3, 4
    beta = -math.pi + 2 * math.pi * np.arange(parameters) / parameters
    tool = np.linspace(-0.2, 0.2, rotations)
    phase = rng.uniform(-math.pi, math.pi, (branches, joints))
    amplitude = rng.uniform(0.2, 1.5, (branches, joints))
    p = np.arange(poses)[:, None, None, None, None]
    q = amplitude * np.sin(beta[None, None, :, None, None] + phase + 0.05 * p) + 0.5 * tool[None, :, None, None, None]
    valid = rng.random(q.shape[:4]) < 0.9
    problem = PathProblem(
        values=rng.normal(size=q.shape[:4]).round(1),
        maximise=bool(seed % 2),
        valid=valid,
        q=q,
        parameter_rad=beta,
        tool_rotation_rad=tool,
        max_parameter_step_rad=math.radians(30),
        max_tool_rotation_step_rad=0.2,
        max_joint_step_rad=0.3,
        allow_branch_change=bool(seed % 3 == 0),
        segment_break=np.arange(poses) == 6,
        branch_change_cost_rad=0.7,
    )
    plans = {}
    for mode in (Mode.varying(), Mode.constant()):
        plan = plans[mode] = solve(problem, mode)
        reference = solve_edgewise(problem, mode)
        assert plan.feasible == reference.feasible
        if plan.feasible:
            assert plan.worst_value == reference.worst_value
            assert abs(plan.total_motion_rad - reference.total_motion_rad) <= MOTION_TOLERANCE_RAD
    if plans[Mode.constant()].feasible:  # the best constant's worst value leaves the plan as it is
        bounded = solve(problem, Mode.varying(), at_least=plans[Mode.constant()].worst_value)
        assert np.array_equal(bounded.path, plans[Mode.varying()].path)
        assert bounded.total_motion_rad == plans[Mode.varying()].total_motion_rad


def test_joint_steps_at_the_limit_are_decided_in_float64() -> None:
    """Steps equal to the limit, and one float64 ulp either side, that float32 cannot tell apart."""
    limit = 0.1
    outcomes = []
    for source, target in ((0.0, limit), (0.0, np.nextafter(limit, 0.0)), (0.0, np.nextafter(limit, 1.0)), (0.3, 0.4)):
        q = np.zeros((2, 1, 4, 1, 2))
        q[0, 0, :, 0, 0] = source
        q[1, 0, :, 0, 0] = target
        values = np.array([[[[1.0], [1.0], [1.0], [1.0]]], [[[2.0], [5.0], [3.0], [4.0]]]])
        problem = PathProblem(
            values=values,
            maximise=True,
            valid=np.ones(values.shape, dtype=bool),
            q=q,
            parameter_rad=-math.pi + math.pi / 2 * np.arange(4),
            tool_rotation_rad=np.zeros(1),
            max_parameter_step_rad=math.pi / 2,
            max_tool_rotation_step_rad=0.0,
            max_joint_step_rad=limit,
            allow_branch_change=False,
            segment_break=np.zeros(2, dtype=bool),
        )
        plan = solve(problem)
        passes = abs(target - source) <= limit  # the definition, in float64
        assert plan.feasible == passes
        assert solve_edgewise(problem).feasible == passes
        outcomes.append(passes)
    assert outcomes == [True, True, False, False]  # 0.4 − 0.3 rounds above 0.1


def test_single_pose_picks_the_lowest_index_among_the_best() -> None:
    values = np.array([[[[1.0, 3.0], [3.0, 2.0]]]])
    problem = PathProblem(
        values=values,
        maximise=True,
        valid=np.ones(values.shape, dtype=bool),
        q=np.zeros(values.shape + (7,)),
        parameter_rad=np.array([-math.pi, 0.0]),
        tool_rotation_rad=np.zeros(1),
        max_parameter_step_rad=0.0,
        max_tool_rotation_step_rad=0.0,
        max_joint_step_rad=math.inf,
        allow_branch_change=False,
        segment_break=np.zeros(1, dtype=bool),
    )
    plan = solve(problem)
    assert plan.path.tolist() == [[0, 0, 1]]
    assert plan.worst_value == 3.0
    assert plan.total_motion_rad == 0.0


def test_minimised_index_minimises_the_worst_value() -> None:
    """Seed 002: the min over the path of the max condition number, on a hand-made case."""
    values = np.array([[[[5.0], [2.0], [9.0]]], [[[1.0], [7.0], [3.0]]]])  # (P=2, A=1, B=3, K=1)
    problem = PathProblem(
        values=values,
        maximise=False,
        valid=np.ones(values.shape, dtype=bool),
        q=np.zeros(values.shape + (7,)),
        parameter_rad=-math.pi + 2 * math.pi / 3 * np.arange(3),
        tool_rotation_rad=np.zeros(1),
        max_parameter_step_rad=2 * math.pi / 3,
        max_tool_rotation_step_rad=0.0,
        max_joint_step_rad=math.inf,
        allow_branch_change=False,
        segment_break=np.zeros(2, dtype=bool),
    )
    assert solve(problem).worst_value == 2.0  # b = 1 then b = 0: max(2, 1)
    assert solve(problem, Mode.constant()).worst_value == 5.0  # min over b of max(5, 1), (2, 7), (9, 3)
    assert solve(problem, Mode.fixed(2)).worst_value == 9.0


@pytest.mark.parametrize("garbage", [1e300, math.inf, math.nan, -7.0])
def test_whatever_invalid_states_hold_is_ignored(garbage: float) -> None:
    problem = random_problem(3, max_poses=4, max_parameters=6)
    q = problem.q.copy()
    q[~problem.valid] = garbage
    values = problem.values.copy()
    values[~problem.valid] = garbage
    dirty = PathProblem(
        **{
            **{
                f: getattr(problem, f)
                for f in (
                    "maximise",
                    "valid",
                    "parameter_rad",
                    "tool_rotation_rad",
                    "max_parameter_step_rad",
                    "max_tool_rotation_step_rad",
                    "max_joint_step_rad",
                    "allow_branch_change",
                    "segment_break",
                    "branch_change_cost_rad",
                )
            },
            "q": q,
            "values": values,
        }
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        plan = solve(dirty)
    reference = solve(problem)
    assert plan.feasible == reference.feasible
    assert np.array_equal(plan.path, reference.path)


def test_an_unreached_pose_ends_the_bottleneck_pass(monkeypatch: pytest.MonkeyPatch) -> None:
    # Nothing is reached after a pose with no valid state, so later transitions are not
    # classified; the explanation names that pose as on the whole pass.
    import dataclasses

    from pipeline.planning import dp

    for seed in range(40):
        problem = random_problem(seed, max_poses=1)
        if problem.valid.any():
            break
    poses = 60
    valid = np.repeat(problem.valid, poses, axis=0)
    valid[3] = False
    long = dataclasses.replace(
        problem,
        values=np.repeat(problem.values, poses, axis=0),
        valid=valid,
        q=np.repeat(np.asarray(problem.q), poses, axis=0),
        segment_break=np.zeros(poses, dtype=bool),
        max_joint_step_rad=1.0,
    )
    classified: list[int] = []
    classify = dp.classify

    def counting(problem: PathProblem, pose: int, *args: object) -> list[object]:
        classified.append(pose)
        return classify(problem, pose, *args)  # type: ignore[arg-type]

    monkeypatch.setattr(dp, "classify", counting)
    monkeypatch.setattr(dp, "_CLASSIFY_ELEMENTS", 1)  # one transition per chunk
    plan = solve(long)
    assert plan.status is Status.INFEASIBLE and plan.explanation is not None
    assert plan.explanation.pose_index == 3 and not plan.explanation.transition
    assert max(classified) <= 3


@pytest.mark.parametrize("seed", range(150))
def test_a_known_worst_value_leaves_the_plan_unchanged(seed: int) -> None:
    """States below a contained mode's worst value are left out of both passes: the same plan, ties
    included; a value no plan reaches is dropped and the problem solved again."""
    problem = random_problem(seed, max_poses=6, max_rotations=3, max_branches=3)
    for outer in modes_for(problem, seed):
        for inner in modes_for(problem, seed):
            if inner == outer or not outer.includes(inner):
                continue
            within = solve(problem, inner)
            if not within.feasible:
                continue
            whole = solve(problem, outer)
            bounded = solve(problem, outer, at_least=within.worst_value)
            assert np.array_equal(bounded.path, whole.path)
            assert bounded.worst_value == whole.worst_value
            assert bounded.total_motion_rad == whole.total_motion_rad
            beyond = whole.worst_value + (1.0 if problem.maximise else -1.0)
            assert np.array_equal(solve(problem, outer, at_least=beyond).path, whole.path)
