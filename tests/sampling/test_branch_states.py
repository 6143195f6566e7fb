"""The one-branch evaluation equals the sampler's eight-branch evaluation at the same branch."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from pipeline.sampling.branch_states import OPTIONAL_FIELDS, branch_states
from pipeline.sampling.sampler import evaluate_states, grid_rotations, task_arrays
from pipeline.tasks.task import load_task

TASKS = Path(__file__).resolve().parents[2] / "tasks"
FIELDS = ("lambda_sat", "lambda_joint", "stiffness_n_per_m", "condition_number", "clearance_m")


@pytest.mark.parametrize("name", ["holes", "contact", "milling", "holes_fixture"])
def test_every_field_equals_the_eight_branch_evaluation(name: str) -> None:
    task = load_task(TASKS / f"{name}.yaml")
    arrays = task_arrays(task)
    rng = np.random.default_rng(7)
    n = 400
    pose = rng.integers(len(task.poses), size=n)
    rotations = grid_rotations(task)
    tool = rng.uniform(rotations.min(), rotations.max(), n) if rotations.size > 1 else np.zeros(n)
    parameter = rng.uniform(-np.pi, np.pi, n)
    branch = rng.integers(8, size=n)
    ours = branch_states(task, arrays, pose, tool, parameter, branch)
    full = evaluate_states(task, arrays, pose, tool, parameter, branch=branch)
    pick = (np.arange(n), branch)
    np.testing.assert_array_equal(ours.q, full.q[pick])  # the same closed form, bit for bit
    np.testing.assert_array_equal(ours.valid, full.valid[pick])
    np.testing.assert_array_equal(ours.gravity_infeasible, full.gravity_infeasible[pick])
    assert ours.valid.sum() > n // 10, "too few valid states to compare"
    for field in FIELDS:
        expected = np.asarray(getattr(full, field))[pick]
        # 1e-9: for the swivel angle the sampler evaluates branch 0 and flips its signs, so the round-off
        # differs, most where a joint carries little wrench torque and λ_i = (τ_max − τ_g) / τ_w is large
        np.testing.assert_allclose(getattr(ours, field), expected, rtol=1e-9, atol=0, equal_nan=True, err_msg=field)


@pytest.mark.parametrize("tool_mass_kg", [None, 100.0])
@pytest.mark.parametrize(
    "needed", [frozenset(), frozenset({"condition_number"}), frozenset({"clearance_m"}), frozenset({"lambda_sat"})]
)
def test_only_the_needed_optional_fields_are_evaluated_and_they_are_unchanged(
    needed: frozenset[str], tool_mass_kg: float | None
) -> None:
    """Without λ_sat the gravity check is the capacity pass's, from a bound (the shipped tool) or from
    the torques (a 100 kg tool, too heavy for the bound)."""
    task = load_task(TASKS / "holes_fixture.yaml")
    if tool_mass_kg is not None:
        task = dataclasses.replace(task, tool=dataclasses.replace(task.tool, mass_kg=tool_mass_kg))
    arrays = task_arrays(task)
    rng = np.random.default_rng(3)
    n = 200
    pose, branch = rng.integers(len(task.poses), size=n), rng.integers(8, size=n)
    tool, parameter = np.zeros(n), rng.uniform(-np.pi, np.pi, n)
    every = branch_states(task, arrays, pose, tool, parameter, branch)
    some = branch_states(task, arrays, pose, tool, parameter, branch, needed)
    assert every.valid.sum() > n // 10, "too few valid states to compare"
    lambdas = ("lambda_sat", "lambda_joint") if "lambda_sat" in needed else ()
    for field in ("q", "valid", "gravity_infeasible", *lambdas, *needed):
        np.testing.assert_array_equal(getattr(some, field), getattr(every, field), err_msg=field)
    for field in OPTIONAL_FIELDS - needed:
        assert np.isnan(getattr(some, field)).all(), field
        assert not np.isnan(getattr(every, field)[every.valid]).any(), field
    if "lambda_sat" not in needed:
        assert np.isnan(some.lambda_joint).all()
    if tool_mass_kg is not None:
        assert every.gravity_infeasible.any()
