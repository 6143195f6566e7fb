"""Study files: what they expand to, and every mistake named by file, line and field."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from pipeline.exceptions import InputError, UnknownNameError
from pipeline.sweep.study import StudyValidationError, load_study

from .conftest import SMALL_STUDY, SMALL_TASK, write_files


def edit(old: str, new: str, text: str = SMALL_STUDY) -> str:
    if old not in text:
        raise ValueError(f"{old!r} is not in the text")
    return text.replace(old, new, 1)


def fails(
    tmp_path: Path,
    study: str,
    line: int | None,
    field: str | None,
    message: str,
    error: type[InputError] = InputError,
    task: str = SMALL_TASK,
) -> InputError:
    """Assert loading ``study`` raises ``error`` whose text starts ``<study>:LINE, field 'FIELD': ...MESSAGE``."""
    path = write_files(tmp_path, study, task)
    where = f"{path}" + (f":{line}" if line is not None else "") + (f", field {field!r}" if field else "")
    with pytest.raises(error, match="^" + re.escape(where) + ": .*" + re.escape(message)) as caught:
        load_study(path)
    found = caught.value
    assert (found.file, found.line, found.field) == (str(path), line, field)
    return found


def test_the_small_study_expands_in_axis_order(study_file: Path) -> None:
    study = load_study(study_file)
    assert [axis.name for axis in study.axes] == ["tool.offset_m", "base.x_m"]
    assert study.variant_count == 6
    assert study.axis("base.x_m").values == (-0.05, 0.05, 2.0)  # type: ignore[union-attr]
    assert study.axis("robot") is None
    assert study.task.name == "small" and len(study.task.poses) == 3


def test_axis_order_does_not_follow_the_file(tmp_path: Path) -> None:
    text = "name: s\ntask: small.yaml\nvary:\n  base:\n    yaw_deg: [0, 10]\n    x_m: [0.0]\n  robot: [iiwa7]\n"
    study = load_study(write_files(tmp_path, text))
    assert [axis.name for axis in study.axes] == ["robot", "base.x_m", "base.yaw_deg"]


def test_ranges_by_count_and_by_step(tmp_path: Path) -> None:
    text = edit("offset_m: [0.0, 0.1]", "offset_m: {start: 0.0, stop: 0.1, count: 3}")
    text = edit("x_m: [-0.05, 0.05, 2.0]", "x_m: {start: -0.2, stop: 0.2, step: 0.1}", text)
    study = load_study(write_files(tmp_path, text))
    offsets = study.axis("tool.offset_m").values  # type: ignore[union-attr]
    xs = study.axis("base.x_m").values  # type: ignore[union-attr]
    # The ends as typed, the interior rounded to 12 decimals: the decimals a person means.
    assert offsets == (0.0, 0.05, 0.1)
    assert xs == (-0.2, -0.1, 0.0, 0.1, 0.2)
    assert study.variant_count == 15


def test_grid_override_replaces_the_base_grid(tmp_path: Path) -> None:
    text = edit("vary:", "redundancy: {step_deg: 60, tool_rotation_step_deg: 120}\nvary:")
    study = load_study(write_files(tmp_path, text))
    grid = study.task.redundancy
    assert math.isclose(grid.step_rad, math.radians(60), rel_tol=1e-15)
    assert grid.parameter_values().size == 6
    # -180 .. 120 deg at 120 deg steps: -180, -60, 60.
    assert [round(math.degrees(v), 9) for v in grid.tool_rotation_values()] == [-180.0, -60.0, 60.0]
    assert study.redundancy_override_deg == {"step_deg": 60.0, "tool_rotation_step_deg": 120.0}


def test_the_fingerprint_follows_the_base_task_and_the_axes(tmp_path: Path) -> None:
    first = load_study(write_files(tmp_path)).fingerprint()
    assert load_study(write_files(tmp_path)).fingerprint() == first
    other_task = load_study(write_files(tmp_path, task=SMALL_TASK.replace("mass_kg: 5.0", "mass_kg: 5.5")))
    assert other_task.fingerprint() != first
    other_axis = load_study(write_files(tmp_path, edit("[0.0, 0.1]", "[0.0, 0.2]")))
    assert other_axis.fingerprint() != first


def test_unknown_key_suggests_the_closest(tmp_path: Path) -> None:
    message = "unknown key 'ofset_m'; did you mean 'offset_m'?"
    fails(tmp_path, edit("offset_m:", "ofset_m:"), 5, "vary.tool.ofset_m", message)


def test_not_a_number_in_a_list(tmp_path: Path) -> None:
    fails(tmp_path, edit("[-0.05, 0.05, 2.0]", "[-0.05, near, 2.0]"), 7, "vary.base.x_m[1]", "must be a number")


def test_an_axis_that_is_neither_list_nor_range(tmp_path: Path) -> None:
    fails(tmp_path, edit("[-0.05, 0.05, 2.0]", "0.05"), 7, "vary.base.x_m", "must be a list of numbers or a range")


def test_a_range_needs_count_or_step(tmp_path: Path) -> None:
    fails(
        tmp_path,
        edit("[-0.05, 0.05, 2.0]", "{start: 0, stop: 1}"),
        7,
        "vary.base.x_m",
        "a range gives exactly one of count and step",
    )


def test_a_range_of_whole_steps(tmp_path: Path) -> None:
    fails(
        tmp_path,
        edit("[-0.05, 0.05, 2.0]", "{start: 0, stop: 1, step: 0.3}"),
        7,
        "vary.base.x_m",
        "is not a whole number of step = 0.3",
    )


def test_a_range_backwards(tmp_path: Path) -> None:
    fails(
        tmp_path, edit("[-0.05, 0.05, 2.0]", "{start: 1, stop: 0, count: 2}"), 7, "vary.base.x_m", "needs start <= stop"
    )


def test_tilt_outside_its_range(tmp_path: Path) -> None:
    text = edit("offset_m: [0.0, 0.1]", "tilt_deg: [0.0, 95.0]")
    fails(tmp_path, text, 5, "vary.tool.tilt_deg[1]", "95 is outside the allowed range [-90, 90]")


def test_range_end_outside_its_range(tmp_path: Path) -> None:
    text = edit("offset_m: [0.0, 0.1]", "mass_kg: {start: -1.0, stop: 2.0, count: 4}")
    fails(tmp_path, text, 5, "vary.tool.mass_kg.start", "-1 is outside the allowed range [0, inf]")


def test_a_value_given_twice(tmp_path: Path) -> None:
    fails(tmp_path, edit("[0.0, 0.1]", "[0.0, 0.0]"), 5, "vary.tool.offset_m[1]", "0.0 is given twice")


def test_null_value(tmp_path: Path) -> None:
    fails(tmp_path, edit("offset_m: [0.0, 0.1]", "offset_m:"), 5, "vary.tool.offset_m", "has no value")


def test_too_many_variants(tmp_path: Path) -> None:
    fails(
        tmp_path,
        edit("vary:", "max_variants: 4\nvary:"),
        4,
        "vary",
        "the study has 6 variants (2 × 3), more than max_variants = 4",
    )


def test_nothing_to_vary(tmp_path: Path) -> None:
    text = "name: s\ntask: small.yaml\nvary: {}\n"
    fails(tmp_path, text, 3, "vary", "give at least one parameter to vary")


def test_vary_is_required(tmp_path: Path) -> None:
    fails(tmp_path, "name: s\ntask: small.yaml\n", 1, "vary", "is required but missing")


def test_unknown_robot(tmp_path: Path) -> None:
    text = edit("vary:\n", "vary:\n  robot: [iiwa14, kr16]\n")
    found = fails(tmp_path, text, 4, "vary.robot[1]", "unknown robot 'kr16'; valid: iiwa14, iiwa7", UnknownNameError)
    assert isinstance(found, UnknownNameError) and found.valid == ("iiwa14", "iiwa7")


def test_robot_without_the_base_mass_set(tmp_path: Path) -> None:
    task = SMALL_TASK.replace("mass_set: drake", "mass_set: kuka-cad")
    text = edit("vary:\n", "vary:\n  robot: [iiwa7]\n")
    fails(tmp_path, text, 4, "vary.robot[0]", "iiwa7 has no mass set 'kuka-cad' (the base task's)", task=task)


def test_robot_without_stiffness_for_a_stiffness_objective(tmp_path: Path) -> None:
    task = SMALL_TASK.replace("maximise: lambda_sat", "maximise: stiffness")
    text = edit("vary:\n", "vary:\n  robot: [iiwa7]\n")
    fails(tmp_path, text, 4, "vary.robot[0]", "iiwa7 has no identified joint stiffness", task=task)


def test_missing_base_task(tmp_path: Path) -> None:
    fails(tmp_path, edit("task: small.yaml", "task: nothere.yaml"), 2, "task", "no base task file at")


def test_grid_step_that_does_not_divide_the_circle(tmp_path: Path) -> None:
    fails(tmp_path, edit("vary:", "redundancy: {step_deg: 7}\nvary:"), 3, "redundancy.step_deg", "does not divide 360")


def test_design_parameters_need_a_design_tcp(tmp_path: Path) -> None:
    task = SMALL_TASK.replace(
        "tcp: {offset_m: 0.05, tilt_deg: 30.0, length_m: 0.20}",
        "tcp: {position_m: [0.0, 0.0, 0.2], quaternion_wxyz: [1, 0, 0, 0]}",
    )
    fails(tmp_path, SMALL_STUDY, 4, "vary.tool", "(missing: tilt_deg, length_m)", task=task)


def test_problems_in_the_base_task_name_the_base_task(tmp_path: Path) -> None:
    path = write_files(tmp_path, SMALL_STUDY, SMALL_TASK.replace("step_deg: 30\n", "step_deg: 7\n"))
    with pytest.raises(InputError) as caught:
        load_study(path)
    assert caught.value.file == str(tmp_path / "small.yaml")
    assert caught.value.field == "redundancy.step_deg"


def test_several_problems_are_listed_first_line_first(tmp_path: Path) -> None:
    text = edit("offset_m: [0.0, 0.1]", "offset_m: [0.0, x]")
    text = edit("name: small-study", "name: small study", text)
    found = fails(tmp_path, text, 1, "name", "names use letters", StudyValidationError)
    assert isinstance(found, StudyValidationError)
    assert [(p.line, p.field) for p in found.problems] == [(1, "name"), (5, "vary.tool.offset_m[1]")]
