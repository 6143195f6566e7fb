"""The planner's off-grid evaluator reads only the indices the objective and constraints need."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from pipeline.indices.registry import index_spec
from pipeline.planning.from_task import states_allowed
from pipeline.planning.task_plan import evaluated_fields, state_evaluator
from pipeline.sampling.branch_states import branch_states
from pipeline.sampling.sampler import task_arrays
from pipeline.tasks.task import ObjectiveKind, Task, load_task

TASKS = Path(__file__).resolve().parents[2] / "tasks"


def _constrained(task: Task) -> Task:
    objective = dataclasses.replace(task.objective, condition_number_max=40.0, stiffness_min_n_per_m=1.0e4)
    return dataclasses.replace(task, objective=objective)


def test_the_fields_follow_the_objective_and_the_constraints() -> None:
    holes = load_task(TASKS / "holes.yaml")
    assert evaluated_fields(holes) == {"lambda_sat"}
    assert evaluated_fields(load_task(TASKS / "contact.yaml")) == {"condition_number"}
    assert evaluated_fields(_constrained(holes)) == {"lambda_sat", "condition_number", "stiffness_n_per_m"}
    fixture = load_task(TASKS / "holes_fixture.yaml")
    assert ("clearance_m" in evaluated_fields(fixture)) == (fixture.limits.min_clearance_m is not None)


@pytest.mark.parametrize("name", ["holes", "contact", "holes_fixture", "constrained"])
def test_the_evaluator_equals_one_that_evaluates_every_index(name: str) -> None:
    task = _constrained(load_task(TASKS / "holes.yaml")) if name == "constrained" else load_task(TASKS / f"{name}.yaml")
    arrays = task_arrays(task)
    rng = np.random.default_rng(11)
    n = 300
    pose, branch = rng.integers(len(task.poses), size=n), rng.integers(8, size=n)
    tool, parameter = np.zeros(n), rng.uniform(-np.pi, np.pi, n)
    terms, q, ok = state_evaluator(task, arrays)(pose, tool, parameter, branch)
    every = branch_states(task, arrays, pose, tool, parameter, branch)
    allowed = states_allowed(task, every.valid, every.gravity_infeasible, every.lambda_sat, every.condition_number,
                             every.stiffness_n_per_m, every.clearance_m)  # fmt: skip
    assert allowed.sum() > 0 and (~allowed).sum() > 0, "both kinds of state are compared"
    np.testing.assert_array_equal(q, every.q)
    np.testing.assert_array_equal(ok, allowed & ~np.isnan(terms).any(axis=1))
    kind = task.objective.kind
    expected = every.lambda_joint if kind is ObjectiveKind.LAMBDA_SAT else every.index(index_spec(kind).field)[:, None]
    np.testing.assert_array_equal(terms, expected)


@pytest.mark.parametrize("name", ["holes", "contact"])
def test_chunks_in_threads_give_the_values_of_one_batch(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    import pipeline.planning.task_plan as task_plan

    task = load_task(TASKS / f"{name}.yaml")
    arrays = task_arrays(task)
    rng = np.random.default_rng(5)
    n = 700
    pose, branch = rng.integers(len(task.poses), size=n), rng.integers(8, size=n)
    tool, parameter = rng.uniform(-0.5, 0.5, n), rng.uniform(-np.pi, np.pi, n)
    monkeypatch.setattr(task_plan, "worker_count", lambda: 1)
    one = state_evaluator(task, arrays)(pose, tool, parameter, branch)
    monkeypatch.setattr(task_plan, "worker_count", lambda: 3)
    monkeypatch.setattr(task_plan, "EVALUATION_CHUNK", 64)  # 11 chunks on 3 threads
    threaded = state_evaluator(task, arrays)(pose, tool, parameter, branch)
    for expected, got in zip(one, threaded, strict=True):
        np.testing.assert_array_equal(got, expected)
    assert one[2].any() and not one[2].all()
