"""The messages of a run's MCAP archive, built as the channel models of :mod:`pipeline.record.channels`.

:func:`channel_messages` builds every channel's messages from a
:class:`~pipeline.record.run_record.RunRecord` (the summary's rows and baselines as its
typed :class:`~pipeline.record.summary.Summary`); :func:`archive_messages` gives them as
the JSON objects :mod:`pipeline.record.mcap_archive` writes. Per-pose messages are
stamped with the pose index (:data:`~pipeline.record.channels.POSE_PERIOD_NS`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pipeline.geometry import quaternions_xyzw
from pipeline.record import json_codec
from pipeline.record.channels import (
    BASE_FRAME,
    POSE_PERIOD_NS,
    FoxgloveJointState,
    FoxgloveJointStates,
    FrameTransform,
    FrameTransforms,
    HeatMapRow,
    JointState,
    PlanConfig,
    Pose,
    PosesInFrame,
    Quaternion,
    RobotMessage,
    TaskMessage,
    TcpWrench,
    Time,
    Vector3,
)
from pipeline.record.json_codec import Nulled
from pipeline.record.run_record import HeatMap, RunRecord
from pipeline.record.summary import Document
from pipeline.record.urdf_frames import joint_transforms, parse_joints


def _time(index: int) -> Time:
    sec, nsec = divmod(index * POSE_PERIOD_NS, 1_000_000_000)
    return Time(sec=sec, nsec=nsec)


def _heatmap_rows(heatmap: HeatMap) -> list[HeatMapRow]:
    rows = []
    parameter = heatmap.parameter_rad.tolist()
    for p in range(heatmap.values.shape[0]):
        column = heatmap.values[p]
        cells = column.astype(object)
        cells[~np.isfinite(column)] = None  # NaN: infeasible; ±inf: with a reason
        nulls = Nulled()
        for b, k in np.argwhere(np.isinf(column)):
            nulls.number(f"values/{b}/{k}", float(column[b, k]))
        rows.append(
            HeatMapRow(
                pose_index=p,
                index_name=heatmap.index_name,
                parameter_rad=parameter,
                values=cells.tolist(),
                path_parameter_index=int(heatmap.path_parameter_index[p]),
                path_branch=int(heatmap.path_branch[p]),
                null_reasons=nulls.reasons,
            )
        )
    return rows


def _vector(values: list[float]) -> Vector3:
    x, y, z = values
    return Vector3(x=x, y=y, z=z)


def _quaternion(values: list[float]) -> Quaternion:
    x, y, z, w = values
    return Quaternion(x=x, y=y, z=z, w=w)


def _tf_messages(record: RunRecord) -> list[FrameTransforms]:
    joints = parse_joints(record.urdf)
    transforms = joint_transforms(joints, record.joint_names, record.q_rad)  # (P, J, 4, 4)
    translations = transforms[..., :3, 3].tolist()
    quats = quaternions_xyzw(transforms[..., :3, :3]).tolist()
    messages = []
    for p in range(record.pose_count):
        stamp = _time(p)
        messages.append(
            FrameTransforms(
                transforms=[
                    FrameTransform(
                        timestamp=stamp,
                        parent_frame_id=joint.parent,
                        child_frame_id=joint.child,
                        translation=_vector(translations[p][j]),
                        rotation=_quaternion(quats[p][j]),
                    )
                    for j, joint in enumerate(joints)
                ]
            )
        )
    return messages


def channel_messages(record: RunRecord) -> dict[str, list[Document]]:
    """The message models of every channel, by topic, in log-time order.

    Raises ``ValueError`` when the record does not fit the channel models (a bug in
    whatever built it, not a user error).
    """
    summary = record.typed_summary
    quats = quaternions_xyzw(record.tcp_poses[:, :3, :3]).tolist()
    positions = record.tcp_poses[:, :3, 3].tolist()
    q = record.q_rad.tolist()
    torques = record.joint_torques_nm.tolist()
    names = list(record.joint_names)
    poses = range(record.pose_count)
    messages: dict[str, list[Document]] = {
        "/task": [
            TaskMessage(
                name=record.task_name,
                file_sha256=record.task_file_sha256,
                document=json_codec.json_ready(record.task_document),
            )
        ],
        "/robot/urdf": [
            RobotMessage(
                name=record.robot_name, urdf=record.urdf, joint_names=names, tau_max_nm=record.tau_max_nm.tolist()
            )
        ],
        "/plan/config": [
            PlanConfig(objective=summary.objective, limits=summary.limits, tool=summary.tool, warnings=summary.warnings)
        ],
        "/plan/baselines": [summary.baselines],
        "/plan/poses": list(summary.poses),
        "/plan/tcp": [
            TcpWrench(
                pose_index=p,
                frame_id=BASE_FRAME,
                matrix=record.tcp_poses[p].tolist(),
                force_n=record.wrench_base[p, :3].tolist(),
                moment_nm=record.wrench_base[p, 3:].tolist(),
            )
            for p in poses
        ],
        "/plan/tcp_path": [
            PosesInFrame(
                timestamp=_time(0),
                frame_id=BASE_FRAME,
                poses=[Pose(position=_vector(positions[p]), orientation=_quaternion(quats[p])) for p in poses],
            )
        ],
        "/robot/joint_states": [
            JointState(timestamp=_time(p), name=names, position=q[p], effort=torques[p]) for p in poses
        ],
        "/tf": list(_tf_messages(record)),
        "/joint_states": [
            FoxgloveJointStates(
                timestamp=_time(p),
                joints=[
                    FoxgloveJointState(name=name, position=q[p][j], effort=torques[p][j])
                    for j, name in enumerate(names)
                ],
            )
            for p in poses
        ],
    }
    if record.heatmap is not None:
        messages["/plan/heatmap"] = list(_heatmap_rows(record.heatmap))
    if record.clearance_heatmap is not None:
        messages["/plan/clearance_heatmap"] = list(_heatmap_rows(record.clearance_heatmap))
    return messages


def archive_messages(record: RunRecord) -> dict[str, list[dict[str, Any]]]:
    """The JSON messages of every channel (:func:`channel_messages` as written), by topic."""
    return {topic: [message.json_object() for message in batch] for topic, batch in channel_messages(record).items()}
