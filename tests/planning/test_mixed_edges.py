"""Mixed targets' window edges, compiled: the same verdicts and extremes as checking each edge in numpy."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.bench.dp import synthetic_problem
from pipeline.planning.mixed_edges import mixed_extreme
from pipeline.planning.modes import Rule
from pipeline.planning.screen_kernels import EMPTY_ROW, PARTIAL_ROW, WHOLE_ROW
from pipeline.planning.transitions import classify
from pipeline.planning.window_edges import WindowEdges
from pipeline.planning.windows import window_max, window_min_linear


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
        passing = np.array([layer.passing_of(edges, row) for row in range(targets.size)]).reshape(expected.T.shape).T
        np.testing.assert_array_equal(passing, expected)
        # Whole rows pass at every source taking part, empty rows nowhere; only partial rows carry bits.
        by_row = expected.reshape(edges.tool_offsets.size, -1, edges.branch_offsets.size, targets.size)
        taking_part = (inside & flags[source_rows]).reshape(by_row.shape)
        codes = layer.codes.T.reshape(edges.tool_offsets.size, edges.branch_offsets.size, targets.size)
        assert np.array_equal((by_row == taking_part).all(axis=1) | (codes != WHOLE_ROW), np.ones(codes.shape, bool))
        assert not by_row.any(axis=1)[codes == EMPTY_ROW].any()
        bits = np.unpackbits(layer.packed, axis=1, count=edges.count).astype(bool).T.reshape(by_row.shape)
        assert not bits.any(axis=1)[codes != PARTIAL_ROW].any()
        checked += int(expected.any() and not expected.all())
    assert checked > 0


@pytest.mark.parametrize("branch_any", [False, True])
def test_extremes_over_passing_edges_match_numpy(branch_any: bool) -> None:
    """Random rows, whole, empty or partial: the extremes equal numpy's over the passing edges (the least
    motion to a few ulps: whole rows add the window's least motion and the tool offset's)."""
    problem = synthetic_problem(3, 4, 24, 8, seed=12)
    rule = Rule(tool_radius=1, parameter_radius=3, branch_any=branch_any, joint_limit_rad=0.3)
    edges = WindowEdges(problem, rule)
    rng = np.random.default_rng(5)
    targets = np.sort(rng.choice(problem.n_states, 150, replace=False))
    taking_part = rng.random(problem.n_states) < 0.8
    sources, inside = edges.sources(targets)  # (E, M)
    rows, row_sources = edges.tool_offsets.size, edges.branch_offsets.size
    codes = rng.choice([EMPTY_ROW, WHOLE_ROW, PARTIAL_ROW], size=(targets.size, rows * row_sources)).astype(np.uint8)
    row_code = np.broadcast_to(
        codes.T.reshape(rows, 1, row_sources, targets.size),
        (rows, edges.parameter_offsets.size, row_sources, targets.size),
    ).reshape(edges.count, targets.size)
    available = inside & taking_part[np.where(inside, sources, 0)]
    partial = (row_code == PARTIAL_ROW) & available & (rng.random(available.shape) < 0.6)
    passing = ((row_code == WHOLE_ROW) & available) | partial
    kept = np.where(passing, sources, edges.sentinel)
    motion = edges.offset_motion[:, None] + problem.branch_change_cost_rad * (
        (edges.dk[:, None] != targets % edges.branches) if branch_any else 0.0
    )
    packed = np.packbits(partial.T, axis=1)
    shape = problem.state_shape
    for minimise, neutral in ((False, -np.inf), (True, np.inf)):
        previous = np.append(np.where(taking_part, rng.normal(size=problem.n_states), neutral), neutral)
        if minimise:
            expected = (previous[kept] + motion).min(axis=0)
            window = window_min_linear(previous[:-1].reshape(shape), rule.parameter_radius, 1, True, edges.beta_step)
        else:
            expected = previous[kept].max(axis=0)
            window = window_max(previous[:-1].reshape(shape), rule.parameter_radius, 1, True)
        got = mixed_extreme(previous, window, targets, packed, codes, edges, minimise=minimise)
        if minimise:
            np.testing.assert_allclose(got, expected, rtol=1e-14, atol=0.0)
        else:
            np.testing.assert_array_equal(got, expected)
