"""Unbounded λ_sat is reported one way everywhere, and a wrench the arm cannot hold warns.

An unbounded λ_sat (the wrench loads no joint) is ``null`` with reason ``"inf"`` in
every JSON series and "unbounded" in the tables, never the planner's finite stand-in.
A plan whose worst λ_sat is below 1 (the task wrench itself saturates a joint) still
plans, but says so in the table, in the summary's ``warnings`` list, in the archive and
in the recording, and no numpy ``RuntimeWarning`` reaches the terminal.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import rerun as rr

from pipeline.indices.registry import LAMBDA_UNBOUNDED
from pipeline.planning.task_plan import plan_task
from pipeline.record import read_archive
from pipeline.record.rerun_recording import log_warnings
from pipeline.tasks.task import load_task

from .conftest import SMALL_TASK, complete_run_problems, invoke

ZERO_WRENCH_TASK = SMALL_TASK.replace("[0.0, 0.0, -40.0]", "[0.0, 0.0, 0.0]")
HUGE_WRENCH_TASK = SMALL_TASK.replace("[0.0, 0.0, -40.0]", "[0.0, 0.0, -1000000.0]")


def _run(tmp_path: Path, text: str) -> tuple[str, dict[str, object], Path]:
    task = tmp_path / "task.yaml"
    task.write_text(text)
    out = tmp_path / "run"
    result = invoke(["run", str(task), "--out", str(out), "--quiet"])
    assert result.exit_code == 0, result.stderr
    assert complete_run_problems(out) == []
    return result.stdout, json.loads((out / "summary.json").read_text()), out


def test_unbounded_lambda_sat_is_null_with_its_reason_in_every_baseline(tmp_path: Path) -> None:
    stdout, summary, _ = _run(tmp_path, ZERO_WRENCH_TASK)
    text = json.dumps(summary)
    assert "1000000000000" not in text and "1e+12" not in text
    baselines = summary["baselines"]
    assert isinstance(baselines, dict)
    for name in ("best_constant", "grid_optimum", "refined", "per_pose_grid_best", "per_pose_continuous_best"):
        series = baselines[name]
        assert series["worst"] is None and series["null_reasons"]["worst"] == "inf", name
        assert series["values"] == [None, None], name
    assert "1e+12" not in stdout and "unbounded" in stdout
    assert "∞" not in stdout


def test_a_wrench_the_arm_cannot_hold_warns_everywhere(tmp_path: Path) -> None:
    stdout, summary, out = _run(tmp_path, HUGE_WRENCH_TASK)
    (warning,) = summary["warnings"]  # type: ignore[misc]
    assert warning["code"] == "wrench_saturates"
    assert warning["pose"] in ("p1", "p2")
    assert "lambda_sat_min: 1" in warning["message"] and "< 1" in warning["message"]
    assert "warning (wrench_saturates)" in stdout and "lambda_sat_min: 1" in stdout
    record = read_archive(out / "plan.mcap")
    assert record.summary["warnings"] == summary["warnings"]
    logged: list[tuple[str, object]] = []

    class Stream:
        def log(self, entity: str, archetype: object, static: bool = False) -> None:
            logged.append((entity, archetype))

    log_warnings(Stream(), record)  # type: ignore[arg-type]
    ((entity, document),) = logged
    assert entity == "warnings" and isinstance(document, rr.TextDocument)
    assert "wrench_saturates" in str(document.text.as_arrow_array()) if document.text else False


def test_a_holdable_wrench_has_no_warning(tmp_path: Path) -> None:
    _, summary, _ = _run(tmp_path, SMALL_TASK)
    assert summary["warnings"] == []


def test_a_huge_wrench_raises_no_floating_point_warning(tmp_path: Path) -> None:
    task_file = tmp_path / "task.yaml"
    task_file.write_text(HUGE_WRENCH_TASK)
    task = load_task(task_file)
    with warnings.catch_warnings(), np.errstate(all="raise"):
        warnings.simplefilter("error", RuntimeWarning)
        planned = plan_task(task)
    assert planned.realised is not None and float(planned.realised.lambda_sat.max()) < 1


@pytest.mark.parametrize("value", [LAMBDA_UNBOUNDED, 2 * LAMBDA_UNBOUNDED])
def test_the_stand_in_never_appears_as_a_number(value: float) -> None:
    from pipeline.record.assemble import series

    got = series(np.array([value, 3.0]), True, 2, LAMBDA_UNBOUNDED)
    assert got.values == [None, 3.0] and got.null_reasons == {"values/0": "inf"} and got.worst == 3.0
    assert got.number("worst") == 3.0 and got.json_object()["values"] == [None, 3.0]
