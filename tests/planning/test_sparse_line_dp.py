"""The per-target line passes against the dense ones: the same bottleneck, path and motion, bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.bench.dp import synthetic_problem
from pipeline.planning import Mode, PathProblem, dp, solve
from pipeline.planning.dp import plan_valid
from pipeline.planning.line_dp import LinePasses
from pipeline.planning.modes import transition_rule
from pipeline.planning.sparse_line_dp import SparseLinePasses
from tests.planning.test_line_dp import _line_problem


def _both(problem: PathProblem, mode: Mode, targets: np.ndarray) -> None:
    rules = tuple(transition_rule(problem, mode, p) for p in range(1, problem.n_poses))
    sources = plan_valid(problem, mode)
    targets = targets & sources
    dense, sparse = LinePasses(problem, rules, sources, targets), SparseLinePasses(problem, rules, sources, targets)
    bottleneck = dense.bottleneck(None)
    assert sparse.bottleneck(None) == bottleneck
    if bottleneck == -math.inf:
        return
    pose_of = np.repeat(np.arange(problem.n_poses), np.diff(sparse.offsets))
    assert np.array_equal(sparse.masks, dense.masks.reshape(problem.n_poses, -1)[pose_of, sparse.flat])
    path = dense.least_motion_path(bottleneck, None)
    assert np.array_equal(sparse.least_motion_path(bottleneck, None), path)


@pytest.mark.parametrize("share", [0.05, 0.3, 1.0])
@pytest.mark.parametrize("seed", range(16))
def test_the_dense_passes_own_plan(seed: int, share: float) -> None:
    """Random target subsets (the sources unchanged), several windows, limits, segment breaks and modes."""
    rng = np.random.default_rng(seed)
    problem = _line_problem(200 + seed, int(rng.integers(0, 9)), parameters=int(rng.choice([24, 36, 72])), poses=11)
    if problem.allow_branch_change:
        return  # not a line problem
    for mode in (Mode.varying(), Mode.constant(), Mode.fixed(3)):
        _both(problem, mode, rng.random(problem.values.shape) < share)


def test_the_pruned_targets_of_a_synthetic_path() -> None:
    """What the planner hands over: the targets the relaxed optimum keeps, on a bench-like problem."""
    problem = synthetic_problem(60, 1, 72, 4, seed=3, max_parameter_step_deg=15.0, max_joint_step_rad=0.15)
    plan = solve(problem)
    rules = tuple(transition_rule(problem, Mode.varying(), p) for p in range(1, problem.n_poses))
    usable = plan_valid(problem, Mode.varying())
    whole = dp._attempt(problem, Mode.varying(), rules, usable, usable, -math.inf, None, 0.0)
    assert whole is not None
    assert np.array_equal(plan.path, whole.path)
    assert plan.total_motion_rad == whole.total_motion_rad
    from pipeline.planning.relaxed_bounds import RelaxedBounds

    bounds = RelaxedBounds(problem, rules, usable)
    targets = bounds.targets(bounds.upper)
    assert 0 < targets.sum() < 0.5 * usable.sum()
    _both(problem, Mode.varying(), targets)


def test_gathered_states_are_the_blocks_angles() -> None:
    problem = synthetic_problem(40, 3, 36, 8, seed=1)
    rng = np.random.default_rng(0)
    poses, a, b, k = (rng.integers(0, n, 5000) for n in (40, 3, 36, 8))
    block = problem.q_block(0, 40)
    assert np.array_equal(problem.q_states(poses, a, b, k), block[poses, a, b, k])
