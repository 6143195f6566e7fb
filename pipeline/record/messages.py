"""The messages of a run's MCAP archive, encoded as the channel models of :mod:`pipeline.record.channels` define them.

:func:`encoded_messages` gives every message of a
:class:`~pipeline.record.run_record.RunRecord` as canonical JSON bytes
(:func:`~pipeline.record.json_codec.canonical_bytes`) in the archive's write order: the
single messages at time 0, then pose by pose every per-pose channel. The four single
messages of the run (task, robot, config, baselines) are built as their models; the
per-pose messages and the Foxglove path are built as plain JSON objects straight from
the record's arrays, one pose at a time, so a long path is neither held as models nor
as bytes at once. They are the objects the models dump (same keys, values and nulls),
so :func:`~pipeline.record.mcap_archive.read_archive` validates them against the models.
Per-pose messages are stamped with the pose index (:data:`~pipeline.record.channels.POSE_PERIOD_NS`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from pipeline.geometry import quaternions_xyzw
from pipeline.record import json_codec
from pipeline.record.channels import BASE_FRAME, CHANNELS, POSE_PERIOD_NS, PlanConfig, RobotMessage, TaskMessage
from pipeline.record.json_codec import NULL_REASONS, canonical_bytes
from pipeline.record.run_record import HeatMap, RunRecord
from pipeline.record.urdf_frames import joint_transforms, parse_joints
from pipeline.types import FloatArray

PoseMessage = Callable[[int], bytes]  # pose index -> the message's bytes


def _time(index: int) -> dict[str, int]:
    sec, nsec = divmod(index * POSE_PERIOD_NS, 1_000_000_000)
    return {"nsec": nsec, "sec": sec}


def _finite(name: str, array: FloatArray) -> list[Any]:
    """``array`` as nested lists; ``ValueError`` when it holds a non-finite value (the channel
    models allow none there: a bug in whatever built the record, not a user error)."""
    if not np.isfinite(array).all():
        raise ValueError(f"RunRecord.{name} holds non-finite values, which its archive channel cannot carry")
    out: list[Any] = array.tolist()
    return out


def _separators(shape: tuple[int, ...]) -> np.ndarray:
    """What follows each cell of a ``(B, K)`` column in its JSON text: ``,`` inside a row,
    ``],[`` between rows, ``]]`` after the last (``B K > 0``)."""
    rows, branches = shape
    out = np.full(rows * branches, ",", dtype=object)
    out[branches - 1 :: branches] = "],["
    out[-1] = "]]"
    return out


def _cells_json(column: FloatArray, finite: np.ndarray, separators: np.ndarray) -> str:
    """The JSON text of a heat-map column's ``values`` (``[[...], ...]``, non-finite cells
    ``null``), as :func:`~pipeline.record.json_codec.canonical_bytes` writes it; each distinct
    value (by its bits, so ``-0.0`` stays apart from ``0.0``) is formatted once."""
    if column.size == 0:
        return canonical_bytes(column.tolist()).decode("utf-8")
    bits, inverse = np.unique(column[finite].view(np.int64), return_inverse=True)
    texts = np.array([*map(float.__repr__, bits.view(np.float64).tolist()), "null"], dtype=object)
    index = np.full(column.shape, bits.size, dtype=np.int64)
    index[finite] = inverse
    pieces = np.empty(2 * column.size, dtype=object)
    pieces[0::2] = texts[index.ravel()]
    pieces[1::2] = separators
    return "[[" + "".join(pieces.tolist())


def _heatmap_rows(heatmap: HeatMap) -> PoseMessage:
    """Pose ``p``'s heat-map column (``HeatMapRow``): NaN cells null (infeasible), ±inf null
    with their reason at ``values/b/k``. The keys are written in sorted order, as
    :func:`~pipeline.record.json_codec.canonical_bytes` writes them."""
    finite = np.isfinite(heatmap.values)
    name = canonical_bytes(heatmap.index_name).decode("utf-8")
    parameter = canonical_bytes(_finite("heatmap.parameter_rad", heatmap.parameter_rad)).decode("utf-8")
    branch, row = heatmap.path_branch.tolist(), heatmap.path_parameter_index.tolist()
    separators = _separators(heatmap.values.shape[1:]) if heatmap.values[0].size else np.empty(0, dtype=object)

    def message(p: int) -> bytes:
        column = heatmap.values[p]
        infinite = np.argwhere(np.isinf(column))
        reasons = {f"values/{b}/{k}": "inf" if column[b, k] > 0 else "-inf" for b, k in infinite.tolist()}
        nulls = f'"{NULL_REASONS}":{canonical_bytes(reasons).decode("utf-8")},' if reasons else ""
        text = (
            f'{{"index_name":{name},{nulls}"parameter_rad":{parameter},"path_branch":{branch[p]},'
            f'"path_parameter_index":{row[p]},"pose_index":{p},"values":{_cells_json(column, finite[p], separators)}}}'
        )
        return text.encode("utf-8")

    return message


def _vectors(values: list[list[float]], axes: str) -> list[dict[str, float]]:
    return [dict(zip(axes, value, strict=True)) for value in values]


def _transforms(record: RunRecord) -> PoseMessage:
    """Pose ``p``'s ``foxglove.FrameTransforms``: every URDF joint's parent-from-child transform."""
    joints = parse_joints(record.urdf)
    transforms = joint_transforms(joints, record.joint_names, record.q_rad)  # (P, J, 4, 4)
    translations = _finite("tcp_poses (joint transforms)", transforms[..., :3, 3])
    quats = quaternions_xyzw(transforms[..., :3, :3]).tolist()
    frames = [(joint.parent, joint.child) for joint in joints]

    def message(p: int) -> bytes:
        stamp = _time(p)
        moves = zip(frames, _vectors(translations[p], "xyz"), _vectors(quats[p], "xyzw"), strict=True)
        return canonical_bytes(
            {
                "transforms": [
                    {
                        "timestamp": stamp,
                        "parent_frame_id": parent,
                        "child_frame_id": child,
                        "translation": translation,
                        "rotation": rotation,
                    }
                    for (parent, child), translation, rotation in moves
                ]
            }
        )

    return message


def _pose_messages(record: RunRecord) -> dict[str, PoseMessage]:
    """The message of every per-pose channel for pose ``p``, by topic."""
    rows = record.json_summary["poses"]
    q = _finite("summary poses q_rad", record.q_rad)
    torques = _finite("joint_torques_nm", record.joint_torques_nm)
    matrices = _finite("tcp_poses", record.tcp_poses)
    wrenches = _finite("wrench_base", record.wrench_base)
    names = list(record.joint_names)

    def tcp(p: int) -> bytes:
        force, moment = wrenches[p][:3], wrenches[p][3:]
        return canonical_bytes(
            {"pose_index": p, "frame_id": BASE_FRAME, "matrix": matrices[p], "force_n": force, "moment_nm": moment}
        )

    def joint_state(p: int) -> bytes:
        return canonical_bytes({"timestamp": _time(p), "name": names, "position": q[p], "effort": torques[p]})

    def foxglove_joint_states(p: int) -> bytes:
        joints = [
            {"name": name, "position": angle, "effort": torque}
            for name, angle, torque in zip(names, q[p], torques[p], strict=True)
        ]
        return canonical_bytes({"timestamp": _time(p), "joints": joints})

    messages = {
        "/plan/poses": lambda p: canonical_bytes(rows[p]),
        "/plan/tcp": tcp,
        "/robot/joint_states": joint_state,
        "/tf": _transforms(record),
        "/joint_states": foxglove_joint_states,
    }
    if record.heatmap is not None:
        messages["/plan/heatmap"] = _heatmap_rows(record.heatmap)
    if record.clearance_heatmap is not None:
        messages["/plan/clearance_heatmap"] = _heatmap_rows(record.clearance_heatmap)
    return messages


def _tcp_path(record: RunRecord) -> dict[str, Any]:
    """The ``foxglove.PosesInFrame`` of the whole path, base frame."""
    positions = _finite("tcp_poses", record.tcp_poses[:, :3, 3])
    quats = quaternions_xyzw(record.tcp_poses[:, :3, :3]).tolist()
    poses = [
        {"position": position, "orientation": orientation}
        for position, orientation in zip(_vectors(positions, "xyz"), _vectors(quats, "xyzw"), strict=True)
    ]
    return {"timestamp": _time(0), "frame_id": BASE_FRAME, "poses": poses}


def _single_messages(record: RunRecord) -> dict[str, dict[str, Any]]:
    """The JSON objects of the channels with one message at time 0, by topic."""
    summary = record.typed_summary  # checks the pose rows the per-pose messages are built from, too
    task = TaskMessage(
        name=record.task_name, file_sha256=record.task_file_sha256, document=json_codec.json_ready(record.task_document)
    )
    robot = RobotMessage(
        name=record.robot_name,
        urdf=record.urdf,
        joint_names=list(record.joint_names),
        tau_max_nm=record.tau_max_nm.tolist(),
    )
    config = PlanConfig(
        objective=summary.objective, limits=summary.limits, tool=summary.tool, warnings=summary.warnings
    )
    return {
        "/task": task.json_object(),
        "/robot/urdf": robot.json_object(),
        "/plan/config": config.json_object(),
        "/plan/baselines": summary.baselines.json_object(),
        "/plan/tcp_path": _tcp_path(record),
    }


def archive_topics(record: RunRecord) -> list[str]:
    """The topics of ``record``'s archive, in the order of :data:`~pipeline.record.channels.CHANNELS`."""
    optional = {"/plan/heatmap": record.heatmap, "/plan/clearance_heatmap": record.clearance_heatmap}
    return [spec.topic for spec in CHANNELS if spec.required or optional.get(spec.topic) is not None]


def encoded_messages(record: RunRecord) -> Iterator[tuple[str, int, bytes]]:
    """``(topic, sequence, canonical JSON bytes)`` of every archive message, in write order.

    Raises ``ValueError`` when the record does not fit the channel models (a bug in
    whatever built it, not a user error), before any message is given.
    """
    singles = _single_messages(record)
    per_pose = _pose_messages(record)
    topics = archive_topics(record)
    for topic in topics:
        if topic in singles:
            yield topic, 0, canonical_bytes(singles[topic])
    ordered = [(topic, per_pose[topic]) for topic in topics if topic in per_pose]
    for p in range(record.pose_count):
        for topic, message in ordered:
            yield topic, p, message(p)
