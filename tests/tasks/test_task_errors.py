"""Every kind of task-file mistake: an InputError naming the file, line, pose and field."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from pipeline.exceptions import InputError, UnknownNameError
from pipeline.tasks.files import MAX_BYTES
from pipeline.tasks.safe_yaml import MAX_NODES
from pipeline.tasks.task import TaskValidationError, load_task, parse_task

from .task_texts import MINIMAL, SECOND_POSE, edit


def fails(
    text: str,
    line: int | None,
    field: str | None,
    message: str,
    pose: str | None = None,
    error: type[InputError] = InputError,
) -> InputError:
    """Assert ``parse_task`` raises ``error`` whose text starts ``t.yaml:LINE, pose, field: MESSAGE``."""
    where = "t.yaml" + (f":{line}" if line is not None else "")
    where += f", pose {pose!r}" if pose is not None else ""
    where += f", field {field!r}" if field is not None else ""
    with pytest.raises(error, match="^" + re.escape(where) + ": .*" + message) as caught:
        parse_task(text, "t.yaml")
    found = caught.value
    assert (found.file, found.line, found.pose, found.field) == ("t.yaml", line, pose, field)
    return found


def test_minimal_task_is_valid() -> None:
    assert parse_task(MINIMAL, "t.yaml").poses[0].line == 12


def test_malformed_yaml() -> None:
    fails(edit("position_m: [0.5, 0.0, 0.5]", "position_m: [0.5, 0.0, 0.5"), 14, None, "malformed YAML")


def test_unknown_top_level_key_suggests_the_closest() -> None:
    fails(edit("robot: iiwa14", "robto: iiwa14"), 2, "robto", r"unknown key 'robto'; did you mean 'robot'\?")


def test_unknown_pose_key_suggests_the_closest_and_lists_the_valid_ones() -> None:
    message = r"did you mean 'position_m'\? \(valid keys: approach, euler_deg, frame, generate, kind, name, position_m"
    found = fails(edit("position_m:", "positon_m:"), 13, "poses[0].positon_m", message, pose="p1")
    assert "segment_break" in found.message


def test_unknown_key_without_a_close_match() -> None:
    fails(
        edit("  step_deg: 10\n", "  step_deg: 10\n  colour: red\n"),
        6,
        "redundancy.colour",
        r"unknown key 'colour' \(valid keys: parameterisation, step_deg, swivel_reference, tool_rotation\)",
    )


def test_key_of_the_other_tcp_form() -> None:
    tool = "tool:\n  name: d\n  tcp: {position_m: [0, 0, 0.1], quaternion_wxyz: [1, 0, 0, 0], tilt_deg: 5}\n"
    fails(edit("redundancy:\n", tool + "redundancy:\n"), 5, "tool.tcp.tilt_deg",
          "a TCP is either position_m with one orientation, or offset_m, tilt_deg and length_m")  # fmt: skip


def test_missing_field_is_reported_on_its_block() -> None:
    fails(edit("    kind: mill\n", ""), 12, "poses[0].kind", "is required but missing", pose="p1")


def test_missing_top_level_block() -> None:
    fails(edit("limits:\n  max_parameter_step_deg: 10\n  max_joint_step_deg: 20\n", ""), 1, "limits",
          "is required but missing")  # fmt: skip


def test_missing_redundancy_step_for_a_7_dof_arm() -> None:
    fails(edit("  step_deg: 10\n", ""), 3, "redundancy.step_deg", "is required for iiwa14, a 7-DOF arm")


def test_wrong_type_names_the_value() -> None:
    fails(edit("step_deg: 10", "step_deg: ten"), 5, "redundancy.step_deg", r"must be a number \(got 'ten'\)")


def test_quoted_number_is_text_not_a_number() -> None:
    fails(edit("step_deg: 10", "step_deg: '10'"), 5, "redundancy.step_deg", r"must be a number \(got '10'\)")


def test_yaml_1_1_boolean_words_are_not_booleans() -> None:
    text = edit("  max_joint_step_deg: 20\n", "  max_joint_step_deg: 20\n  allow_branch_change: yes\n")
    fails(text, 11, "limits.allow_branch_change", r"must be true or false \(got 'yes'\)")


def test_wrong_shape_of_a_vector() -> None:
    fails(edit("[0.5, 0.0, 0.5]", "[0.5, 0.0]"), 13, "poses[0].position_m", "has 2 items, fewer than the 3 needed",
          pose="p1")  # fmt: skip
    fails(edit("[0, 1, 0, 0]", "[0, 1, 0, 0, 0]"), 14, "poses[0].quaternion_wxyz",
          "has 5 items, more than the 4 allowed", pose="p1")  # fmt: skip


def test_a_mapping_where_a_list_is_expected() -> None:
    fails(edit("[0.5, 0.0, 0.5]", "{x: 0.5}"), 13, "poses[0].position_m", "must be a list", pose="p1")


def test_non_unit_quaternion_states_the_tolerance() -> None:
    fails(edit("[0, 1, 0, 0]", "[0, 0.9, 0, 0]"), 14, "poses[0].quaternion_wxyz",
          "the quaternion has norm 0.9; it must be 1 within 0.0001", pose="p1")  # fmt: skip


def test_improper_rotation_matrix() -> None:
    text = edit("quaternion_wxyz: [0, 1, 0, 0]", "rotation_matrix: [[1, 0, 0], [0, 1, 0], [0, 0, -1]]")
    fails(text, 14, "poses[0].rotation_matrix", r"not a rotation: .*det = -1", pose="p1")


def test_nan_is_rejected() -> None:
    fails(edit("[0.5, 0.0, 0.5]", "[0.5, .nan, 0.5]"), 13, "poses[0].position_m[1]",
          r"NaN and infinity are not allowed \(got nan\)", pose="p1")  # fmt: skip


def test_infinity_is_rejected() -> None:
    fails(edit("step_deg: 10", "step_deg: -.inf"), 5, "redundancy.step_deg", r"must be a finite number.*\(got -inf\)")


def test_null_value_is_rejected() -> None:
    fails(edit("step_deg: 10", "step_deg:"), 5, "redundancy.step_deg", "has no value: give one, or leave the key out")


def test_unknown_robot_lists_the_valid_ones() -> None:
    message = "unknown robot 'ur5'; valid: iiwa14, iiwa7, planar3"
    found = fails(edit("robot: iiwa14", "robot: ur5"), 2, "robot", message, error=UnknownNameError)
    assert isinstance(found, UnknownNameError) and found.valid == ("iiwa14", "iiwa7", "planar3")


def test_unknown_mass_set_lists_the_valid_ones() -> None:
    fails(edit("robot: iiwa14\n", "robot: iiwa14\nmass_set: cad\n"), 3, "mass_set",
          "unknown mass set 'cad'; valid: drake, kuka-cad", error=UnknownNameError)  # fmt: skip


def test_empty_pose_list() -> None:
    fails(MINIMAL[: MINIMAL.index("poses:")] + "poses: []\n", 11, "poses", "the pose list is empty")


def test_pose_entry_that_is_not_a_mapping() -> None:
    fails(edit("poses:\n", "poses:\n  - 5\n"), 12, "poses[0]", r"must be a mapping \(got 5\)", pose="poses[0]")


def test_duplicate_key() -> None:
    fails(edit("    kind: mill\n", "    kind: mill\n    kind: drill\n"), 16, None,
          r"duplicate key 'kind' \(first given on line 15\)")  # fmt: skip


def test_duplicate_pose_names() -> None:
    fails(MINIMAL + SECOND_POSE.replace("p2", "p1"), 16, "poses[1].name",
          r"duplicate pose name 'p1' \(first on line 12\)", pose="p1")  # fmt: skip


def test_generated_name_clashing_with_a_pose() -> None:
    entry = "  - generate:\n      holes: {first_m: [0.5, 0, 0.4], pitch_m: [0, 0.01, 0], count: 3}\n" \
            "    name: p\n    quaternion_wxyz: [0, 1, 0, 0]\n    kind: mill\n"  # fmt: skip
    # Reported on the entry's name (its line 3), the prefix that made the clashing name.
    fails(edit("name: p1", "name: p-2") + entry, 18, "poses[1].name", r"duplicate pose name 'p-2'", pose="p-2")


def test_non_utf8_file(tmp_path: Path) -> None:
    path = tmp_path / "latin1.yaml"
    path.write_bytes(edit("name: p1", "name: caf\xe9").encode("latin-1"))
    with pytest.raises(InputError, match=re.escape(f"{path}:12: the file is not valid UTF-8")) as caught:
        load_task(path)
    assert caught.value.line == 12


def test_file_over_the_size_limit(tmp_path: Path) -> None:
    path = tmp_path / "huge.yaml"
    path.write_text(MINIMAL + "#" * MAX_BYTES + "\n", encoding="utf-8")
    with pytest.raises(InputError, match=re.escape(f"{path}: the file is larger than the limit of {MAX_BYTES} bytes")):
        load_task(path)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=re.escape(f"{tmp_path / 'nope.yaml'}: cannot read the file")):
        load_task(tmp_path / "nope.yaml")


def test_alias_bomb() -> None:
    bomb = "bomb:\n  - &l0 [x, x, x, x, x, x, x, x, x, x]\n"
    bomb += "".join(f"  - &l{i} [" + ", ".join([f"*l{i - 1}"] * 10) + "]\n" for i in range(1, 9))
    # Rows l0..l4 expand to 123 455 values; row l5 (line 22) crosses the budget.
    fails(MINIMAL + bomb, 22, None, f"expands to more than {MAX_NODES} values through aliases")


def test_aliases_for_repeated_blocks_are_fine() -> None:
    text = MINIMAL.replace("    kind: mill\n", "    kind: mill\n    wrench: &w {force_n: [0, 0, -10], frame: base}\n")
    text += SECOND_POSE + "    wrench: *w\n"
    task = parse_task(text, "t.yaml")
    assert task.poses[1].wrench.tolist() == [0.0, 0.0, -10.0, 0.0, 0.0, 0.0]


def test_python_object_tag() -> None:
    fails(edit("name: t", "name: !!python/object/apply:os.system ['echo hi']"), 1, None,
          r"Python object tags \(!!python/object/apply:os\.system\) are not allowed")  # fmt: skip


def test_orientation_given_twice_or_not_at_all() -> None:
    twice = edit("    kind: mill\n", "    kind: mill\n    euler_deg: {convention: XYZ, angles: [180, 0, 0]}\n")
    fails(twice, 12, "poses[0]", "give exactly one of quaternion_wxyz, rotation_matrix, euler_deg, approach "
          r"\(got quaternion_wxyz and euler_deg\)", pose="p1")  # fmt: skip
    fails(edit("    quaternion_wxyz: [0, 1, 0, 0]\n", ""), 12, "poses[0]", r"\(got none\)", pose="p1")


def test_zero_direction() -> None:
    text = edit("    kind: mill\n", "    kind: mill\n    stiffness_direction: [0, 0, 0]\n")
    message = r"must be a non-zero direction \(got \[0\.0, 0\.0, 0\.0\]\)"
    fails(text, 16, "poses[0].stiffness_direction", message, pose="p1")


def test_unknown_euler_convention() -> None:
    text = edit("quaternion_wxyz: [0, 1, 0, 0]", "euler_deg: {convention: XYY, angles: [0, 0, 0]}")
    fails(text, 14, "poses[0].euler_deg.convention", r"must be one of 'XYZ', 'xyz'.*\(got 'XYY'\)", pose="p1")


def test_objective_with_both_goals() -> None:
    fails(edit("  maximise: lambda_sat\n", "  maximise: lambda_sat\n  minimise: condition_number\n"), 7, "objective",
          r"give exactly one of maximise, minimise \(got maximise and minimise\)")  # fmt: skip


def test_bad_name() -> None:
    fails(edit("name: t", "name: my task"), 1, "name", r"names use letters, digits.*\(got 'my task'\)")


def test_top_level_must_be_a_mapping() -> None:
    fails("- 1\n- 2\n", 1, None, "the top level must be a mapping")


def test_step_that_does_not_divide_the_circle() -> None:
    fails(edit("step_deg: 10", "step_deg: 7"), 5, "redundancy.step_deg", "does not divide 360")


def test_tool_rotation_range_not_a_whole_number_of_steps() -> None:
    text = edit("  step_deg: 10\n", "  step_deg: 10\n  tool_rotation: {min_deg: -180, max_deg: 170, step_deg: 20}\n")
    fails(text, 6, "redundancy.tool_rotation", "is not a whole number of step_deg")


OFFSET_TOOL = "tool: {name: d, tcp: {offset_m: 0.05, tilt_deg: 0, length_m: 0.1}}\n"


def test_drill_pose_needs_a_tool_rotation_grid_when_the_rotation_matters() -> None:
    text = edit("robot: iiwa14\n", "robot: iiwa14\n" + OFFSET_TOOL, edit("kind: mill", "kind: drill"))
    fails(text, 4, "redundancy.tool_rotation",
          r"drill poses \(the first is 'p1', line 13\) leave the rotation about the tool z axis free: .*"
          r"it matters because the TCP is not on the flange axis")  # fmt: skip
    lateral = edit("    kind: drill\n", "    kind: drill\n    wrench: {force_n: [10, 0, 0], frame: tcp}\n",
                   edit("kind: mill", "kind: drill"))  # fmt: skip
    fails(lateral, 3, "redundancy.tool_rotation", "pose 'p1' has a wrench across the TCP z axis in the tcp frame")
    heavy = (
        "tool: {name: d, mass_kg: 2, com_m: [0.01, 0, 0.05], tcp: {position_m: [0, 0, 0.1], "
        "quaternion_wxyz: [1, 0, 0, 0]}}\n"
    )
    fails(edit("robot: iiwa14\n", "robot: iiwa14\n" + heavy, edit("kind: mill", "kind: drill")), 4,
          "redundancy.tool_rotation", "the tool's centre of mass is off the flange axis")  # fmt: skip


def test_mode_that_holds_the_other_parameter() -> None:
    fails(edit("robot: iiwa14\n", "robot: iiwa14\nmode: constant-e1\n"), 3, "mode",
          "mode constant-e1 holds E1 constant, so it needs redundancy.parameterisation e1")  # fmt: skip


def test_stiffness_objective_needs_joint_stiffness() -> None:
    text = edit("maximise: lambda_sat", "maximise: stiffness", edit("robot: iiwa14", "robot: iiwa7"))
    fails(text, 7, "objective.maximise", "iiwa7 has no identified joint stiffness")


def test_generator_geometry_error_is_located_in_its_entry() -> None:
    entry = (
        "  - generate:\n      arc: {centre_m: [0.5, 0, 0.4], start_m: [0.6, 0, 0.5], axis: [0, 0, 1], "
        "angle_deg: 90, spacing_m: 0.01}\n    name: a\n    quaternion_wxyz: [0, 1, 0, 0]\n    kind: contact\n"
    )
    fails(MINIMAL + entry, 17, "poses[1].generate.arc.start_m", r"start_m is 0\.1 m off the plane", pose="a-*")


def test_generator_with_too_many_points() -> None:
    entry = "  - generate:\n      line: {start_m: [0.5, 0, 0.4], end_m: [0.5, 0.2, 0.4], spacing_m: 1.0e-6}\n" \
            "    name: l\n    quaternion_wxyz: [0, 1, 0, 0]\n    kind: contact\n"  # fmt: skip
    fails(MINIMAL + entry, 17, "poses[1].generate.line.spacing_m", "makes more than 10000 points", pose="l-*")


def test_several_problems_are_listed_in_line_order() -> None:
    text = edit("kind: mill", "kind: polish", edit("step_deg: 10", "step_deg: 7", edit("name: t", "name: a b")))
    found = fails(text, 1, "name", "names use letters", error=TaskValidationError)
    assert isinstance(found, TaskValidationError)
    assert [p.line for p in found.problems] == [1, 5, 15]
    assert re.search(r"\n  also t\.yaml:5, field 'redundancy\.step_deg': .*\n  also t\.yaml:15, pose 'p1', "
                     r"field 'poses\[0\]\.kind': must be one of 'drill', 'mill' or 'contact'", str(found))  # fmt: skip


PLANAR = """\
name: pl
robot: planar3
redundancy:
  tool_rotation: {min_deg: -180, max_deg: 170, step_deg: 10}
objective:
  maximise: lambda_sat
limits:
  max_parameter_step_deg: 10
  max_joint_step_deg: 20
poses:
  - name: m
    position_m: [0.5, 0.5, 0.0]
    quaternion_wxyz: [1, 0, 0, 0]
    kind: drill
    wrench: {force_n: [5.5, 27.5, 0], frame: base}
"""


def test_planar_task_is_valid() -> None:
    assert parse_task(PLANAR, "t.yaml").poses[0].name == "m"


def test_planar_pose_off_the_plane() -> None:
    fails(edit("[0.5, 0.5, 0.0]", "[0.5, 0.5, 0.1]", PLANAR), 11, "poses[0]", "planar3 works in the plane z = 0",
          pose="m")  # fmt: skip
    fails(edit("[5.5, 27.5, 0]", "[5.5, 27.5, 1]", PLANAR), 11, "poses[0]", "the force no z component", pose="m")


def test_planar_arm_has_no_swivel_parameter_tool_or_mass_set() -> None:
    fails(edit("redundancy:\n", "redundancy:\n  parameterisation: swivel\n", PLANAR), 4,
          "redundancy.parameterisation", "planar3 has no swivel angle or E1")  # fmt: skip
    fails(edit("robot: planar3\n", "robot: planar3\nmass_set: drake\n", PLANAR), 3, "mass_set",
          "planar3 has a single set of masses")  # fmt: skip
    tool = "tool:\n  name: d\n  tcp: {offset_m: 0, tilt_deg: 0, length_m: 0.1}\n"
    fails(edit("redundancy:\n", tool + "redundancy:\n", PLANAR), 4, "tool", "remove tool")
    fails(edit("robot: planar3\n", "robot: planar3\nmode: fixed\n", PLANAR), 3, "mode", "use mode varying")
