"""summary.json: validated against its models, null with reasons, byte-stable."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import get_args

import pytest
from pydantic import ValidationError

from pipeline.planning.refine import RefineStatus
from pipeline.record.run_record import RunRecord
from pipeline.record.summary import ObjectiveRow, Refinement, normalised_summary, summary_bytes, write_summary
from pipeline.tasks.task import ObjectiveKind, Parameterisation, PlanMode

from .conftest import build_record


def test_summary_json_is_sorted_indented_and_free_of_non_finite_numbers(record: RunRecord, tmp_path: Path) -> None:
    path = write_summary(tmp_path / "summary.json", record.summary)
    text = path.read_text(encoding="utf-8")
    assert "Infinity" not in text and "NaN" not in text
    document = json.loads(text)
    assert list(document) == sorted(document)
    assert text == json.dumps(document, sort_keys=True, indent=2, ensure_ascii=False) + "\n"
    unbounded = document["poses"][1]
    assert unbounded["lambda_sat"] is None and unbounded["null_reasons"] == {"lambda_sat": "inf"}
    assert document["poses"][2]["null_reasons"] == {"condition_number": "inf"}
    assert document["baselines"]["standard"]["null_reasons"] == {"values/5": "nan"}
    gains = document["baselines"]["gain_percent"]
    assert gains["grid_optimum"] is None and gains["null_reasons"] == {"grid_optimum": "nan"}
    assert document["poses"][0]["q_rad"] == record.summary["poses"][0]["q_rad"]  # floats exact


def test_the_same_plan_gives_byte_identical_summaries() -> None:
    assert summary_bytes(build_record(seed=4).summary) == summary_bytes(build_record(seed=4).summary)
    assert summary_bytes(build_record(seed=4).summary) != summary_bytes(build_record(seed=5).summary)


def test_normalising_twice_changes_nothing(record: RunRecord) -> None:
    once = normalised_summary(record.summary)
    assert normalised_summary(once) == once


@pytest.mark.parametrize(
    ("edit", "location"),
    [
        (lambda s: s["poses"][0].pop("beta_rad"), "poses.0.beta_rad"),
        (lambda s: s["poses"][0].__setitem__("q_rad", [0.0] * 6), "poses.0.q_rad"),
        (lambda s: s["poses"][0].__setitem__("branch", 8), "poses.0.branch"),
        (lambda s: s["poses"][0].__setitem__("position_m", [0.0, float("nan"), 0.0]), "poses.0.position_m.1"),
        (lambda s: s["baselines"].pop("refined"), "baselines.refined"),
        (lambda s: s.__setitem__("extra", 1), "extra"),
        (lambda s: s["objective"].pop("kind"), "objective.kind"),
        (lambda s: s["objective"].__setitem__("kind", "speed"), "objective.kind"),
        (lambda s: s["objective"].__setitem__("bonus", 1), "objective.bonus"),
        (lambda s: s["limits"].pop("max_joint_step_rad"), "limits.max_joint_step_rad"),
        (lambda s: s["limits"].__setitem__("max_joint_step_deg", 25), "limits.max_joint_step_deg"),
        (lambda s: s["tool"].__setitem__("com_m", [0.0, 0.0]), "tool.com_m"),
    ],
)
def test_a_malformed_summary_names_the_bad_field(record: RunRecord, edit: object, location: str) -> None:
    summary = copy.deepcopy(record.summary)
    edit(summary)  # type: ignore[operator]
    with pytest.raises(ValidationError) as caught:
        normalised_summary(summary)
    assert location in {".".join(map(str, e["loc"])) for e in caught.value.errors()}


def test_the_summary_names_exactly_the_values_the_task_enums_have() -> None:
    fields = {name: field.annotation for name, field in ObjectiveRow.model_fields.items()}
    assert set(get_args(fields["kind"])) == {kind.value for kind in ObjectiveKind}
    assert set(get_args(fields["mode"])) == {mode.value for mode in PlanMode}
    assert set(get_args(fields["parameterisation"])) == {p.value for p in Parameterisation}
    status = Refinement.model_fields["status"].annotation
    assert set(get_args(status)) == {s.value for s in RefineStatus}
