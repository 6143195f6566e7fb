"""Convex refinement on synthetic smooth terms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.planning import Mode, PathProblem, RefineStatus, refine, solve
from pipeline.planning.problem import ANGLE_STEP_TOLERANCE_RAD


class Smooth:
    """Terms c + α·cos(β − φ) + γ·sin(a + ψ) per pose, joint angles smooth in (a, β) and pose."""

    def __init__(self, seed: int, poses: int = 6, terms: int = 3, joints: int = 4, branches: int = 2) -> None:
        rng = np.random.default_rng(seed)
        self.c = rng.uniform(1.0, 2.0, (poses, terms, branches))
        self.alpha = rng.uniform(0.5, 1.0, (poses, terms))
        self.phi = rng.uniform(-math.pi, math.pi, (poses, terms))
        self.gamma = rng.uniform(0.1, 0.4, (poses, terms))
        self.psi = rng.uniform(-1.0, 1.0, (poses, terms))
        self.u = rng.uniform(-1.0, 1.0, (1, joints, branches)) + 0.05 * np.arange(poses)[:, None, None]
        self.v = rng.uniform(0.2, 0.8, joints)
        self.w = rng.uniform(-math.pi, math.pi, (joints, branches))
        self.calls = 0

    def __call__(self, pose, tool, beta, branch):  # type: ignore[no-untyped-def]
        self.calls += 1
        terms = self.c[pose, :, branch] + self.alpha[pose] * np.cos(beta[:, None] - self.phi[pose])
        terms = terms + self.gamma[pose] * np.sin(tool[:, None] + self.psi[pose])
        q = self.u[pose, :, branch] + self.v * np.sin(beta[:, None] + self.w[:, branch].T) + 0.3 * tool[:, None]
        return terms, q, np.ones(pose.size, dtype=bool)


def grid_problem(
    evaluate: Smooth, maximise: bool, rotations: int = 5, parameters: int = 36, **limits: float
) -> PathProblem:
    poses, _, branches = evaluate.c.shape
    beta = -math.pi + 2 * math.pi * np.arange(parameters) / parameters
    tool = np.linspace(-0.4, 0.4, rotations)
    p, a, b, k = (
        g.ravel() for g in np.meshgrid(*map(np.arange, (poses, rotations, parameters, branches)), indexing="ij")
    )
    terms, q, valid = evaluate(p, tool[a], beta[b], k)
    shape = (poses, rotations, parameters, branches)
    settings = {
        "max_parameter_step_rad": math.radians(20),
        "max_tool_rotation_step_rad": 0.2,
        "max_joint_step_rad": 0.5,
    }
    settings.update(limits)
    return PathProblem(
        values=(terms.min(axis=1) if maximise else terms.max(axis=1)).reshape(shape),
        maximise=maximise,
        valid=valid.reshape(shape),
        q=q.reshape(shape + (q.shape[1],)),
        parameter_rad=beta,
        tool_rotation_rad=tool,
        allow_branch_change=False,
        segment_break=np.zeros(poses, dtype=bool),
        **settings,
    )


def _limits_hold(problem: PathProblem, refined) -> bool:  # type: ignore[no-untyped-def]
    """Every limit, on the refined path's true values (angular steps with the documented slack)."""
    d_beta = np.abs(np.angle(np.exp(1j * np.diff(refined.parameter_rad))))
    d_tool = np.abs(np.diff(refined.tool_rotation_rad))
    d_joint = np.abs(np.diff(refined.q, axis=0)).max(axis=1)
    inside = np.all(
        (refined.tool_rotation_rad >= problem.tool_rotation_rad[0] - ANGLE_STEP_TOLERANCE_RAD)
        & (refined.tool_rotation_rad <= problem.tool_rotation_rad[-1] + ANGLE_STEP_TOLERANCE_RAD)
    )
    return bool(
        inside
        and np.all(d_beta <= problem.max_parameter_step_rad + ANGLE_STEP_TOLERANCE_RAD)
        and np.all(d_tool <= problem.max_tool_rotation_step_rad + ANGLE_STEP_TOLERANCE_RAD)
        and np.all(d_joint <= problem.max_joint_step_rad)
    )


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("maximise", [True, False])
@pytest.mark.parametrize("mode", [Mode.varying(), Mode.constant(), Mode.fixed(3)], ids=["varying", "constant", "fixed"])
def test_never_worse_than_the_grid_and_within_limits(seed: int, maximise: bool, mode: Mode) -> None:
    evaluate = Smooth(seed)
    problem = grid_problem(evaluate, maximise)
    plan = solve(problem, mode)
    refined = refine(problem, plan, evaluate)
    sign = 1.0 if maximise else -1.0
    assert refined.status in (RefineStatus.IMPROVED, RefineStatus.NOT_IMPROVED)
    assert sign * refined.worst_value >= sign * plan.worst_value  # never worse, exactly
    assert refined.improvement == pytest.approx(sign * (refined.worst_value - plan.worst_value), abs=1e-12)
    terms, q, _ = evaluate(np.arange(problem.n_poses), refined.tool_rotation_rad, refined.parameter_rad, refined.branch)
    values = terms.min(axis=1) if maximise else terms.max(axis=1)
    assert np.allclose(values, refined.values, rtol=0, atol=1e-12)  # reported values are the true ones
    assert np.allclose(q, refined.q, rtol=0, atol=1e-12)
    assert _limits_hold(problem, refined)
    assert np.array_equal(refined.branch, plan.path[:, 2])
    if mode.kind.value == "constant":
        assert np.ptp(np.unwrap(refined.parameter_rad)) <= 1e-12
    if mode.kind.value == "fixed":
        assert np.all(refined.parameter_rad == problem.parameter_rad[3])


def test_improves_an_off_grid_optimum() -> None:
    evaluate = Smooth(0)
    problem = grid_problem(evaluate, True, parameters=18)  # 20° grid: the optimum lies between grid values
    plan = solve(problem)
    refined = refine(problem, plan, evaluate)
    assert refined.status is RefineStatus.IMPROVED
    assert refined.improvement > 1e-3
    assert refined.accepted_steps >= 1 and refined.iterations >= refined.accepted_steps
    assert refined.solver_s > 0


def test_progress_counts_the_linear_programs() -> None:
    evaluate = Smooth(0)
    problem = grid_problem(evaluate, True, parameters=18)
    calls: list[tuple[int, int]] = []
    refined = refine(problem, solve(problem), evaluate, max_iterations=40, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(k, 40) for k in range(1, refined.iterations + 1)]


class Bowl:
    """One term per pose, −(β − β*_p)² − (a − a*_p)²: the best worst value is 0, off the grid."""

    def __init__(self) -> None:
        self.beta_star = np.array([0.13, 0.31, -0.22])
        self.tool_star = np.array([0.05, -0.11, 0.17])

    def __call__(self, pose, tool, beta, branch):  # type: ignore[no-untyped-def]
        d_beta = np.angle(np.exp(1j * (beta - self.beta_star[pose])))
        terms = -(d_beta**2) - (tool - self.tool_star[pose]) ** 2
        q = np.stack([beta, tool], axis=1)
        return terms[:, None], q, np.ones(pose.size, dtype=bool)


def bowl_problem(
    evaluate: Bowl, *, max_parameter_step_rad: float, max_tool_rotation_step_rad: float, max_joint_step_rad: float
) -> PathProblem:
    """Three poses of ``evaluate`` on a grid of 3 tool rotations × 24 β values, one branch."""
    parameters, rotations = 24, 3
    beta = -math.pi + 2 * math.pi * np.arange(parameters) / parameters
    tool = np.linspace(-0.3, 0.3, rotations)
    p, a, b = (g.ravel() for g in np.meshgrid(np.arange(3), np.arange(rotations), np.arange(parameters), indexing="ij"))
    terms, q, valid = evaluate(p, tool[a], beta[b], np.zeros_like(p))
    return PathProblem(
        values=terms[:, 0].reshape(3, rotations, parameters, 1),
        maximise=True,
        valid=valid.reshape(3, rotations, parameters, 1),
        q=q.reshape(3, rotations, parameters, 1, 2),
        parameter_rad=beta,
        tool_rotation_rad=tool,
        max_parameter_step_rad=max_parameter_step_rad,
        max_tool_rotation_step_rad=max_tool_rotation_step_rad,
        max_joint_step_rad=max_joint_step_rad,
        allow_branch_change=False,
        segment_break=np.zeros(3, dtype=bool),
    )


def test_reaches_a_known_continuous_optimum() -> None:
    evaluate = Bowl()
    problem = bowl_problem(
        evaluate, max_parameter_step_rad=math.inf, max_tool_rotation_step_rad=math.inf, max_joint_step_rad=math.inf
    )
    plan = solve(problem)
    refined = refine(problem, plan, evaluate, max_iterations=60)
    assert plan.worst_value < -1e-2
    assert refined.worst_value >= -1e-6  # the optimum is 0; successive LPs approach it
    assert np.allclose(refined.parameter_rad, evaluate.beta_star, atol=2e-3)


def test_infeasible_plan_is_skipped() -> None:
    evaluate = Smooth(1)
    problem = grid_problem(evaluate, True, max_joint_step_rad=1e-6)
    plan = solve(problem)
    assert not plan.feasible
    refined = refine(problem, plan, evaluate)
    assert refined.status is RefineStatus.SKIPPED
    assert evaluate.calls == 1  # the grid evaluation only


def test_a_plan_invalid_under_evaluate_is_kept_as_is() -> None:
    evaluate = Smooth(2)
    problem = grid_problem(evaluate, True)
    plan = solve(problem)

    def invalid(pose, tool, beta, branch):  # type: ignore[no-untyped-def]
        terms, q, valid = evaluate(pose, tool, beta, branch)
        return terms, q, np.zeros_like(valid)

    refined = refine(problem, plan, invalid)
    assert refined.status is RefineStatus.SKIPPED
    assert refined.worst_value == plan.worst_value


class Unloaded(Smooth):
    """Smooth terms plus one term at +inf everywhere (a joint the wrench does not load)."""

    def __call__(self, pose, tool, beta, branch):  # type: ignore[no-untyped-def]
        terms, q, valid = super().__call__(pose, tool, beta, branch)
        return np.concatenate([terms, np.full((pose.size, 1), np.inf)], axis=1), q, valid


def test_unloaded_terms_are_left_out() -> None:
    evaluate = Unloaded(0)
    problem = grid_problem(evaluate, True, parameters=18)
    plan = solve(problem)
    refined = refine(problem, plan, evaluate)
    assert refined.status is RefineStatus.IMPROVED
    assert refined.statuses == {"Solved": refined.iterations}
    reference = refine(problem, plan, Smooth(0))
    assert refined.worst_value == pytest.approx(reference.worst_value, rel=1e-9)


@pytest.mark.parametrize("poses", [1, 2, 33, 101, 1000])
def test_every_path_length(poses: int) -> None:
    evaluate = Smooth(3, poses=poses)
    problem = grid_problem(evaluate, True, parameters=18)
    plan = solve(problem)
    refined = refine(problem, plan, evaluate, max_iterations=8)
    assert refined.status is RefineStatus.IMPROVED
    assert refined.builds == 1
    assert not refined.rejected.keys() - {"the worst value does not improve", "a limit is broken"}
    assert _limits_hold(problem, refined)


@pytest.mark.slow
def test_ten_thousand_poses() -> None:
    evaluate = Smooth(4, poses=10_000)
    problem = grid_problem(evaluate, True, rotations=3, parameters=18)
    plan = solve(problem)
    refined = refine(problem, plan, evaluate, max_iterations=4)
    assert refined.status is RefineStatus.IMPROVED
    assert _limits_hold(problem, refined)


def test_a_solver_iteration_limit_is_a_rejected_step() -> None:
    evaluate = Smooth(0)
    problem = grid_problem(evaluate, True, parameters=18)
    plan = solve(problem)
    refined = refine(problem, plan, evaluate, max_iterations=3, solver_options={"max_iter": 1})
    assert refined.status is RefineStatus.NOT_IMPROVED
    assert refined.statuses == {"MaxIterations": 3}
    assert refined.rejected == {"linear program MaxIterations": 3}
    assert refined.worst_value == plan.worst_value
