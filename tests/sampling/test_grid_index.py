"""Grid indices evaluated on demand equal the sampled ones bit for bit, however they are read."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from pipeline.collision.cell import cell_model
from pipeline.planning.from_task import states_allowed
from pipeline.sampling.grid import SampledGrid
from pipeline.sampling.grid_index import SolvedIndex
from pipeline.sampling.sampler import sample_task
from pipeline.tasks.task import Task, load_task

from .test_sampler import _coarse

TASKS = Path(__file__).resolve().parents[2] / "tasks"
INDICES = (
    "singular", "lambda_sat", "saturating_joint", "gravity_infeasible", "stiffness_n_per_m", "condition_number",
    "deflection_m",
)  # fmt: skip


@pytest.fixture(scope="module", params=["holes.yaml", "contact.yaml", "holes_fixture.yaml"])
def grids(request: pytest.FixtureRequest) -> tuple[Task, SampledGrid, SampledGrid]:
    task = _coarse(load_task(TASKS / request.param), 20.0, 30.0, 2)
    field = "condition_number" if request.param == "contact.yaml" else "lambda_sat"
    return task, sample_task(task), sample_task(task, keep={field})


def test_an_index_not_kept_is_evaluated_again_to_the_same_bits(grids: tuple[Task, SampledGrid, SampledGrid]) -> None:
    _, full, compact = grids
    kept = [name for name in INDICES if not isinstance(getattr(compact, name), SolvedIndex)]
    assert len(kept) == 1 and kept[0] in ("lambda_sat", "condition_number")
    rng = np.random.default_rng(0)
    p, a, b, k = (rng.integers(0, size, 50) for size in full.shape)
    for name in INDICES:
        stored, lazy = np.asarray(getattr(full, name)), getattr(compact, name)
        assert lazy.shape == stored.shape and np.asarray(lazy).dtype == stored.dtype, name
        np.testing.assert_array_equal(np.asarray(lazy), stored, err_msg=name)
        np.testing.assert_array_equal(lazy[1], stored[1], err_msg=name)
        np.testing.assert_array_equal(lazy[1:], stored[1:], err_msg=name)
        np.testing.assert_array_equal(lazy[1, :, 3], stored[1, :, 3], err_msg=name)
        np.testing.assert_array_equal(lazy[p, a, b, k], stored[p, a, b, k], err_msg=name)
        assert lazy[int(p[0]), int(a[0]), int(b[0]), int(k[0])] == stored[p[0], a[0], b[0], k[0]] or name in (
            "lambda_sat", "stiffness_n_per_m", "condition_number", "deflection_m"
        )  # fmt: skip
    for name in ("valid", "reachable", "clearance_m", "clearance_pair"):
        np.testing.assert_array_equal(np.asarray(getattr(compact, name)), np.asarray(getattr(full, name)))


def test_the_sampler_applies_the_constraints_as_the_planner_would(grids: tuple[Task, SampledGrid, SampledGrid]) -> None:
    task, full, compact = grids
    expected = states_allowed(
        task, full.valid, full.gravity_infeasible, full.lambda_sat, full.condition_number, full.stiffness_n_per_m,
        full.clearance_m,
    )  # fmt: skip
    assert compact.allowed is not None and full.allowed is not None
    np.testing.assert_array_equal(compact.allowed, expected)
    np.testing.assert_array_equal(full.allowed, expected)


def test_constraints_are_applied_while_sampling() -> None:
    task = _coarse(load_task(TASKS / "contact.yaml"), 20.0, 30.0, 2)
    free = sample_task(task)
    usable = free.valid & ~free.gravity_infeasible
    lam, stiffness = (
        float(np.median(np.asarray(getattr(free, n))[usable])) for n in ("lambda_sat", "stiffness_n_per_m")
    )
    bound = dataclasses.replace(task.objective, lambda_sat_min=lam, stiffness_min_n_per_m=stiffness)
    task = dataclasses.replace(task, objective=bound)
    full, compact = sample_task(task), sample_task(task, keep={"condition_number"})
    expected = full.valid & ~full.gravity_infeasible
    with np.errstate(invalid="ignore"):
        expected &= (full.lambda_sat >= lam) & (full.stiffness_n_per_m >= stiffness)
    assert 0 < expected.sum() < (full.valid & ~full.gravity_infeasible).sum()
    np.testing.assert_array_equal(compact.allowed, expected)


def test_the_nearest_pair_is_stored_in_two_bytes_a_state(grids: tuple[Task, SampledGrid, SampledGrid]) -> None:
    task, full, compact = grids
    model = cell_model(task)
    for grid in (full, compact):
        pairs = np.asarray(grid.clearance_pair)
        if model is None:
            assert (pairs == -1).all()
            continue
        assert pairs.dtype == np.int16 and pairs.min() >= -1 and pairs.max() < len(model.pair_names)
        assert (pairs >= 0).any()
