"""Grid states: one evaluation per branch group and valid branches only give the per-branch values."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from threadpoolctl import threadpool_limits

from pipeline.kinematics.branches import flip
from pipeline.sampling.constraints import fields_read
from pipeline.sampling.grid_states import GRID_STATE_FIELDS, grid_states
from pipeline.sampling.sampler import evaluate_states, sample_task, solve_states, task_arrays
from pipeline.tasks.task import Task, load_task

TASKS = Path(__file__).resolve().parents[2] / "tasks"
FLAGS = ("valid", "reachable", "singular", "gravity_infeasible")
ALWAYS = {"valid", "reachable", "gravity_infeasible"}  # whatever is asked


def _states(task: Task, count: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.integers(len(task.poses), size=count), rng.uniform(-np.pi, np.pi, count), rng.uniform(-3.0, 3.0, count)


@pytest.fixture(scope="module")
def contact() -> Task:
    return load_task(TASKS / "contact.yaml")


def test_e1_branches_in_fours_share_one_condition_number(contact: Task) -> None:
    # Why E1 branches are evaluated in groups of four (module docstring): b, b XOR 3, b XOR 4
    # and b XOR 7 keep q3 and share the Jacobian up to signs, so they tie on the condition number.
    pose, tool, e1 = _states(contact, 3000, seed=40)
    q = solve_states(contact, task_arrays(contact), pose, tool, e1)[0].q
    kappa = evaluate_states(contact, task_arrays(contact), pose, tool, e1).condition_number
    for b in range(8):
        for other in (b ^ 3, b ^ 4, b ^ 7):
            both = np.isfinite(q[:, b]).all(-1) & np.isfinite(q[:, other]).all(-1)
            assert both.sum() > 100
            np.testing.assert_allclose(kappa[both, other], kappa[both, b], rtol=1e-11)
    both = np.isfinite(q[:, 0]).all(-1) & np.isfinite(q[:, 4]).all(-1)
    np.testing.assert_allclose(flip(q[both, 0], 4), q[both, 4], rtol=0, atol=1e-15)  # rad


def test_e1_grid_states_equal_the_per_branch_evaluation(contact: Task) -> None:
    arrays = task_arrays(contact)
    pose, tool, e1 = _states(contact, 3000, seed=41)
    fast = grid_states(contact, arrays, pose, tool, e1)
    slow = evaluate_states(contact, arrays, pose, tool, e1)
    valid = slow.valid
    assert valid.sum() > 8000 and (~valid).sum() > 1000
    for name in FLAGS + ("clearance_m",):
        np.testing.assert_array_equal(getattr(fast, name), getattr(slow, name), err_msg=name)
    # One evaluation per group of four, gravity from the one-product formula: to round-off.
    for name in ("lambda_sat", "stiffness_n_per_m", "condition_number", "deflection_m"):
        np.testing.assert_allclose(getattr(fast, name), getattr(slow, name), rtol=1e-11, atol=0, err_msg=name)
    np.testing.assert_array_equal(fast.saturating_joint, slow.saturating_joint)
    for group in ((0, 3, 4, 7), (1, 2, 5, 6)):  # the group's values are one value, exactly
        cells = fast.condition_number[:, group]
        shared = np.isfinite(cells).sum(axis=-1) > 1
        assert shared.sum() > 100
        assert (np.nanmax(cells[shared], axis=-1) == np.nanmin(cells[shared], axis=-1)).all()


def test_swivel_grid_states_equal_the_shared_branch_evaluation_bit_for_bit() -> None:
    # Same reference configuration, same kinematics: only the states outside the
    # limits are skipped, so every value is the same to the bit.
    task = load_task(TASKS / "holes.yaml")
    arrays = task_arrays(task)
    pose, tool, beta = _states(task, 2000, seed=42)
    fast = grid_states(task, arrays, pose, tool, beta)
    slow = evaluate_states(task, arrays, pose, tool, beta)
    assert slow.valid.sum() > 3000 and (~slow.valid).sum() > 1000
    for name in FLAGS + ("lambda_sat", "stiffness_n_per_m", "condition_number", "deflection_m"):
        np.testing.assert_array_equal(getattr(fast, name), getattr(slow, name), err_msg=name)
    np.testing.assert_array_equal(fast.saturating_joint, slow.saturating_joint)


def test_states_with_no_valid_branch_are_all_nan(contact: Task) -> None:
    far = dataclasses.replace(contact.poses[0], position_m=np.array([1.5, 0.0, 0.3]))
    task = dataclasses.replace(contact, poses=(far,) + contact.poses[1:2])
    e1 = np.radians(np.arange(-170.0, 171.0, 10.0))
    out = grid_states(task, task_arrays(task), np.repeat([0, 1], e1.size), np.zeros(2 * e1.size), np.tile(e1, 2))
    assert not out.valid[: e1.size].any() and not out.reachable[: e1.size].any()
    assert out.valid[e1.size :].any()
    for name in ("lambda_sat", "stiffness_n_per_m", "condition_number", "deflection_m"):
        assert np.isnan(getattr(out, name)[~out.valid]).all(), name
        assert not np.isnan(getattr(out, name)[out.valid]).any(), name
    assert (out.saturating_joint[~out.valid] == -1).all() and math.isfinite(float(np.nanmax(out.lambda_sat)))


@pytest.mark.parametrize("name", ["contact", "holes"])
def test_asked_fields_equal_the_full_evaluation_and_the_others_are_empty(name: str) -> None:
    task = load_task(TASKS / f"{name}.yaml")
    arrays = task_arrays(task)
    pose, tool, parameter = _states(task, 1500, seed=43)
    full = grid_states(task, arrays, pose, tool, parameter)
    empty = {"singular": False, "clearance_pair": -1, "saturating_joint": -1}
    # Fields evaluated together: C_x gives both the stiffness and the deflection; singular needs κ.
    companions = {"stiffness_n_per_m": {"deflection_m"}, "deflection_m": {"stiffness_n_per_m"}}
    companions["singular"] = {"condition_number"}
    companions |= {"lambda_sat": {"saturating_joint"}, "saturating_joint": {"lambda_sat"}}  # one capacity pass
    asked = ("lambda_sat", "saturating_joint", "gravity_infeasible", "condition_number", "singular")
    for needed in [{name} for name in (*asked, "stiffness_n_per_m", "deflection_m")]:
        part = grid_states(task, arrays, pose, tool, parameter, needed | {"valid"})
        evaluated = needed | ALWAYS | companions.get(next(iter(needed)), set())
        for field in GRID_STATE_FIELDS:
            ours, want = getattr(part, field), getattr(full, field)
            assert ours.dtype == want.dtype, (needed, field)
            if field in evaluated:
                assert ours.tobytes() == want.tobytes(), (needed, field)
            else:
                assert np.array_equal(ours, np.full(want.shape, empty.get(field, np.nan)), equal_nan=True), field


@pytest.fixture(scope="module")
def short_contact(contact: Task) -> Task:
    return dataclasses.replace(contact, poses=contact.poses[:4])


@pytest.mark.parametrize(
    ("limit", "field"),
    [
        (None, None),
        ("lambda_sat_min", "lambda_sat"),
        ("condition_number_max", "condition_number"),
        ("stiffness_min_n_per_m", "stiffness_n_per_m"),
    ],
)
def test_sampling_only_the_kept_fields_keeps_their_values_and_the_allowed_states(
    short_contact: Task, limit: str | None, field: str | None
) -> None:
    # The sampler evaluates the stored fields and those the constraints read: the grid it keeps
    # and the states it allows are those of the full evaluation, bit for bit.
    task = short_contact
    if limit is not None and field is not None:
        median = float(np.nanmedian(np.asarray(getattr(sample_task(task), field))))
        task = dataclasses.replace(task, objective=dataclasses.replace(task.objective, **{limit: median}))
    assert fields_read(task) == {"valid", "gravity_infeasible"} | ({field} if field else set())
    full = sample_task(task)
    kept = sample_task(task, keep={"condition_number"})
    assert kept.allowed.tobytes() == full.allowed.tobytes()
    assert kept.allowed.sum() > 0 and (limit is None or kept.allowed.sum() < 0.7 * full.valid.sum())
    for name in ("valid", "reachable", "condition_number"):
        assert np.asarray(getattr(kept, name)).tobytes() == np.asarray(getattr(full, name)).tobytes(), name
    for name in ("lambda_sat", "stiffness_n_per_m", "deflection_m", "singular"):  # evaluated again where read
        assert np.asarray(getattr(kept, name)).tobytes() == np.asarray(getattr(full, name)).tobytes(), name


def test_values_do_not_depend_on_the_number_of_blas_threads(contact: Task) -> None:
    # The sampler holds BLAS to one thread; fields evaluated again where read run with any number.
    arrays = task_arrays(contact)
    pose, tool, e1 = _states(contact, 4096, seed=44)
    with threadpool_limits(limits=2, user_api="blas"):
        two = grid_states(contact, arrays, pose, tool, e1)
    with threadpool_limits(limits=1, user_api="blas"):
        one = grid_states(contact, arrays, pose, tool, e1)
    for field in GRID_STATE_FIELDS:
        assert getattr(one, field).tobytes() == getattr(two, field).tobytes(), field


@pytest.mark.parametrize("tool_mass_kg", [0.5, 100.0])
def test_gravity_check_without_the_torques_where_a_bound_proves_it(
    contact: Task, tool_mass_kg: float, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Without λ_sat the gravity check is skipped where the bound over every configuration stays below
    the limits (a light tool), and made from the torques otherwise (a 100 kg tool, which gravity alone
    takes past a joint's limit in some states); either way as the capacity pass decides it."""
    from pipeline.sampling import grid_states as module

    task = dataclasses.replace(contact, tool=dataclasses.replace(contact.tool, mass_kg=tool_mass_kg))
    arrays = task_arrays(task)
    pose, tool, parameter = _states(task, 1500, seed=47)
    full = grid_states(task, arrays, pose, tool, parameter)
    calls: list[bool] = []
    real = module.branch_gravity_torques

    def counted(*args: object, **kwargs: object) -> np.ndarray:
        calls.append(True)
        return real(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(module, "branch_gravity_torques", counted)
    part = grid_states(task, arrays, pose, tool, parameter, {"valid", "condition_number"})
    assert part.gravity_infeasible.tobytes() == full.gravity_infeasible.tobytes()
    assert bool(calls) == (tool_mass_kg > 1.0)
    assert full.gravity_infeasible.any() == (tool_mass_kg > 1.0)
