"""record/assemble.py: pose rows, baseline series, heat maps and warnings, each against its contract."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from pipeline.geometry import quaternion_matrix
from pipeline.indices.registry import LAMBDA_UNBOUNDED
from pipeline.planning.from_task import StandIns
from pipeline.planning.task_plan import plan_task
from pipeline.record.assemble import (
    heat_map,
    motion_warnings,
    pose_rows,
    record_of,
    saturation_warnings,
    series,
    summary_of,
    typed_summary,
)
from pipeline.record.json_codec import canonical_bytes, json_ready
from pipeline.record.summary import Clearance
from pipeline.sampling.grid_index import SolvedIndex
from pipeline.sampling.realise import Realised
from pipeline.tasks.task import ObjectiveKind, Task, load_task

from ..sampling.grids import random_grid
from ..sampling.test_sampler import _coarse

TASKS = Path(__file__).resolve().parents[2] / "tasks"


def test_a_series_reports_the_stand_in_as_unbounded_and_its_worst() -> None:
    got = series(np.array([2.0, LAMBDA_UNBOUNDED, 1.5]), True, 3, LAMBDA_UNBOUNDED)
    assert got.json_object() == {"worst": 1.5, "values": [2.0, None, 1.5], "null_reasons": {"values/1": "inf"}}
    assert got.number("worst") == 1.5
    minimised = series(np.array([4.0, 7.0]), False, 2)
    assert minimised.worst == 7.0 and minimised.values == [4.0, 7.0] and minimised.null_reasons == {}


def test_a_missing_series_is_null_everywhere_with_reasons() -> None:
    got = series(None, True, 2)
    assert got.json_object() == {
        "worst": None,
        "values": [None, None],
        "null_reasons": {"worst": "nan", "values/0": "nan", "values/1": "nan"},
    }
    assert math.isnan(got.number("worst"))


@pytest.mark.parametrize("name", ["lambda_sat", "condition_number"])
def test_a_heat_map_is_the_best_over_the_tool_rotation_of_the_allowed_states(name: str) -> None:
    grid = random_grid(5)
    allowed = grid.valid & ~grid.gravity_infeasible
    plan = SimpleNamespace(branch=np.array([1, 0, 1]))
    plan_b = np.array([3, 0, 2])
    task = SimpleNamespace()
    got = heat_map(task, grid, name, allowed, plan, plan_b)  # type: ignore[arg-type]
    p_count, a_count, b_count, k_count = grid.shape
    values = getattr(grid, name)
    for p, b, k in itertools.product(range(p_count), range(b_count), range(k_count)):
        column = [
            values[p, a, b, k] for a in range(a_count) if allowed[p, a, b, k] and not np.isnan(values[p, a, b, k])
        ]
        expected = (max(column) if name == "lambda_sat" else min(column)) if column else math.nan
        if math.isnan(expected):
            assert math.isnan(got.values[p, b, k])
        else:
            assert got.values[p, b, k] == expected
    assert got.index_name == name
    np.testing.assert_array_equal(got.parameter_rad, grid.parameter_rad)
    np.testing.assert_array_equal(got.path_parameter_index, plan_b)
    np.testing.assert_array_equal(got.path_branch, plan.branch)


@pytest.mark.parametrize("rotations", [1, 2])
def test_a_heat_map_from_the_problem_values_equals_the_one_from_the_grid(rotations: int) -> None:
    grid = random_grid(6)
    allowed = (grid.valid & ~grid.gravity_infeasible)[:, :rotations]
    values = np.asarray(grid.condition_number)[:, :rotations]
    held = np.where(allowed, values, np.nan)  # as build_problem holds them
    narrow = SimpleNamespace(condition_number=values, parameter_rad=grid.parameter_rad)
    plan, plan_b, task = SimpleNamespace(branch=np.array([1, 0, 1])), np.array([3, 0, 2]), SimpleNamespace()
    from_grid = heat_map(task, narrow, "condition_number", allowed, plan, plan_b)  # type: ignore[arg-type]
    from_held = heat_map(task, narrow, "condition_number", allowed, plan, plan_b, held)  # type: ignore[arg-type]
    np.testing.assert_array_equal(from_held.values, from_grid.values)
    assert (from_held.values.base is held) is (rotations == 1)  # one tool rotation: a view, no copy
    # a mask narrower than the held values (a motion refusal's) is still applied
    narrower = allowed & (np.arange(allowed.shape[2])[None, None, :, None] > 0)
    from_grid = heat_map(task, narrow, "condition_number", narrower, plan, plan_b)  # type: ignore[arg-type]
    from_held = heat_map(task, narrow, "condition_number", narrower, plan, plan_b, held)  # type: ignore[arg-type]
    np.testing.assert_array_equal(from_held.values, from_grid.values)


@pytest.mark.parametrize("rotations", [1, 2])
def test_a_lambda_heat_map_from_the_problem_values_and_stand_ins_equals_the_one_from_the_grid(rotations: int) -> None:
    grid = random_grid(7)
    allowed = (grid.valid & ~grid.gravity_infeasible)[:, :rotations]
    values = np.array(grid.lambda_sat)[:, :rotations]
    values[0, 0, 0, :2] = LAMBDA_UNBOUNDED  # finite and equal to the stand-in: stays finite
    assert np.isposinf(values[allowed]).any()
    held = np.where(allowed, np.where(np.isposinf(values), LAMBDA_UNBOUNDED, values), np.nan)  # build_problem's
    narrow = SimpleNamespace(lambda_sat=values, parameter_rad=grid.parameter_rad)
    plan, plan_b, task = SimpleNamespace(branch=np.array([1, 0, 1])), np.array([3, 0, 2]), SimpleNamespace()
    stand_ins = StandIns.of(values, LAMBDA_UNBOUNDED)
    assert stand_ins.nbytes == values[..., 0].size * math.ceil(values.shape[-1] / 8)  # a bit per state, 8 a byte
    from_grid = heat_map(task, narrow, "lambda_sat", allowed, plan, plan_b)  # type: ignore[arg-type]
    from_held = heat_map(task, narrow, "lambda_sat", allowed, plan, plan_b, held, stand_ins)  # type: ignore[arg-type]
    assert from_held.values.tobytes() == from_grid.values.tobytes()
    assert np.isposinf(from_held.values).any() and (from_held.values == LAMBDA_UNBOUNDED).any()
    without = heat_map(task, narrow, "lambda_sat", allowed, plan, plan_b, held)  # type: ignore[arg-type]
    assert not np.isposinf(without.values).any()  # the stand-ins are what gives +inf back


@pytest.mark.parametrize("force", ["[0.0, 0.0, 0.0]", "[0.0, 0.0, 200.0]"])
def test_a_planned_lambda_objective_is_not_kept_twice_and_records_as_if_it_were(tmp_path: Path, force: str) -> None:
    text = (TASKS / "holes.yaml").read_text()
    assert "force_n: [0.0, 0.0, 200.0]" in text
    path = tmp_path / "holes.yaml"
    path.write_text(text.replace("force_n: [0.0, 0.0, 200.0]", f"force_n: {force}"))  # zero: λ_sat unbounded
    task = _coarse(load_task(path), 20.0, 60.0, 3)
    compact = plan_task(task, refine=False)
    stored = plan_task(task, refine=False, also_keep=(ObjectiveKind.LAMBDA_SAT,))
    assert isinstance(compact.grid.lambda_sat, SolvedIndex) and compact.stand_ins is not None
    assert isinstance(stored.grid.lambda_sat, np.ndarray) and stored.stand_ins is None
    got, expected = record_of(compact), record_of(stored)
    assert got.heatmap is not None and expected.heatmap is not None
    assert got.heatmap.values.tobytes() == expected.heatmap.values.tobytes()
    assert bool(np.isposinf(got.heatmap.values).any()) is (force == "[0.0, 0.0, 0.0]")
    assert got.json_summary == expected.json_summary


@pytest.fixture(scope="module")
def holes_plan() -> tuple[Task, Realised]:
    """The planned states of holes.yaml, evaluated exactly."""
    planned = plan_task(load_task(TASKS / "holes.yaml"), refine=False)
    assert planned.realised is not None
    return planned.task, planned.realised


def test_pose_rows_report_the_realised_states(holes_plan: tuple[Task, Realised]) -> None:
    task, plan = holes_plan
    rows = pose_rows(task, plan)
    assert [row.name for row in rows] == [pose.name for pose in task.poses]
    for p, row in enumerate(rows):
        np.testing.assert_array_equal(row.position_m, plan.tcp[p, :3, 3])
        np.testing.assert_allclose(quaternion_matrix(np.array(row.quaternion_wxyz)), plan.tcp[p, :3, :3], atol=1e-12)
        assert row.q_rad == plan.q[p].tolist() and row.e1_rad == plan.q[p, 2]
        assert row.tool_rotation_rad == plan.tool_rotation_rad[p] and row.branch == plan.branch[p]
        assert row.turn == sum(1 << i for i in range(7) if plan.q[p, i] < 0)
        assert row.lambda_sat == plan.lambda_sat[p] and row.saturating_joint == plan.saturating_joint[p] + 1
        assert row.deflection_um == pytest.approx(plan.deflection_m[p] * 1e6, rel=1e-15)
        assert task.environment is None and not {"clearance_m", "nearest_pair"} & set(row.json_object())  # no cell
        assert row.null_reasons == {}


def test_an_unbounded_lambda_is_null_with_its_reason_in_the_row(holes_plan: tuple[Task, Realised]) -> None:
    task, plan = holes_plan
    lam = plan.lambda_sat.copy()
    lam[1] = np.inf
    joints = plan.saturating_joint.copy()
    joints[1] = -1
    unbounded = type(plan)(**{**plan.__dict__, "lambda_sat": lam, "saturating_joint": joints})
    row = pose_rows(task, unbounded)[1]
    assert row.lambda_sat is None and row.null_reasons == {"lambda_sat": "inf"} and row.saturating_joint is None
    assert row.number("lambda_sat") == math.inf


def test_the_saturation_warning_names_the_worst_pose_and_counts_the_rest() -> None:
    task = SimpleNamespace(poses=[SimpleNamespace(name=f"p{i}") for i in range(8)])
    lam = np.array([1.2, 0.9, 0.4, 3.0, 0.8, 0.7, 0.95, 0.99])
    plan = SimpleNamespace(lambda_sat=lam, saturating_joint=np.array([0, 1, 2, 3, 4, 5, 6, 0]))
    (warning,) = saturation_warnings(task, plan)  # type: ignore[arg-type]
    assert (warning.code, warning.pose) == ("wrench_saturates", "p2")
    assert warning.message.startswith("the arm cannot hold the task wrench: worst λ_sat 0.4 < 1 at pose 'p2' ")
    assert "(joint A3 saturates); 6 of 8 poses are below 1 ('p1', 'p2', 'p4', 'p5', 'p6' and 1 more)" in warning.message
    assert saturation_warnings(task, SimpleNamespace(lambda_sat=lam + 1, saturating_joint=lam)) == []  # type: ignore[arg-type]


def test_a_motion_warning_per_colliding_motion() -> None:
    empty = {"worst": None, "values": [None, None], "null_reasons": {"worst": "nan", "values/0": "nan"}}
    colliding = {"from": "a", "to": "b", "clearance_m": 0.004, "pair": "link_4 vs clamp"}
    document = {
        "min_clearance_m": 0.01, "worst_m": 0.02, "worst_pose": "a", "worst_pair": "link_4 vs clamp",
        "values_m": [0.02, 0.03], "baselines": {"standard": empty, "best_constant": empty, "grid_optimum": empty},
        "motion": {"interpolation": "joint", "resolution_rad": 0.0174, "checks": 9, "worst_m": 0.004,
                   "colliding": [colliding], "refused": [{**colliding, "forbidden_state": [1, 0, 3, 6]}]},
    }  # fmt: skip
    clearance = Clearance.model_validate(document)
    assert clearance.json_object() == document  # "from" is read and written under its JSON name
    (warning,) = motion_warnings(clearance)
    assert (warning.code, warning.pose) == ("motion_collides", "b")
    assert warning.message == (
        "the joint motion from 'a' to 'b' comes 4.0 mm close (link_4 vs clamp), below the 10.0 mm limit"
    )
    assert motion_warnings(None) == []


@pytest.mark.parametrize("name", ["holes.yaml", "holes_fixture.yaml", "zero force"])
def test_the_summary_equals_the_one_dumped_from_its_models(name: str, tmp_path: Path) -> None:
    # zero force: λ_sat unbounded at every pose (nulls with their reasons); holes_fixture: the clearance fields
    path = TASKS / name
    if name == "zero force":
        path = tmp_path / "holes.yaml"
        path.write_text((TASKS / "holes.yaml").read_text().replace("force_n: [0.0, 0.0, 200.0]", "force_n: [0, 0, 0]"))
    planned = plan_task(_coarse(load_task(path), 20.0, 60.0, 3), refine=False)
    expected = typed_summary(planned).json_object()
    got = summary_of(planned)
    assert got == expected
    assert canonical_bytes(got, indent=2) == canonical_bytes(expected, indent=2)
    assert (name == "zero force") is any("null_reasons" in row for row in got["poses"])
    # what lets the record take the summary as it is (summary_is_json): json_ready changes nothing, types included
    assert _same_json(json_ready(got), got)
    record = record_of(planned)
    assert record.summary_is_json and record.json_summary is record.summary
    assert _same_json(record.summary, json_ready(record.summary))


def _same_json(a: object, b: object) -> bool:
    """Equal JSON values of the same Python types at every level (a numpy float is not a float here)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same_json(a[key], b[key]) for key in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same_json(x, y) for x, y in zip(a, b, strict=True))
    return a == b
