"""The recursions' steps at a few targets give, at every target, the whole-grid steps' values bit for bit
(ties, caps and the least motion's rounding included), under every kind of rule."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.planning import Mode, target_steps
from pipeline.planning.modes import transition_rule
from pipeline.planning.steps import best_predecessor, least_motion
from pipeline.planning.transitions import classify
from pipeline.planning.window_edges import WindowEdges

from .planning_instances import random_problem


def _both(monkeypatch: pytest.MonkeyPatch, step, *args, **kwargs) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[no-untyped-def]
    """The step's result on the whole grid and at the targets only."""
    monkeypatch.setattr(target_steps, "CROSSOVER_ENTRIES_PER_STATE", 0.0)
    dense = step(*args, **kwargs)
    monkeypatch.setattr(target_steps, "CROSSOVER_ENTRIES_PER_STATE", np.inf)
    sparse = step(*args, **kwargs)
    return np.asarray(dense).reshape(-1), np.asarray(sparse).reshape(-1)


@pytest.mark.parametrize("seed", range(60))
def test_steps_at_few_targets_equal_the_whole_grid_steps(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    problem = random_problem(seed, max_rotations=5, max_parameters=12, max_branches=3, joints=7)
    rng = np.random.default_rng(seed)
    states = problem.n_states
    for mode in (Mode.varying(), Mode.constant(), Mode.varying(tool_rotation_index=0)):
        for pose in range(1, problem.n_poses):
            rule = transition_rule(problem, mode, pose)
            edges = WindowEdges(problem, rule)
            sources = problem.valid[pose - 1 : pose + 1]
            targets_ok = sources[1] & (rng.random(sources[1].shape) < rng.choice([0.1, 0.5, 1.0]))
            (layer,) = classify(problem, pose, sources, rule, edges, targets_ok=targets_ok[None])
            ok = sources[0].reshape(-1)
            # Previous values with ties; motions with rounding that depends on the order of the sums.
            ties = rng.integers(0, 3, states).astype(float)
            best_previous = np.append(np.where(ok, ties, -np.inf), -np.inf)
            motion_previous = np.append(
                np.where(ok, rng.uniform(0.0, 3.0, states) * rng.choice([0.1, 3.0, 30.0]), np.inf), np.inf
            )
            cap = np.where(targets_ok, rng.integers(0, 4, targets_ok.shape).astype(float), -np.inf)
            targets = np.flatnonzero(targets_ok)
            dense, sparse = _both(monkeypatch, best_predecessor, best_previous, rule, layer, edges, cap=cap)
            np.testing.assert_array_equal(sparse[targets], dense[targets])
            assert np.all(sparse[~targets_ok.reshape(-1)] == -np.inf)
            needed = targets_ok & (rng.random(targets_ok.shape) < 0.7)
            dense, sparse = _both(monkeypatch, least_motion, motion_previous, rule, layer, edges, needed)
            chosen = needed.reshape(-1)
            np.testing.assert_array_equal(sparse[chosen], dense[chosen])
            assert np.all(sparse[~chosen] == np.inf)


def test_few_targets_take_the_targets_own_windows() -> None:
    problem = random_problem(3, max_rotations=5, max_parameters=12, max_branches=3)
    edges = WindowEdges(problem, transition_rule(problem, Mode.varying(), 1))
    assert target_steps.few(0, edges)
    assert not target_steps.few(problem.n_states, edges)
