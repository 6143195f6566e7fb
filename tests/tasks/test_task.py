"""Task loading: the example tasks, SI conversion, orientations, generators and defaults."""

from __future__ import annotations

import math
import typing
from pathlib import Path

import numpy as np
import pytest

from pipeline.exceptions import InputError
from pipeline.geometry import EULER_CONVENTIONS
from pipeline.robots import get_robot
from pipeline.robots.model import Tool, tcp_from_offset_tilt
from pipeline.robots.planar3 import PLANAR3
from pipeline.tasks.documents import EulerConvention, WrenchModel
from pipeline.tasks.task import (
    ObjectiveKind,
    Parameterisation,
    PlanMode,
    PoseKind,
    WrenchFrame,
    load_task,
    parse_task,
)

from .task_texts import MINIMAL

TASKS = Path(__file__).resolve().parents[2] / "tasks"
# Rotations built from a few trigonometric products: a few ulps.
TOL = 1e-12


def rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("path", sorted(TASKS.glob("*.yaml")), ids=lambda p: p.name)
def test_every_example_task_loads_with_a_header_comment(path: Path) -> None:
    task = load_task(path)
    assert task.source == str(path)
    assert task.poses and all(p.line is not None for p in task.poses)
    header = path.read_text(encoding="utf-8").splitlines()[:3]
    assert all(line.startswith("#") for line in header), "each example starts with a comment on what it is"


def test_examples_cover_the_four_use_cases_and_the_cell() -> None:
    names = sorted(p.name for p in TASKS.glob("*.yaml"))
    assert names == ["contact.yaml", "holes.yaml", "holes_fixture.yaml", "milling.yaml"]


def test_holes_task_in_si_units() -> None:
    task = load_task(TASKS / "holes.yaml")
    assert task.robot is get_robot("iiwa14") and task.masses.name == "drake"
    assert [p.name for p in task.poses] == [f"hole-{k:02d}" for k in range(1, 14)]
    expected = [[0.58, y, 0.74] for y in np.linspace(-0.3, 0.3, 13)]
    np.testing.assert_allclose([p.position_m for p in task.poses], expected, rtol=0, atol=1e-12)
    nominal = task.poses[6]
    np.testing.assert_allclose(nominal.rotation, rz(math.radians(-46.7132)), rtol=0, atol=TOL)
    # −46.7132° is seed 001's −0.8153 rad to the 4 decimals given there (5e-7 rad).
    assert abs(math.radians(-46.7132) - (-0.8153)) < 1e-6
    assert nominal.kind is PoseKind.DRILL and nominal.wrench_frame is WrenchFrame.TCP
    np.testing.assert_array_equal(nominal.wrench, [0.0, 0.0, 200.0, 0.0, 0.0, 0.0])
    assert not any(p.segment_break for p in task.poses)
    assert task.tool.mass_kg == 5.0 and task.tool.com_m == (0.0, 0.02, 0.08)
    assert task.tool.tcp == tcp_from_offset_tilt(0.05, math.radians(20.0), 0.20)
    # The drill axis is not the flange axis (else the tool rotation would only turn joint 7).
    assert task.tool.tcp_matrix[2, 2] < math.cos(math.radians(10.0))
    grid = task.redundancy
    assert grid.parameterisation is Parameterisation.SWIVEL
    assert grid.parameter_values().size == 72 and grid.tool_rotation_values().size == 24
    np.testing.assert_allclose(grid.tool_rotation_values()[[0, -1]], np.radians([-180.0, 165.0]), rtol=0, atol=TOL)
    assert task.objective.kind is ObjectiveKind.LAMBDA_SAT and task.mode is PlanMode.VARYING
    assert task.fixed_value_rad == 0.0
    assert task.limits.max_parameter_step_rad == pytest.approx(math.radians(15), abs=1e-15)
    assert task.limits.max_tool_rotation_step_rad == pytest.approx(math.radians(30), abs=1e-15)
    assert task.limits.max_joint_step_rad == pytest.approx(math.radians(25), abs=1e-15)
    assert task.limits.allow_branch_change is False


def test_milling_task_points_the_spindle_along_base_y() -> None:
    task = load_task(TASKS / "milling.yaml")
    assert len(task.poses) == 21
    np.testing.assert_allclose(task.poses[0].position_m, [-0.25, 0.5, 0.975], rtol=0, atol=1e-12)
    np.testing.assert_allclose(task.poses[-1].position_m, [0.25, 0.5, 0.975], rtol=0, atol=1e-12)
    # KUKA A, B, C = 0, 90°, −90° (intrinsic Z-Y'-X''): TCP x down, y along −x, z along +y.
    expected = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])
    for pose in task.poses:
        np.testing.assert_allclose(pose.rotation, expected, rtol=0, atol=TOL)
    assert task.objective.kind is ObjectiveKind.STIFFNESS
    np.testing.assert_array_equal(task.objective.stiffness_direction, [0.0, 1.0, 0.0])  # type: ignore[arg-type]
    np.testing.assert_array_equal(task.poses[0].wrench, [30.0, 50.0, 0.0, 0.0, 0.5, 0.0])
    assert task.poses[0].wrench_frame is WrenchFrame.BASE
    assert task.tool.tcp_matrix[2, 3] == 0.12
    assert task.redundancy.tool_rotation_values().tolist() == [0.0]


def test_contact_task_presses_down_with_40_newtons_at_constant_e1() -> None:
    task = load_task(TASKS / "contact.yaml")
    assert task.redundancy.parameterisation is Parameterisation.E1 and task.mode is PlanMode.CONSTANT_E1
    assert task.objective.kind is ObjectiveKind.CONDITION_NUMBER
    assert len(task.poses) == 21
    np.testing.assert_allclose(np.diff([p.position_m[1] for p in task.poses]), 0.01, rtol=0, atol=1e-12)
    np.testing.assert_allclose(task.poses[0].rotation, np.diag([1.0, -1.0, -1.0]), rtol=0, atol=TOL)
    np.testing.assert_array_equal(task.poses[5].wrench, [0.0, 0.0, -40.0, 0.0, 0.0, 0.0])


def test_planar3_task_uses_the_planar_hook() -> None:
    task = load_task(TASKS.parent / "examples" / "planar3.yaml")
    assert task.robot is PLANAR3
    assert task.redundancy.parameterisation is Parameterisation.NONE
    assert task.redundancy.parameter_values().size == 1
    theta = task.redundancy.tool_rotation_values()
    assert theta.size == 360
    np.testing.assert_allclose(theta[[0, -1]], np.radians([-180.0, 179.0]), rtol=0, atol=TOL)
    (pose,) = task.poses
    np.testing.assert_array_equal(pose.position_m, [0.5, 0.5, 0.0])
    np.testing.assert_array_equal(pose.wrench, [5.5, 27.5, 0.0, 0.0, 0.0, 0.0])
    assert task.masses.mass_kg == (1.5, 1.0, 0.5)
    np.testing.assert_allclose([c[0] for c in task.masses.com_m], [0.35, 0.3, 0.264], rtol=0, atol=1e-15)
    assert task.tool == Tool()


def test_load_task_and_parse_task_agree() -> None:
    path = TASKS / "milling.yaml"
    loaded, parsed = load_task(path), parse_task(path.read_text(encoding="utf-8"), str(path))
    assert loaded.name == parsed.name and len(loaded.poses) == len(parsed.poses)
    for a, b in zip(loaded.poses, parsed.poses, strict=True):
        np.testing.assert_array_equal(a.matrix, b.matrix)
        assert a.line == b.line


def test_defaults_of_a_minimal_task() -> None:
    task = parse_task(MINIMAL)
    assert task.source == "<memory>" and task.name == "t"
    assert task.masses is get_robot("iiwa14").mass_sets[0]
    assert task.tool == Tool()  # no tool: the TCP is the flange
    assert task.mode is PlanMode.VARYING and task.fixed_value_rad == 0.0
    assert task.limits.max_tool_rotation_step_rad == pytest.approx(2 * math.pi, abs=1e-15)
    assert task.limits.allow_branch_change is False
    assert task.objective.stiffness_direction is None and task.objective.lambda_sat_min is None
    (pose,) = task.poses
    assert pose.line == 12 and pose.segment_break is False and pose.stiffness_direction is None
    np.testing.assert_array_equal(pose.wrench, np.zeros(6))
    np.testing.assert_allclose(pose.matrix, [[1, 0, 0, 0.5], [0, -1, 0, 0], [0, 0, -1, 0.5], [0, 0, 0, 1]], atol=TOL)
    assert task.redundancy.tool_rotation_values().tolist() == [0.0]


def test_pose_arrays_are_read_only() -> None:
    pose = parse_task(MINIMAL).poses[0]
    with pytest.raises(ValueError):
        pose.position_m[0] = 1.0
    with pytest.raises(ValueError):
        pose.rotation[0, 0] = 1.0


def test_directions_are_normalised_and_degrees_converted() -> None:
    text = MINIMAL.replace("  maximise: lambda_sat\n", "  maximise: lambda_sat\n  stiffness_direction: [0, 3, 4]\n"
                                                        "  lambda_sat_min: 1.5\n")  # fmt: skip
    pose_extra = "    stiffness_direction: [2, 0, 0]\n    segment_break: true\n"
    text = text.replace("    kind: mill\n", "    kind: mill\n" + pose_extra)
    text = text.replace("name: t\n", "name: t\nmode: fixed\nfixed_deg: -30\n")
    task = parse_task(text)
    np.testing.assert_allclose(task.objective.stiffness_direction, [0.0, 0.6, 0.8], rtol=0, atol=1e-15)  # type: ignore[arg-type]
    np.testing.assert_array_equal(task.poses[0].stiffness_direction, [1.0, 0.0, 0.0])  # type: ignore[arg-type]
    assert task.objective.lambda_sat_min == 1.5
    assert task.poses[0].segment_break is True
    assert task.mode is PlanMode.FIXED and task.fixed_value_rad == pytest.approx(math.radians(-30), abs=1e-15)


def test_explicit_tcp_transform_and_inertia() -> None:
    tool = (
        "tool:\n  name: probe\n  mass_kg: 1.2\n  com_m: [0, 0, 0.05]\n  inertia_kgm2: [0.001, 0.002, 0.003]\n"
        "  tcp:\n    position_m: [0.01, 0.02, 0.15]\n    euler_deg: {convention: xyz, angles: [0, 0, 90]}\n"
    )
    task = parse_task(MINIMAL.replace("redundancy:\n", tool + "redundancy:\n"))
    expected = np.eye(4)
    expected[:3, :3] = rz(math.pi / 2)
    expected[:3, 3] = [0.01, 0.02, 0.15]
    np.testing.assert_allclose(task.tool.tcp_matrix, expected, rtol=0, atol=TOL)
    assert task.tool.inertia_kgm2 == (0.001, 0.002, 0.003) and task.tool.com_m == (0.0, 0.0, 0.05)


def test_generated_poses_carry_names_lines_and_segment_breaks() -> None:
    entry = (
        "  - generate:\n      grid: {first_m: [0.5, -0.1, 0.4], pitch_m: [[0, 0.1, 0], [0.05, 0, 0]], count: [3, 2],"
        " serpentine: true}\n    name: g\n    euler_deg: {convention: XYZ, angles: [180, 0, 0]}\n    kind: drill\n"
        "    segment_break: true\n    segment_break_between: false\n"
        "  - generate:\n      arc: {centre_m: [0.5, 0, 0.4], start_m: [0.6, 0, 0.4], axis: [0, 0, 1], angle_deg: 90,"
        " spacing_m: 0.08}\n    name: a\n    quaternion_wxyz: [0, 1, 0, 0]\n    kind: contact\n"
        "    segment_break_between: true\n"
    )
    text = MINIMAL.replace("redundancy:\n", "redundancy:\n  tool_rotation: {min_deg: -90, max_deg: 90, step_deg: 30}\n")
    task = parse_task(text + entry)
    names = [p.name for p in task.poses]
    assert names == ["p1", "g-1", "g-2", "g-3", "g-4", "g-5", "g-6", "a-1", "a-2", "a-3"]
    assert [p.segment_break for p in task.poses] == [False, True, False, False, False, False, False,
                                                     False, True, True]  # fmt: skip
    assert [p.line for p in task.poses] == [13] + [17] * 6 + [24] * 3  # one line added above the poses
    np.testing.assert_allclose(task.poses[4].position_m, [0.55, 0.1, 0.4], rtol=0, atol=1e-12)  # serpentine row 2
    np.testing.assert_allclose(task.poses[8].position_m, [0.5 + 0.1 / math.sqrt(2), 0.1 / math.sqrt(2), 0.4],
                               rtol=0, atol=1e-12)  # fmt: skip
    assert task.redundancy.tool_rotation_values().size == 7


def test_twenty_poses_are_zero_padded_to_two_digits() -> None:
    entry = "  - generate:\n      holes: {first_m: [0.5, 0, 0.4], pitch_m: [0, 0.01, 0], count: 20}\n" \
            "    name: h\n    quaternion_wxyz: [0, 1, 0, 0]\n    kind: mill\n"  # fmt: skip
    names = [p.name for p in parse_task(MINIMAL + entry).poses]
    assert names[1:3] == ["h-01", "h-02"] and names[-1] == "h-20"


def test_quaternion_tolerance_boundary() -> None:
    # Norm 1 + 0.9e-4 passes and is normalised; 1 + 1.1e-4 is rejected (tolerance 1e-4).
    for scale, accepted in ((1 + 0.9e-4, True), (1 + 1.1e-4, False)):
        text = MINIMAL.replace("quaternion_wxyz: [0, 1, 0, 0]", f"quaternion_wxyz: [0, {scale!r}, 0, 0]")
        if accepted:
            np.testing.assert_allclose(parse_task(text).poses[0].rotation, np.diag([1.0, -1.0, -1.0]), atol=TOL)
        else:
            with pytest.raises(InputError, match=r"must be 1 within 0\.0001"):
                parse_task(text)


def test_four_decimal_rotation_matrix_is_projected_onto_a_rotation() -> None:
    text = MINIMAL.replace(
        "quaternion_wxyz: [0, 1, 0, 0]", "rotation_matrix: [[0.7071, -0.7071, 0], [0.7071, 0.7071, 0], [0, 0, 1]]"
    )
    rotation = parse_task(text).poses[0].rotation
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), rtol=0, atol=1e-15)
    np.testing.assert_allclose(rotation, rz(math.pi / 4), rtol=0, atol=1e-15)


def test_the_schema_offers_every_convention_the_code_knows() -> None:
    assert typing.get_args(EulerConvention) == EULER_CONVENTIONS
    assert len(set(EULER_CONVENTIONS)) == 24


def test_the_schema_offers_exactly_the_wrench_frames_the_code_knows() -> None:
    # The document spells the frames as a Literal (so the schema lists them); WrenchFrame is the one enum.
    frames = typing.get_args(WrenchModel.model_fields["frame"].annotation)
    assert sorted(frames) == sorted(frame.value for frame in WrenchFrame)
