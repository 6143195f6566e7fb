"""The committed task schema is the generated one, and the example tasks satisfy it."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest

from pipeline.tasks.documents import TaskDocument
from pipeline.tasks.safe_yaml import load_yaml
from pipeline.tasks.schema import SCHEMA_PATH, main, render_task_schema, task_schema

TASKS_DIR = Path(__file__).resolve().parents[2] / "tasks"
TASKS = sorted(TASKS_DIR.glob("*.yaml")) + [TASKS_DIR.parent / "examples" / "planar3.yaml"]


def test_committed_schema_equals_the_generated_one() -> None:
    assert SCHEMA_PATH.read_text(encoding="utf-8") == render_task_schema(), (
        "schemas/task.schema.json is stale: run python -m pipeline.tasks.schema"
    )


def test_check_mode_reports_a_stale_file(tmp_path: Path) -> None:
    target = tmp_path / "task.schema.json"
    assert main(["--check", "--output", str(target)]) == 1  # missing
    assert main(["--output", str(target)]) == 0
    assert main(["--check", "--output", str(target)]) == 0
    target.write_text(target.read_text(encoding="utf-8").replace('"poses"', '"pose"'), encoding="utf-8")
    assert main(["--check", "--output", str(target)]) == 1


def test_schema_states_the_exactly_one_rules_and_forbids_unknown_keys() -> None:
    schema = task_schema()
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert schema["additionalProperties"] is False
    assert all(d.get("additionalProperties") is False for d in schema["$defs"].values())
    pose = schema["$defs"]["PoseModel"]
    assert pose["oneOf"] == [{"required": ["quaternion_wxyz"]}, {"required": ["rotation_matrix"]},
                             {"required": ["euler_deg"]}, {"required": ["approach"]}]  # fmt: skip
    assert schema["$defs"]["FrameModel"]["oneOf"] == [{"required": ["quaternion_wxyz"]},
                                                      {"required": ["rotation_matrix"]},
                                                      {"required": ["euler_deg"]}]  # fmt: skip
    assert schema["$defs"]["ObjectiveModel"]["oneOf"] == [{"required": ["maximise"]}, {"required": ["minimise"]}]
    assert "null" not in json.dumps(schema)  # nulls are rejected, so the schema offers none


@pytest.mark.parametrize("path", TASKS, ids=lambda p: p.name)
def test_example_tasks_validate_against_the_document_model(path: Path) -> None:
    data = load_yaml(path.read_bytes(), str(path)).data
    TaskDocument.model_validate(data)


def _documents() -> list[tuple[str, Any]]:
    return [(p.name, load_yaml(p.read_bytes(), str(p)).data) for p in TASKS]


@pytest.mark.parametrize(("name", "data"), _documents(), ids=[p.name for p in TASKS])
def test_example_tasks_validate_against_the_json_schema(name: str, data: Any) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    validator = jsonschema.Draft202012Validator(json.loads(SCHEMA_PATH.read_text(encoding="utf-8")))
    assert [e.message for e in validator.iter_errors(data)] == [], name


def test_json_schema_rejects_what_the_models_reject() -> None:
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    good = load_yaml((TASKS_DIR / "contact.yaml").read_bytes()).data
    assert validator.is_valid(good)
    two_orientations = copy.deepcopy(good)
    two_orientations["poses"][0]["euler_deg"] = {"convention": "XYZ", "angles": [0, 0, 0]}  # type: ignore[index]
    typo = copy.deepcopy(good)
    typo["tool"]["mas_kg"] = 1.0  # type: ignore[index]
    no_goal = copy.deepcopy(good)
    del no_goal["objective"]["minimise"]  # type: ignore[index, attr-defined]
    null = copy.deepcopy(good)
    null["mass_set"] = None  # type: ignore[index]
    for bad in (two_orientations, typo, no_goal, null):
        assert not validator.is_valid(bad)
