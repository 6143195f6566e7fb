"""The joint-step screening of a few targets, each window alone, gives every target the whole-grid
screening's verdict, row codes and bits (float32 screening, float64 edges at and beside the limit),
with the chunk's angles given or solved, under every kind of rule; plans built on it are the same."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.planning import Mode, PathProblem, solve, target_screen, target_steps
from pipeline.planning.modes import Rule, transition_rule
from pipeline.planning.transitions import JointStepLayer, classify, resolves_alone
from pipeline.planning.window_edges import WindowEdges

from .planning_instances import modes_for, random_problem


def _lattice_problem(seed: int) -> PathProblem:
    """Joint angles on a lattice of half the joint-step limit, some nudged by ±1e-9 rad or about the float32
    screening's margin: steps at, just inside and just beyond the limit and its float32 thresholds."""
    rng = np.random.default_rng(seed)
    limit = float(rng.choice([0.5, 0.1, 0.3]))
    shape = (4, int(rng.integers(1, 5)), int(rng.integers(3, 10)), int(rng.integers(1, 4)))
    q = rng.integers(-3, 4, size=shape + (7,)) * (limit / 2)
    margin = 5.0 * 1.5 * limit * 2.0**-24  # about the float32 screening's margin (transitions.screening_margin)
    q += rng.choice([0.0, 0.0, 1e-9, -1e-9, margin, -margin, margin / 2, -margin / 2], size=q.shape)
    q += rng.uniform(-0.5, 0.5, size=q.shape) * margin * (rng.random(q.shape) < 0.6)
    spacing = 2 * math.pi / shape[2]
    return PathProblem(
        values=rng.integers(0, 3, size=shape).astype(float),
        maximise=True,
        valid=rng.random(shape) < 0.85,
        q=q,
        parameter_rad=-math.pi + spacing * np.arange(shape[2]),
        tool_rotation_rad=np.linspace(0.0, 0.5, shape[1]),
        max_parameter_step_rad=spacing * float(rng.integers(0, 3)) if seed % 4 else math.inf,
        max_tool_rotation_step_rad=float(rng.choice([0.0, 0.2, 0.5])),
        max_joint_step_rad=limit,
        allow_branch_change=bool(seed % 2),
        segment_break=np.zeros(shape[0], dtype=bool),
    )


def _crossover(monkeypatch: pytest.MonkeyPatch, value: float) -> None:
    """Every chunk screened on the whole grid (0) or its targets alone (inf)."""
    monkeypatch.setattr(target_screen, "CROSSOVER_ENTRIES_PER_STATE", value)
    monkeypatch.setattr(target_screen, "CROSSOVER_ENTRIES_PER_STATE_SOLVED", value)


def _same(alone: JointStepLayer, whole: JointStepLayer) -> None:
    np.testing.assert_array_equal(alone.mixed, whole.mixed)
    np.testing.assert_array_equal(alone.packed, whole.packed)
    np.testing.assert_array_equal(alone.codes, whole.codes)
    assert (alone.all_ok is None) == (whole.all_ok is None)
    if whole.all_ok is not None:
        np.testing.assert_array_equal(alone.all_ok, whole.all_ok)
    assert alone.source_ok is not None and whole.source_ok is not None
    np.testing.assert_array_equal(alone.source_ok, whole.source_ok)


def _compare(problem: PathProblem, rule: Rule, rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every chunk of the problem's poses under ``rule``, targets a random share of the valid states."""
    edges = WindowEdges(problem, rule)
    ok = problem.valid
    share = float(rng.choice([0.05, 0.3, 1.0]))
    targets_ok = ok[1:] & (rng.random(ok[1:].shape) < share)
    q = np.asarray(problem.q)
    _crossover(monkeypatch, 0.0)
    assert not resolves_alone(problem, targets_ok, edges, angles_given=True)
    whole = classify(problem, 1, ok, rule, edges, None, targets_ok)
    _crossover(monkeypatch, math.inf)
    assert resolves_alone(problem, targets_ok, edges, angles_given=False)
    for angles in (None, q):
        alone = classify(problem, 1, ok, rule, edges, angles, targets_ok)
        assert len(alone) == len(whole) == problem.n_poses - 1
        for a, w in zip(alone, whole, strict=True):
            _same(a, w)


@pytest.mark.parametrize("seed", range(40))
def test_targets_screened_alone_get_the_whole_grid_verdicts(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """Random rules: tool windows from none to the whole grid, parameter windows up to the circle, one branch or any."""
    rng = np.random.default_rng(seed)
    problem = random_problem(seed, max_poses=2 + seed % 3, max_rotations=5, max_parameters=12, max_branches=3, joints=7)
    while problem.n_poses < 2:
        problem = random_problem(int(rng.integers(1 << 30)), max_rotations=5, max_parameters=12, joints=7)
    rotations, parameters, _ = problem.state_shape
    for _ in range(4):
        rule = Rule(
            int(rng.integers(0, rotations)),
            int(rng.integers(0, parameters // 2 + 2)),
            bool(rng.integers(2)),
            float(rng.choice([0.3, 0.6, 1.0, 1.4])),
        )
        _compare(problem, rule, rng, monkeypatch)


@pytest.mark.parametrize("seed", range(60))
def test_targets_screened_alone_at_and_beside_the_limit(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    problem = _lattice_problem(seed)
    rng = np.random.default_rng(seed)
    _compare(problem, transition_rule(problem, Mode.varying(), 1), rng, monkeypatch)


def test_the_lattice_problems_have_every_verdict(monkeypatch: pytest.MonkeyPatch) -> None:
    """The cases above meet mixed targets, whole and empty rows, and pairs that pass wholly or not at all."""
    _crossover(monkeypatch, math.inf)
    codes, pairs = set(), set()
    for seed in range(40):
        problem = _lattice_problem(seed)
        rule = transition_rule(problem, Mode.varying(), 1)
        for layer in classify(problem, 1, problem.valid, rule, WindowEdges(problem, rule), None, problem.valid[1:]):
            codes.update(np.unique(layer.codes).tolist())
            if layer.all_ok is not None:
                pairs.update(np.unique(layer.all_ok).tolist())
    assert codes == {0, 1, 2}
    assert pairs == {False, True}


@pytest.mark.parametrize("seed", range(30))
def test_plans_on_targets_alone_are_the_whole_grid_plans(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every mode, with and without a known worst value: the same path, worst value and motion, ties included."""
    problem = random_problem(seed, max_poses=6, max_rotations=4, max_parameters=10, max_branches=3, joints=7)
    for mode in modes_for(problem, seed):
        plans = []
        for crossover in (0.0, math.inf):
            _crossover(monkeypatch, crossover)
            monkeypatch.setattr(target_steps, "CROSSOVER_ENTRIES_PER_STATE", crossover)
            whole = solve(problem, mode)
            bounded = solve(problem, mode, at_least=whole.worst_value) if whole.feasible else whole
            plans.append((whole, bounded))
        for dense, alone in zip(plans[0], plans[1], strict=True):
            assert dense.feasible == alone.feasible
            if dense.feasible:
                assert np.array_equal(dense.path, alone.path)
                assert dense.worst_value == alone.worst_value
                assert dense.total_motion_rad == alone.total_motion_rad
