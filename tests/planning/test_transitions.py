"""Joint-step layers: the float32 screening with its margin decides every edge exactly as
the float64 joint step does, including steps exactly at the limit and within 1e-9 of it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.planning import Mode, PathProblem
from pipeline.planning.modes import Rule, transition_rule
from pipeline.planning.transitions import UNCHECKED, JointStepLayer, classify
from pipeline.planning.window_edges import WindowEdges

from .planning_instances import random_problem
from .transition_oracle import in_window, joint_step_ok


def passing(layer: JointStepLayer, edges: WindowEdges, ok_source: np.ndarray, ok_target: np.ndarray) -> np.ndarray:
    """``(S source, S target)`` edges the layer lets pass, read back from its three forms."""
    problem = edges.problem
    out = np.zeros((problem.n_states, problem.n_states), dtype=bool)
    for t in np.flatnonzero(ok_target):
        sources, inside, _ = edges.of_target(int(t))
        row = np.searchsorted(layer.mixed, t)
        if row < layer.mixed.size and layer.mixed[row] == t:
            kept = layer.masked_sources_of(edges, int(row))
            out[kept[kept != edges.sentinel], t] = True
            continue
        keep = inside & ok_source[np.where(inside, sources, 0)]
        if layer.all_ok is not None:
            keep &= layer.all_ok.reshape(-1, edges.branches)[t][edges.dk]
        out[sources[keep], t] = True
    return out


def _near_limit_problem(seed: int, limit: float) -> PathProblem:
    """Joint angles on a grid of limit/2 (exact binary steps at the limit), some nudged by ±1e-9 rad."""
    rng = np.random.default_rng(seed)
    shape = (3, 2, 6, 2)
    q = rng.integers(-3, 4, size=shape + (7,)) * (limit / 2)
    q += rng.choice([0.0, 0.0, 1e-9, -1e-9], size=q.shape)
    spacing = 2 * math.pi / shape[2]
    return PathProblem(
        values=np.ones(shape),
        maximise=True,
        valid=rng.random(shape) < 0.9,
        q=q,
        parameter_rad=-math.pi + spacing * np.arange(shape[2]),
        tool_rotation_rad=np.array([0.0, 0.5]),
        max_parameter_step_rad=spacing * float(rng.integers(0, 3)),
        max_tool_rotation_step_rad=0.5,
        max_joint_step_rad=limit,
        allow_branch_change=bool(seed % 2),
        segment_break=np.zeros(shape[0], dtype=bool),
    )


def _check(problem: PathProblem, pose: int, rule: Rule) -> None:
    edges = WindowEdges(problem, rule)
    ok = problem.valid[pose - 1 : pose + 1].reshape(2, -1)
    (layer,) = classify(problem, pose, problem.valid[pose - 1 : pose + 1], rule, edges)
    expected = in_window(problem, rule) & ok[0][:, None] & ok[1][None, :]
    if rule.checks_joints:
        expected &= joint_step_ok(problem, pose, rule)
    else:
        assert layer is UNCHECKED
    np.testing.assert_array_equal(passing(layer, edges, ok[0], ok[1]), expected)


@pytest.mark.parametrize("seed", range(40))
def test_layers_pass_exactly_the_edges_within_the_joint_step(seed: int) -> None:
    problem = random_problem(seed, max_rotations=3, max_parameters=6, max_branches=3, joints=7)
    for mode in (Mode.varying(), Mode.constant()):
        for pose in range(1, problem.n_poses):
            _check(problem, pose, transition_rule(problem, mode, pose))


@pytest.mark.parametrize("seed", range(20))
@pytest.mark.parametrize("limit", [0.5, 0.1])
def test_steps_at_and_beside_the_limit_are_decided_in_float64(seed: int, limit: float) -> None:
    problem = _near_limit_problem(seed, limit)
    for pose in (1, 2):
        _check(problem, pose, transition_rule(problem, Mode.varying(), pose))
    # With the three answers present: whole windows pass, none passes, and mixed targets.
    edges = WindowEdges(problem, transition_rule(problem, Mode.varying(), 1))
    (layer,) = classify(problem, 1, problem.valid[0:2], edges.rule, edges)
    assert layer.mixed.size > 0
