"""The compiled line passes (A = 1) against the general passes, the edge-by-edge reference and brute force."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.planning import Mode, PathProblem, line_dp, solve
from pipeline.planning.edgewise import solve_edgewise
from pipeline.planning.modes import Rule, transition_rule

MOTION_TOLERANCE_RAD = 1e-9  # the reference sums the same grid steps in its own order


def _line_problem(seed: int, radius: int, *, parameters: int = 72, poses: int = 9) -> PathProblem:
    """Angles smooth in β so that the joint-step limit cuts through many windows; tied values."""
    rng = np.random.default_rng(seed)
    branches, joints = int(rng.integers(1, 4)), int(rng.integers(2, 8))
    beta = -math.pi + 2 * math.pi * np.arange(parameters) / parameters
    phase = rng.uniform(-math.pi, math.pi, (branches, joints))
    amplitude = rng.uniform(0.1, 1.5, (branches, joints))
    p = np.arange(poses)[:, None, None, None, None]
    q = amplitude * np.sin(beta[None, None, :, None, None] + phase + 0.07 * p)
    shape = q.shape[:4]
    valid = rng.random(shape) < 0.85
    values = rng.integers(0, 5, size=shape).astype(float)
    spacing = 2 * math.pi / parameters
    return PathProblem(
        values=values,
        maximise=bool(seed % 2),
        valid=valid,
        q=q,
        parameter_rad=beta,
        tool_rotation_rad=np.zeros(1),
        max_parameter_step_rad=radius * spacing,
        max_tool_rotation_step_rad=0.0,
        max_joint_step_rad=float(rng.choice([0.15, 0.3, 0.6, math.inf])),
        allow_branch_change=bool(seed % 5 == 0),
        segment_break=rng.random(poses) < 0.15,
        branch_change_cost_rad=0.4,
    )


def _general(monkeypatch: pytest.MonkeyPatch, problem: PathProblem, mode: Mode, **kwargs: object) -> object:
    with monkeypatch.context() as patch:
        patch.setattr(line_dp, "applies", lambda *_: False)
        return solve(problem, mode, **kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize("radius", [0, 1, 3, 7, 8, 15, 16, 31])
@pytest.mark.parametrize("seed", range(6))
def test_the_same_plan_as_the_general_passes(monkeypatch: pytest.MonkeyPatch, seed: int, radius: int) -> None:
    """Bit for bit: path, worst value and motion, for every mode, mask width and a known worst value."""
    problem = _line_problem(seed, radius)
    rules = tuple(transition_rule(problem, Mode.varying(), p) for p in range(1, problem.n_poses))
    assert line_dp.applies(problem, rules) == (not problem.allow_branch_change)
    b = int(np.random.default_rng(seed).integers(problem.state_shape[1]))
    for mode in (Mode.varying(), Mode.constant(), Mode.fixed(b)):
        plan = solve(problem, mode)
        general = _general(monkeypatch, problem, mode)
        assert plan.status == general.status  # type: ignore[attr-defined]
        if not plan.feasible:
            assert plan.explanation == general.explanation  # type: ignore[attr-defined]
            continue
        assert np.array_equal(plan.path, general.path)  # type: ignore[attr-defined]
        assert plan.worst_value == general.worst_value  # type: ignore[attr-defined]
        assert plan.total_motion_rad == general.total_motion_rad  # type: ignore[attr-defined]
        if radius <= 8:  # the reference's time grows with the window
            reference = solve_edgewise(problem, mode)
            assert plan.worst_value == reference.worst_value
            assert abs(plan.total_motion_rad - reference.total_motion_rad) <= MOTION_TOLERANCE_RAD
        bounded = solve(problem, mode, at_least=plan.worst_value)
        assert np.array_equal(bounded.path, plan.path)


@pytest.mark.parametrize("seed", range(24))
def test_restricted_sources_and_targets(monkeypatch: pytest.MonkeyPatch, seed: int) -> None:
    """A restriction removes states as sources and targets alike; a bound only as targets."""
    problem = _line_problem(100 + seed, int(np.random.default_rng(seed).integers(0, 12)), parameters=36, poses=9)
    restrict = np.random.default_rng(seed).random(problem.values.shape) < 0.8
    plan = solve(problem, restrict=restrict)
    general = _general(monkeypatch, problem, Mode.varying(), restrict=restrict)
    assert plan.feasible == general.feasible  # type: ignore[attr-defined]
    if plan.feasible:
        assert np.array_equal(plan.path, general.path)  # type: ignore[attr-defined]
        assert plan.total_motion_rad == general.total_motion_rad  # type: ignore[attr-defined]


def test_edge_masks_against_brute_force() -> None:
    from pipeline.planning import line_kernels

    rng = np.random.default_rng(3)
    layers, parameters, branches, joints, radius, limit = 5, 40, 3, 7, 6, 0.35
    q = np.cumsum(rng.normal(0.0, 0.08, (layers + 1, parameters, branches, joints)), axis=1)
    q[1:] += rng.normal(0.0, 0.05, q[1:].shape)
    source_ok = rng.random((layers, parameters, branches)) < 0.85
    target_ok = rng.random((layers, parameters, branches)) < 0.85
    q[:-1][~source_ok] = np.nan  # whatever a state not taking part holds
    full = np.uint64((1 << (2 * radius + 1)) - 1)
    out = np.zeros((layers, parameters, branches), dtype=np.uint16)
    line_kernels.edge_masks(q, source_ok, target_ok, radius, limit, full, out)
    for m in range(layers):
        for b in range(parameters):
            for k in range(branches):
                if not target_ok[m, b, k]:
                    assert out[m, b, k] == 0
                    continue
                sources = (b + np.arange(-radius, radius + 1)) % parameters
                taking_part = source_ok[m, sources, k]
                steps = np.abs(q[m + 1, b, k] - q[m, sources, k])
                passing = taking_part & (steps <= limit).all(axis=-1)
                expected = sum(1 << d for d in np.flatnonzero(passing))
                assert out[m, b, k] == (full if np.array_equal(passing, taking_part) else expected)


def test_which_rules_take_the_line_passes() -> None:
    problem = _line_problem(0, 3)
    assert line_dp.is_line(problem, Rule(0, 3, False, 0.1))
    assert line_dp.is_line(problem, Rule(0, 31, False, math.inf))  # 63 edges: a 64-bit mask
    assert not line_dp.is_line(problem, Rule(0, 32, False, 0.1))  # 65 edges
    assert not line_dp.is_line(problem, Rule(0, 3, True, 0.1))  # across branches
    small = _line_problem(0, 3, parameters=36)
    assert line_dp.is_line(small, Rule(0, 17, False, 0.1))
    assert not line_dp.is_line(small, Rule(0, 18, False, 0.1))  # the whole circle
