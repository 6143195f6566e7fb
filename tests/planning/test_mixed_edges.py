"""Mixed targets' window edges, compiled: the same verdicts and extremes as checking each edge in numpy."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.bench.dp import synthetic_problem
from pipeline.planning.mixed_edges import mixed_extreme
from pipeline.planning.modes import Rule
from pipeline.planning.transitions import classify
from pipeline.planning.window_edges import WindowEdges


@pytest.mark.parametrize(
    ("rotations", "rule"),
    [
        (5, Rule(tool_radius=2, parameter_radius=3, branch_any=False, joint_limit_rad=0.2)),
        (5, Rule(tool_radius=1, parameter_radius=2, branch_any=True, joint_limit_rad=0.5)),
        (1, Rule(tool_radius=0, parameter_radius=4, branch_any=False, joint_limit_rad=0.1)),
        (3, Rule(tool_radius=2, parameter_radius=20, branch_any=True, joint_limit_rad=1.0)),  # whole circle
        (4, Rule(tool_radius=9, parameter_radius=5, branch_any=False, joint_limit_rad=0.3)),  # whole tool range
    ],
)
def test_every_edge_verdict_of_a_mixed_target_matches_the_float64_check(rotations: int, rule: Rule) -> None:
    problem = synthetic_problem(4, rotations, 24, 8, seed=11)
    edges = WindowEdges(problem, rule)
    exact = problem.q_block(0, 4)
    ok = problem.valid[0:4].copy()
    rng = np.random.default_rng(3)
    ok &= rng.random(ok.shape) > 0.2  # states that do not take part, though valid
    layers = classify(problem, 1, ok, rule, edges)
    rows = exact.reshape(-1, exact.shape[-1])
    flags = ok.reshape(-1)
    states = problem.n_states
    checked = 0
    for layer_of, layer in enumerate(layers):
        targets = layer.mixed
        sources, inside = edges.sources(targets)  # (E, M)
        source_rows = layer_of * states + sources
        target_rows = (layer_of + 1) * states + targets
        step = np.abs(rows[source_rows] - rows[target_rows][None]).max(axis=-1)
        expected = inside & flags[source_rows] & (step <= rule.joint_limit_rad)
        passing = np.unpackbits(layer.packed, axis=1, count=edges.count).astype(bool).T
        np.testing.assert_array_equal(passing, expected)
        checked += int(expected.any() and not expected.all())
    assert checked > 0


@pytest.mark.parametrize("branch_any", [False, True])
def test_extremes_over_passing_edges_match_numpy(branch_any: bool) -> None:
    problem = synthetic_problem(3, 4, 24, 8, seed=12)
    rule = Rule(tool_radius=1, parameter_radius=3, branch_any=branch_any, joint_limit_rad=0.3)
    edges = WindowEdges(problem, rule)
    rng = np.random.default_rng(5)
    targets = np.sort(rng.choice(problem.n_states, 150, replace=False))
    passing = rng.random((targets.size, edges.count)) < 0.6
    sources, inside = edges.sources(targets)
    passing &= inside.T
    kept = np.where(passing.T, sources, edges.sentinel)
    previous = np.append(rng.normal(size=problem.n_states), 0.0)
    motion = edges.offset_motion[:, None] + problem.branch_change_cost_rad * (
        (edges.dk[:, None] != targets % edges.branches) if branch_any else 0.0
    )
    packed = np.packbits(passing, axis=1)
    for minimise, neutral in ((False, -np.inf), (True, np.inf)):
        previous[-1] = neutral
        expected = (previous[kept] + motion).min(axis=0) if minimise else previous[kept].max(axis=0)
        np.testing.assert_array_equal(mixed_extreme(previous, targets, packed, edges, minimise=minimise), expected)
