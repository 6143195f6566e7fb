"""Mixed targets' window edges, compiled: the same verdicts as checking each edge in numpy."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.bench.dp import synthetic_problem
from pipeline.planning.mixed_edges import mixed_extreme, mixed_passing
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


@pytest.mark.parametrize("branch_any", [False, True])
def test_extremes_over_passing_edges_match_numpy_from_kept_and_packed_edges(branch_any: bool) -> None:
    problem = synthetic_problem(3, 4, 24, 8, seed=12)
    rule = Rule(tool_radius=1, parameter_radius=3, branch_any=branch_any, joint_limit_rad=0.3)
    edges = WindowEdges(problem, rule)
    rng = np.random.default_rng(5)
    targets = np.sort(rng.choice(problem.n_states, 150, replace=False))
    layer_of = np.zeros(targets.size, dtype=np.int64)
    passing, sources = mixed_passing(problem.q_block(0, 2), problem.valid[0:2], layer_of, targets, edges)
    assert passing.any() and not passing.all()
    kept = np.where(passing, sources, edges.sentinel)
    previous = np.append(rng.normal(size=problem.n_states), 0.0)
    motion = edges.offset_motion[:, None] + problem.branch_change_cost_rad * (
        (edges.dk[:, None] != targets % edges.branches) if branch_any else 0.0
    )
    for minimise, neutral in ((False, -np.inf), (True, np.inf)):
        previous[-1] = neutral
        expected = (previous[kept] + motion).min(axis=0) if minimise else previous[kept].max(axis=0)
        from_kept = mixed_extreme(previous, targets, kept, None, edges, minimise=minimise)
        from_bits = mixed_extreme(previous, targets, None, np.packbits(passing, axis=0), edges, minimise=minimise)
        np.testing.assert_array_equal(from_kept, expected)
        np.testing.assert_array_equal(from_bits, expected)
