"""Mixed targets' window edges, compiled: the same verdicts as checking each edge in numpy."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.bench.dp import synthetic_problem
from pipeline.planning.mixed_edges import mixed_passing
from pipeline.planning.modes import Rule
from pipeline.planning.window_edges import WindowEdges


@pytest.mark.parametrize(
    ("rotations", "rule"),
    [
        (5, Rule(tool_radius=2, parameter_radius=3, branch_any=False, joint_limit_rad=0.2)),
        (5, Rule(tool_radius=1, parameter_radius=2, branch_any=True, joint_limit_rad=0.5)),
        (1, Rule(tool_radius=0, parameter_radius=4, branch_any=False, joint_limit_rad=0.1)),
        (3, Rule(tool_radius=2, parameter_radius=20, branch_any=True, joint_limit_rad=1.0)),  # whole circle
    ],
)
def test_every_edge_verdict_matches_the_float64_check(rotations: int, rule: Rule) -> None:
    problem = synthetic_problem(4, rotations, 24, 8, seed=11)
    edges = WindowEdges(problem, rule)
    exact = problem.q_block(0, 4)
    ok = problem.valid[0:4].copy()
    rng = np.random.default_rng(3)
    ok &= rng.random(ok.shape) > 0.2  # states that do not take part, though valid
    layer_of = rng.integers(0, 3, 200)
    targets = rng.integers(0, problem.n_states, 200)
    passing, sources = mixed_passing(exact, ok, layer_of, targets, edges)

    expected_sources, inside = edges.sources(targets)
    np.testing.assert_array_equal(sources, expected_sources)
    rows = exact.reshape(-1, exact.shape[-1])
    flags = ok.reshape(-1)
    states = problem.n_states
    source_rows = layer_of * states + expected_sources  # (E, M)
    target_rows = (layer_of + 1) * states + targets
    step = np.abs(rows[source_rows] - rows[target_rows][None]).max(axis=-1)
    expected = inside & flags[source_rows] & (step <= rule.joint_limit_rad)
    np.testing.assert_array_equal(passing, expected)
    assert expected.any() and not expected.all()
