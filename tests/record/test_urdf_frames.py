"""URDF joint transforms and batched quaternions against the project's kinematics and scipy."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.geometry import quaternions_xyzw
from pipeline.kinematics.forward import chain_frames, tcp_poses
from pipeline.record.urdf_frames import joint_frames, joint_transforms, parse_joints
from pipeline.robots.iiwa import IIWA14
from pipeline.robots.urdf import arm_urdf

from .conftest import JOINT_NAMES, TOOL, build_record


def test_parsed_joints_follow_the_urdf() -> None:
    joints = parse_joints(arm_urdf(IIWA14, None, TOOL))
    assert [j.name for j in joints] == [*JOINT_NAMES, "flange_joint", "tool_joint", "tcp_joint"]
    assert [j.moving for j in joints] == [True] * 7 + [False] * 3
    assert (joints[0].parent, joints[0].child, joints[-1].child) == ("link_0", "link_1", "tcp")


def test_composed_joint_transforms_equal_the_batched_kinematics() -> None:
    rng = np.random.default_rng(11)
    q = rng.uniform(-1.0, 1.0, (5, 3, 7)) * np.asarray(IIWA14.q_max_rad)
    transforms = joint_transforms(parse_joints(arm_urdf(IIWA14, None, TOOL)), JOINT_NAMES, q)
    assert transforms.shape == (5, 3, 10, 4, 4)
    frames = chain_frames(IIWA14, q)
    pose = np.broadcast_to(np.eye(4), q.shape[:-1] + (4, 4))
    for j in range(7):
        pose = pose @ transforms[..., j, :, :]
        # Tolerance: a chain of 7 products of unit-scale matrices, round-off ~1e-15.
        np.testing.assert_allclose(pose[..., :3, :3], frames.rotations[..., j, :, :], atol=1e-12)
        np.testing.assert_allclose(pose[..., :3, 3], frames.positions[..., j, :], atol=1e-12)
    for j in range(7, 10):
        pose = pose @ transforms[..., j, :, :]
    np.testing.assert_allclose(pose, tcp_poses(IIWA14, TOOL, q), atol=1e-12)


def test_a_moving_joint_without_an_angle_is_reported() -> None:
    joints = parse_joints(arm_urdf(IIWA14, None, TOOL))
    with pytest.raises(ValueError, match="no angle for URDF joint 'joint_7'"):
        joint_transforms(joints, JOINT_NAMES[:6], np.zeros(6))


@pytest.mark.parametrize(
    ("urdf", "message"),
    [
        ("<robot><joint", "not well-formed"),
        ('<robot><joint name="j" type="prismatic"/></robot>', "unsupported type 'prismatic'"),
        ('<robot><joint name="j" type="fixed"><parent link="a"/></joint></robot>', "lacks a parent or child"),
        (
            '<robot><joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
            '<axis xyz="0 0 0"/></joint></robot>',
            "zero axis",
        ),
        (
            '<robot><joint name="j" type="fixed"><parent link="a"/><child link="b"/>'
            '<origin xyz="0 0"/></joint></robot>',
            "expected 3 numbers",
        ),
    ],
)
def test_malformed_urdf_is_refused(urdf: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        parse_joints(urdf)


def test_joint_frames_are_each_transform_s_translation_and_quaternion() -> None:
    record = build_record(seed=5, poses=7)
    frames = joint_frames(record.urdf, record.joint_names, record.q_rad)
    transforms = joint_transforms(parse_joints(record.urdf), record.joint_names, record.q_rad)
    assert [joint.name for joint in frames.joints] == [joint.name for joint in parse_joints(record.urdf)]
    np.testing.assert_array_equal(frames.values[..., :3], transforms[..., :3, 3])
    np.testing.assert_array_equal(frames.values[..., 3:], quaternions_xyzw(transforms[..., :3, :3]))


def test_a_record_computes_its_joint_frames_once_until_told_to_forget_them() -> None:
    record = build_record(seed=5, poses=7)
    first = record.joint_frames
    assert record.joint_frames is first
    record.forget_joint_frames()
    again = record.joint_frames
    assert again is not first
    np.testing.assert_array_equal(again.values, first.values)
