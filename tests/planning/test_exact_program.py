"""Programs that split into parts of one or two coordinates, solved exactly: the same optimum as Clarabel."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.planning.exact_program import SMALL_ROWS, ExactProgram, best_of_small, program_for, walk
from pipeline.planning.refine_program import Data, Layout, LinearProgram


def _separable(rng: np.random.Generator, starts: int, terms: int, tool: bool) -> tuple[Layout, Data]:
    """One group per start (its β and, when ``tool``, its tool rotation), 1 … ``terms`` rows each."""
    per_start = rng.integers(1, terms + 1, starts)
    row_pose = np.repeat(np.arange(starts), per_start)
    none = np.zeros(0, dtype=np.int64)
    tool_index = np.flatnonzero(rng.random(starts) < 0.7) if tool else none
    layout = Layout(
        poses=starts, joints=7, tool_index=tool_index, beta_columns=starts, row_pose=row_pose,
        row_term=np.zeros(row_pose.size, dtype=np.int64), row_group=row_pose, groups=starts,
        previous=none, following=none, tool_step_limited=False, beta_step_limited=False, joint_step_limited=False,
    )  # fmt: skip
    rows, reach = row_pose.size, rng.uniform(0.01, 0.1, starts)
    slope_beta = rng.normal(0.0, 1.0, rows) * (rng.random(rows) < 0.9)  # some flat rows
    data = Data(
        value=rng.uniform(1.0, 1.05, rows),
        slope_tool=rng.normal(0.0, 1.0, rows) if tool else np.zeros(rows),
        slope_beta=slope_beta,
        q_tool=np.zeros((starts, 7)),
        q_beta=np.zeros((starts, 7)),
        tool_low=-rng.uniform(0.0, 0.05, tool_index.size),  # the tool range may cut the box
        tool_high=rng.uniform(0.0, 0.05, tool_index.size),
        beta_low=-reach,
        beta_high=reach,
        tool_step=np.zeros(0),
        beta_step=np.zeros(0),
        tool_room=0.0,
        beta_room=0.0,
        joint_step=np.zeros((0, 7)),
        joint_room=np.zeros((0, 7)),
    )
    return layout, data


def _constant_path(rng: np.random.Generator, poses: int, terms: int) -> tuple[Layout, Data]:
    """A path with one shared β, ``terms`` rows per pose and the linearised joint steps between its poses."""
    none = np.zeros(0, dtype=np.int64)
    row_pose = np.repeat(np.arange(poses), terms)
    rows = row_pose.size
    layout = Layout(
        poses=poses, joints=7, tool_index=none, beta_columns=1, row_pose=row_pose,
        row_term=np.tile(np.arange(terms), poses), row_group=np.zeros(rows, dtype=np.int64), groups=1,
        previous=np.arange(poses - 1), following=np.arange(1, poses), tool_step_limited=False,
        beta_step_limited=True, joint_step_limited=True,
    )  # fmt: skip
    step = rng.normal(0.0, 0.1, (poses - 1, 7))
    data = Data(
        value=rng.uniform(1.0, 1.02, rows),
        slope_tool=np.zeros(rows),
        slope_beta=rng.normal(0.0, 1.0, rows),
        q_tool=np.zeros((poses, 7)),
        q_beta=rng.normal(0.0, 1.0, (poses, 7)),
        tool_low=np.zeros(0),
        tool_high=np.zeros(0),
        beta_low=np.full(1, -0.05),
        beta_high=np.full(1, 0.05),
        tool_step=np.zeros(poses - 1),
        beta_step=np.zeros(poses - 1),
        tool_room=np.inf,
        beta_room=0.1,
        joint_step=step,
        joint_room=np.maximum(0.17, np.abs(step)),
    )
    return layout, data


def _feasible(program: LinearProgram, data: Data, x: np.ndarray) -> bool:
    matrix, rhs = program.matrices(data)
    return bool(np.all(matrix @ x <= rhs + 1e-12 * (1.0 + np.abs(rhs))))


def _columns(program: LinearProgram, outcome_x: tuple[np.ndarray, np.ndarray, np.ndarray]) -> np.ndarray:
    d_tool, d_beta, z = outcome_x
    lay = program.layout
    x = np.zeros(program.columns)
    x[: program.n_tool] = d_tool[lay.tool_index]
    if program.n_beta == lay.poses:
        x[program.n_tool : program.n_tool + program.n_beta] = d_beta
    elif program.n_beta:
        x[program.n_tool] = d_beta[0]
    x[program.n_tool + program.n_beta :] = z
    return x


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize(("terms", "tool"), [(1, False), (1, True), (7, False), (7, True), (SMALL_ROWS, True)])
def test_separable_programs_reach_clarabels_optimum(seed: int, terms: int, tool: bool) -> None:
    rng = np.random.default_rng(seed)
    layout, data = _separable(rng, 60, terms, tool)
    exact = program_for(layout)
    assert isinstance(exact, ExactProgram)
    clarabel = LinearProgram(layout).solve(data)
    solved = exact.solve(data)
    assert solved.status == clarabel.status == "Solved"
    # each part's optimum is Clarabel's to its tolerance, and never below it
    assert np.allclose(solved.predicted, clarabel.predicted, rtol=0.0, atol=1e-8)
    assert np.all(solved.predicted >= clarabel.predicted - 1e-9)
    x = _columns(exact.program, (solved.d_tool, solved.d_beta, solved.predicted))
    assert _feasible(exact.program, data, x)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize(("poses", "terms"), [(1, 1), (3, 2), (40, 1), (400, 7)])
def test_a_path_of_one_coordinate_reaches_clarabels_optimum(seed: int, poses: int, terms: int) -> None:
    rng = np.random.default_rng(seed)
    layout, data = _constant_path(rng, poses, terms)
    exact = program_for(layout)
    assert isinstance(exact, ExactProgram)
    clarabel = LinearProgram(layout).solve(data)
    solved = exact.solve(data)
    assert solved.status == clarabel.status == "Solved"
    assert solved.predicted[0] == pytest.approx(clarabel.predicted[0], abs=1e-8)
    assert solved.predicted[0] >= clarabel.predicted[0] - 1e-9
    assert np.allclose(solved.d_beta, solved.d_beta[0])
    assert _feasible(exact.program, data, _columns(exact.program, (solved.d_tool, solved.d_beta, solved.predicted)))


def test_programs_that_do_not_split_go_to_clarabel() -> None:
    rng = np.random.default_rng(0)
    layout, _ = _constant_path(rng, 5, 1)
    varying = Layout(**{**layout.__dict__, "beta_columns": 5})  # β per pose, linked: one group of five
    assert type(program_for(varying)) is LinearProgram


def test_an_empty_box_and_a_group_without_rows_are_outcomes() -> None:
    rng = np.random.default_rng(1)
    layout, data = _constant_path(rng, 4, 1)
    exact = program_for(layout)
    tight = Data(**{**data.__dict__, "beta_low": np.full(1, 0.01), "beta_high": np.full(1, -0.01)})
    outcome = exact.solve(tight)
    assert not outcome.usable and outcome.status == "PrimalInfeasible"
    assert outcome.reason == "linear program PrimalInfeasible"
    layout, data = _separable(rng, 3, 1, False)
    no_rows = Layout(**{**layout.__dict__, "groups": 4})
    outcome = program_for(no_rows).solve(data)
    assert not outcome.usable and outcome.status == "DualInfeasible"
    nan = Data(**{**data.__dict__, "value": np.full(data.value.size, np.nan)})
    assert program_for(layout).solve(nan).reason == "linear program data not finite"


def test_a_flat_optimum_takes_the_smallest_move() -> None:
    value = np.array([[1.0, 2.0]])
    slope = np.array([[[0.0, 1.0], [0.0, 0.0]]])  # flat in the first coordinate; the second rises to row 2
    move, best = best_of_small(value, slope, np.array([[-0.5, -2.0]]), np.array([[0.3, 2.0]]))
    assert move.tolist() == [[0.0, 1.0]] and best.tolist() == [2.0]
    assert walk(np.array([1.0, 1.0]), np.array([0.0, -1.0]), -0.5, 0.5) == (0.0, 1.0)


def test_the_walk_finds_the_kink_of_many_rows() -> None:
    rng = np.random.default_rng(3)
    value, slope = rng.uniform(1.0, 2.0, 200), rng.normal(0.0, 1.0, 200)
    x, best = walk(value, slope, -3.0, 3.0)
    dense = np.linspace(-3.0, 3.0, 60_001)
    envelope = np.min(value[:, None] + slope[:, None] * dense[None, :], axis=0)
    assert best >= envelope.max() - 1e-12
    assert best == pytest.approx(float(np.min(value + slope * x)), abs=0.0)
