"""Named frames and approach orientations of task files."""

from __future__ import annotations

import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pipeline.exceptions import InputError
from pipeline.tasks.documents import approach_rotation
from pipeline.tasks.task import parse_task

from . import task_texts

# Line numbers of PLATE are used by the error tests below.
PLATE = """\
name: t
robot: iiwa14
frames:
  fixture: {position_m: [0.5, 0.0, 0.3], euler_deg: {convention: xyz, angles: [0, 0, 90]}}
  plate:
    frame: fixture
    position_m: [0.0, 0.0, 0.1]
    euler_deg: {convention: XYZ, angles: [20, 0, 0]}
redundancy:
  parameterisation: swivel
  step_deg: 10
objective:
  maximise: lambda_sat
limits:
  max_parameter_step_deg: 30
  max_joint_step_deg: 40
poses:
  - generate:
      grid: {first_m: [-0.075, -0.05, 0], pitch_m: [[0.05, 0, 0], [0, 0.05, 0]], count: [4, 3]}
    name: hole
    frame: plate
    approach: [0, 0, -1]
    kind: drill
    wrench: {force_n: [0, 0, 100], frame: tcp}
  - name: park
    position_m: [0.5, 0.0, 0.6]
    quaternion_wxyz: [0, 1, 0, 0]
    kind: mill
"""


def edit(old: str, new: str, text: str = PLATE) -> str:
    return task_texts.edit(old, new, text)


def fails(text: str, line: int, field: str, message: str) -> InputError:
    with pytest.raises(InputError, match="^" + re.escape(f"t.yaml:{line}") + ".*" + re.escape(f"field {field!r}: ")
                       + message) as caught:  # fmt: skip
        parse_task(text, "t.yaml")
    assert (caught.value.line, caught.value.field) == (line, field)
    return caught.value


def test_chained_frames_place_generated_poses_in_the_base_frame() -> None:
    task = parse_task(PLATE, "t.yaml")
    fixture = Rotation.from_euler("xyz", [0, 0, 90], degrees=True).as_matrix()
    plate = fixture @ Rotation.from_euler("XYZ", [20, 0, 0], degrees=True).as_matrix()
    plate_origin = np.array([0.5, 0.0, 0.3]) + fixture @ [0.0, 0.0, 0.1]
    np.testing.assert_allclose(task.frames["plate"][:3, :3], plate, atol=1e-12)
    np.testing.assert_allclose(task.frames["plate"][:3, 3], plate_origin, atol=1e-12)
    np.testing.assert_array_equal(task.frames["base"], np.eye(4))
    assert [p.name for p in task.poses][:2] == ["hole-01", "hole-02"] and len(task.poses) == 13
    for k, pose in enumerate(task.poses[:12]):
        local = np.array([-0.075 + 0.05 * (k % 4), -0.05 + 0.05 * (k // 4), 0.0])
        np.testing.assert_allclose(pose.position_m, plate_origin + plate @ local, atol=1e-12)
        # the drill axis points into the plate: along the plate's -z axis
        np.testing.assert_allclose(pose.rotation[:, 2], -plate[:, 2], atol=1e-12)
        np.testing.assert_allclose(pose.rotation.T @ pose.rotation, np.eye(3), atol=1e-12)
        assert np.linalg.det(pose.rotation) == pytest.approx(1.0)
    np.testing.assert_allclose(task.poses[12].position_m, [0.5, 0.0, 0.6])  # the default frame is base
    assert not task.frames["plate"].flags.writeable


def test_approach_keeps_the_frame_x_axis_as_far_as_it_can() -> None:
    down = approach_rotation(np.array([0.0, 0.0, -2.0]))
    np.testing.assert_allclose(down, np.diag([1.0, -1.0, -1.0]), atol=1e-15)
    tilted = approach_rotation(np.array([0.0, 1.0, 1.0]))
    np.testing.assert_allclose(tilted[:, 0], [1.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(tilted[:, 2], np.array([0.0, 1.0, 1.0]) / np.sqrt(2), atol=1e-15)
    along_x = approach_rotation(np.array([-1.0, 0.0, 0.0]))  # x cannot be kept: the frame's y is
    np.testing.assert_allclose(along_x, [[0, 0, -1], [1, 0, 0], [0, -1, 0]], atol=1e-15)
    for r in (down, tilted, along_x):
        np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-15)
        assert np.linalg.det(r) == pytest.approx(1.0)


def test_a_straight_drill_needs_no_tool_rotation_grid() -> None:
    task = parse_task(PLATE, "t.yaml")
    np.testing.assert_array_equal(task.redundancy.tool_rotation_values(), [0.0])
    straight = edit("robot: iiwa14\n", "robot: iiwa14\ntool: {name: d, mass_kg: 3, com_m: [0, 0, 0.05], "
                    "tcp: {position_m: [0, 0, 0.2], quaternion_wxyz: [0, 0, 0, 1]}}\n")  # fmt: skip
    np.testing.assert_array_equal(parse_task(straight, "t.yaml").redundancy.tool_rotation_values(), [0.0])


def test_approach_needs_a_drill_pose() -> None:
    text = edit("    quaternion_wxyz: [0, 1, 0, 0]\n    kind: mill\n", "    approach: [0, 0, -1]\n    kind: mill\n")
    fails(text, 25, "poses[1]", "approach fixes only the TCP z axis, so it needs kind drill")


def test_unknown_frame_of_a_pose_suggests_the_closest() -> None:
    found = fails(edit("frame: plate", "frame: plat"), 21, "poses[0].frame",
                  r"unknown frame 'plat'; did you mean 'plate'\? \(frames: base, fixture, plate\)")  # fmt: skip
    assert found.pose == "hole-*"


def test_unknown_parent_frame() -> None:
    fails(edit("frame: fixture", "frame: fixtur"), 6, "frames.plate.frame", "unknown frame 'fixtur'")
    fails(edit("frame: fixture", "frame: tcp"), 6, "frames.plate.frame",
          r"unknown frame 'tcp' \('tcp' moves with the robot")  # fmt: skip


def test_frames_given_in_each_other_are_a_cycle() -> None:
    cycle = edit("fixture: {position_m", "fixture: {frame: plate, position_m")
    message = "the frames fixture → plate → fixture are given in each other: one of them must be given in base"
    fails(cycle, 4, "frames.fixture.frame", message)
    fails(edit("frame: fixture", "frame: plate"), 6, "frames.plate.frame", "the frames plate → plate")


def test_reserved_and_malformed_frame_names() -> None:
    fails(edit("  fixture: {", "  base: {", edit("frame: fixture", "frame: base")), 4, "frames.base",
          "'base' is a reserved frame name")  # fmt: skip
    with pytest.raises(InputError, match=r"t.yaml:4, field 'frames.bad name.*names use letters"):
        parse_task(edit("  fixture: {", "  bad name: {"), "t.yaml")


def test_a_frame_needs_exactly_one_orientation() -> None:
    text = edit("    euler_deg: {convention: XYZ, angles: [20, 0, 0]}\n", "")
    fails(text, 6, "frames.plate", r"orientation: give exactly one of .* \(got none\)")
