"""Modes and transition rules: the rule's windows and the mode's mask give exactly the
transitions the problem's definition allows."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.exceptions import InputError
from pipeline.planning import Mode, ModeKind
from pipeline.planning.modes import Rule, RuleRuns, distinct_rules, transition_rule

from .planning_instances import modes_for, random_problem
from .planning_oracle import enumerate_paths
from .transition_oracle import allowed, in_window, joint_step_ok, states


def test_only_the_fixed_mode_takes_a_parameter_index() -> None:
    assert Mode.fixed(3).parameter_index == 3 and Mode.fixed(3).holds_parameter
    assert Mode.constant().holds_parameter and not Mode.varying().holds_parameter
    assert Mode("constant").kind is ModeKind.CONSTANT
    with pytest.raises(InputError, match=r"parameter_index is given for the fixed mode and only for it"):
        Mode(ModeKind.VARYING, parameter_index=1)
    with pytest.raises(InputError, match=r"parameter_index is given for the fixed mode and only for it"):
        Mode(ModeKind.FIXED)


def test_state_mask_keeps_the_held_indices() -> None:
    problem = random_problem(3, max_rotations=3, max_parameters=5)
    rotations, parameters, branches = problem.state_shape
    assert Mode.varying().state_mask(problem) is None
    mask = Mode.fixed(parameters - 1, tool_rotation_index=rotations - 1).state_mask(problem)
    assert mask is not None and mask.shape == (rotations, parameters, branches)
    expected = np.zeros_like(mask)
    expected[rotations - 1, parameters - 1, :] = True
    np.testing.assert_array_equal(mask, expected)
    with pytest.raises(InputError, match=rf"parameter_index must lie in \[0, {parameters}\), got {parameters}"):
        Mode.fixed(parameters).state_mask(problem)
    with pytest.raises(InputError, match=rf"tool_rotation_index must lie in \[0, {rotations}\), got -1"):
        Mode.varying(tool_rotation_index=-1).state_mask(problem)


def test_a_segment_break_frees_all_but_what_the_mode_holds() -> None:
    problem = random_problem(5)
    breaks = np.flatnonzero(problem.segment_break[1:]) + 1
    rotations, parameters, _ = problem.state_shape
    for pose in breaks:
        assert transition_rule(problem, Mode.varying(), pose) == Rule(rotations - 1, parameters // 2, True, math.inf)
        assert transition_rule(problem, Mode.constant(), pose) == Rule(rotations - 1, 0, False, math.inf)
    assert not Rule(0, 0, False, math.inf).checks_joints and Rule(0, 0, False, 0.5).checks_joints


@pytest.mark.parametrize("seed", range(60))
def test_rule_and_mask_give_the_defined_transitions(seed: int) -> None:
    problem = random_problem(seed)
    s = states(problem)
    for mode in modes_for(problem, seed):
        mask = mode.state_mask(problem)
        for pose in range(1, problem.n_poses):
            rule = transition_rule(problem, mode, pose)
            held = np.ones(len(s), dtype=bool) if mask is None else mask[s[:, 0], s[:, 1], s[:, 2]]
            valid_source = problem.valid[pose - 1, s[:, 0], s[:, 1], s[:, 2]] & held
            valid_target = problem.valid[pose, s[:, 0], s[:, 1], s[:, 2]] & held
            ours = in_window(problem, rule) & valid_source[:, None] & valid_target[None, :]
            if rule.checks_joints:
                ours &= joint_step_ok(problem, pose, rule)
            np.testing.assert_array_equal(ours, allowed(problem, mode, pose), err_msg=f"{mode} pose {pose}")


@pytest.mark.parametrize("seed", range(40))
def test_a_mode_includes_every_plan_of_the_modes_it_says_it_includes(seed: int) -> None:
    problem = random_problem(seed, max_poses=3, max_rotations=2, max_parameters=3, max_branches=2)
    modes = modes_for(problem, seed)
    for outer in modes:
        for inner in modes:
            if not outer.includes(inner):
                continue
            paths = {tuple(map(tuple, p)) for p in enumerate_paths(problem, outer).paths}
            assert all(tuple(map(tuple, p)) in paths for p in enumerate_paths(problem, inner).paths)


def test_inclusion_follows_the_modes_holds() -> None:
    assert Mode.varying().includes(Mode.constant()) and Mode.varying().includes(Mode.fixed(2, 1))
    assert Mode.constant().includes(Mode.fixed(2)) and not Mode.constant().includes(Mode.varying())
    assert Mode.fixed(2).includes(Mode.fixed(2, 1)) and not Mode.fixed(2).includes(Mode.fixed(3))
    assert not Mode.fixed(2, 1).includes(Mode.fixed(2)) and not Mode.varying(1).includes(Mode.constant())
    assert Mode.varying(1).includes(Mode.constant(1))


def test_transition_rules_are_each_transitions_rule() -> None:
    from pipeline.planning.modes import transition_rule, transition_rules
    from tests.planning.planning_instances import modes_for, random_problem

    for seed in range(30):
        problem = random_problem(seed, max_poses=7)
        for mode in modes_for(problem, seed):
            expected = tuple(transition_rule(problem, mode, p) for p in range(1, problem.n_poses))
            assert transition_rules(problem, mode) == expected


@pytest.mark.parametrize("seed", range(20))
def test_rule_runs_are_the_runs_of_equal_rules(seed: int) -> None:
    """Against a walk over the rules, with shared objects and equal copies mixed."""
    rng = np.random.default_rng(seed)
    kinds = [Rule(0, int(r), bool(r % 2), 0.1) for r in range(3)]
    rules = tuple(
        kinds[i]
        if rng.random() < 0.5
        else Rule(kinds[i].tool_radius, kinds[i].parameter_radius, kinds[i].branch_any, 0.1)
        for i in rng.integers(0, 1 + seed % 3, int(rng.integers(1, 40)))
    )
    runs = RuleRuns(rules)
    for t in range(len(rules)):
        start, end = t, t + 1
        while start > 0 and rules[start - 1] == rules[t]:
            start -= 1
        while end < len(rules) and rules[end] == rules[t]:
            end += 1
        assert (runs.start(t), runs.end(t)) == (start, end)
    assert distinct_rules(rules) == tuple(dict.fromkeys(rules))
