"""The relaxed bounds against an edge-by-edge recursion, and the pruned planner against the unpruned one."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from pipeline.planning import Mode, PathProblem, dp, relaxed_bounds, solve
from pipeline.planning.dp import plan_valid
from pipeline.planning.modes import Rule, transition_rule
from pipeline.planning.relaxed_bounds import RelaxedBounds
from tests.planning.planning_instances import modes_for, random_problem
from tests.planning.test_line_dp import _line_problem


def _allowed(rule: Rule, shape: tuple[int, int, int]) -> np.ndarray:
    """Every (source, target) pair of flat states the rule allows, the joint step ignored."""
    a, b, k = (x.ravel() for x in np.indices(shape))
    parameters = shape[1]
    db = np.abs(b[:, None] - b[None, :]) % parameters
    db = np.minimum(db, parameters - db)
    out: np.ndarray = (
        (np.abs(a[:, None] - a[None, :]) <= rule.tool_radius)
        & (db <= rule.parameter_radius)
        & (rule.branch_any | (k[:, None] == k[None, :]))
    )
    return out


def _reference(problem: PathProblem, mode: Mode) -> tuple[np.ndarray, np.ndarray, float]:
    """F and G per state (float64) and U, by the recursions over explicit pairs."""
    usable = plan_valid(problem, mode)
    sign = 1.0 if problem.maximise else -1.0
    score = np.where(usable, sign * problem.values, -np.inf).reshape(problem.n_poses, -1)
    pairs = [_allowed(transition_rule(problem, mode, p), problem.state_shape) for p in range(1, problem.n_poses)]
    forward, backward = score.copy(), score.copy()
    for p in range(1, problem.n_poses):
        reach = np.where(pairs[p - 1], forward[p - 1][:, None], -np.inf).max(axis=0)
        forward[p] = np.minimum(score[p], reach)
    for p in range(problem.n_poses - 2, -1, -1):
        reach = np.where(pairs[p], backward[p + 1][None, :], -np.inf).max(axis=1)
        backward[p] = np.minimum(score[p], reach)
    shape = problem.values.shape
    return forward.reshape(shape), backward.reshape(shape), float(forward[-1].max())


def _check(problem: PathProblem, mode: Mode) -> None:
    """U and the sample of F exact, and the targets of thresholds at, between and below the states' values."""
    forward, backward, upper = _reference(problem, mode)
    bounds = _bounds(problem, mode)
    assert bounds.upper == upper
    assert np.array_equal(bounds.sample, forward.reshape(-1)[:: bounds.stride])
    usable = plan_valid(problem, mode)
    finite = np.unique(backward[np.isfinite(backward)])
    for threshold in [*finite[-4:], *(finite[-4:] - 1e-9), -math.inf]:
        expected = usable & (forward >= threshold) & (backward >= threshold) & np.isfinite(forward + backward)
        assert np.array_equal(bounds.targets(float(threshold)), expected), threshold


def _bounds(problem: PathProblem, mode: Mode) -> RelaxedBounds:
    rules = tuple(transition_rule(problem, mode, p) for p in range(1, problem.n_poses))
    return RelaxedBounds(problem, rules, plan_valid(problem, mode))


@pytest.mark.parametrize("seed", range(60))
def test_bounds_match_the_recursions_over_explicit_pairs(seed: int) -> None:
    """The targets are the states whose F and G reach the threshold."""
    problem = random_problem(seed, max_poses=6, max_rotations=3, max_parameters=7, max_branches=3)
    problem.values[problem.valid] += np.random.default_rng(seed).uniform(-0.3, 0.3, int(problem.valid.sum()))
    for mode in modes_for(problem, seed):
        _check(problem, mode)


@pytest.mark.parametrize("seed", range(12))
def test_line_runs_match_the_recursions_over_explicit_pairs(seed: int) -> None:
    """The compiled line step, over runs of poses and segment breaks."""
    problem = _line_problem(seed, int(np.random.default_rng(seed).integers(0, 9)), parameters=24, poses=11)
    problem.values[...] += np.random.default_rng(seed).uniform(-0.3, 0.3, problem.values.shape)
    for mode in (Mode.varying(), Mode.constant()):
        _check(problem, mode)


@pytest.mark.parametrize("seed", range(8))
def test_the_sample_takes_every_strided_state(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """With strides of 2–6 states, across line runs and general steps alike."""
    if seed % 2:
        problem = random_problem(seed, max_poses=6, max_rotations=3, max_parameters=7, max_branches=3)
    else:
        problem = _line_problem(seed, int(np.random.default_rng(seed).integers(0, 9)), parameters=24, poses=11)
    monkeypatch.setattr(relaxed_bounds, "_SAMPLE", max(1, problem.values.size // (2 + seed % 5)))
    for mode in modes_for(problem, seed) if seed % 2 else (Mode.varying(), Mode.constant()):
        forward, _, _ = _reference(problem, mode)
        bounds = _bounds(problem, mode)
        assert bounds.stride > 1 or problem.values.size < 4
        assert np.array_equal(bounds.sample, forward.reshape(-1)[:: bounds.stride])


def test_no_plan_beats_the_relaxed_optimum_and_thresholds_descend() -> None:
    for seed in range(40):
        problem = random_problem(seed, max_poses=6, max_rotations=3, max_branches=3)
        bounds = _bounds(problem, Mode.varying())
        plan = solve(problem)
        if not plan.feasible:
            continue
        score = plan.worst_value if problem.maximise else -plan.worst_value
        assert score <= bounds.upper
        levels = bounds.thresholds(-math.inf)
        assert levels[0] == bounds.upper and levels[-1] == -math.inf
        assert all(x > y for x, y in itertools.pairwise(levels))
        assert bounds.targets(bounds.upper).sum() <= bounds.targets(-math.inf).sum()


def _unpruned(problem: PathProblem, mode: Mode) -> object:
    """The plan with every usable state a target (one attempt, no threshold)."""
    rules = tuple(transition_rule(problem, mode, p) for p in range(1, problem.n_poses))
    usable = plan_valid(problem, mode)
    return dp._attempt(problem, mode, rules, usable, usable, -math.inf, None, 0.0)


@pytest.mark.parametrize("seed", range(80))
def test_pruning_leaves_the_plan_unchanged(seed: int) -> None:
    """Bit for bit (path, worst value, motion), general and line passes, every mode."""
    if seed % 2:
        problem = random_problem(seed, max_poses=7, max_rotations=3, max_parameters=9, max_branches=3)
        problem.values[problem.valid] += np.random.default_rng(seed).integers(0, 3, int(problem.valid.sum()))
    else:
        problem = _line_problem(seed, int(np.random.default_rng(seed).integers(0, 6)), parameters=30, poses=12)
    pruned_somewhere = False
    for mode in modes_for(problem, seed) if seed % 2 else (Mode.varying(), Mode.constant()):
        plan, whole = solve(problem, mode), _unpruned(problem, mode)
        if whole is None:
            assert not plan.feasible
            continue
        assert np.array_equal(plan.path, whole.path)  # type: ignore[attr-defined]
        assert plan.worst_value == whole.worst_value  # type: ignore[attr-defined]
        assert plan.total_motion_rad == whole.total_motion_rad  # type: ignore[attr-defined]
        bounds = _bounds(problem, mode)
        pruned_somewhere |= bool(bounds.targets(bounds.upper).sum() < plan_valid(problem, mode).sum())
    assert pruned_somewhere or seed % 2
