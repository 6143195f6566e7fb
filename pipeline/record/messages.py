"""The messages of a run's MCAP archive, encoded as the channel models of :mod:`pipeline.record.channels` define them.

:func:`encoded_messages` gives every message of a
:class:`~pipeline.record.run_record.RunRecord` as canonical JSON bytes
(:func:`~pipeline.record.json_codec.canonical_bytes`) in the archive's write order: the
single messages at time 0, then pose by pose every per-pose channel. The four single
messages of the run (task, robot, config, baselines) are built as their models; the
per-pose messages and the Foxglove path are built as plain JSON objects straight from
the record's arrays, one pose at a time, so a long path is neither held as models nor
as bytes at once. Heat maps are ``foxglove.Grid`` messages of float64 cells
(:mod:`pipeline.record.heatmap_grid`). They are the objects the models dump (same keys, values and nulls),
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
from pipeline.record.heatmap_grid import axes_object, grid_messages
from pipeline.record.json_codec import canonical_bytes
from pipeline.record.json_rows import RowTable, row_texts
from pipeline.record.json_template import JsonTemplate, constant_columns, float_texts, slot
from pipeline.record.run_record import RunRecord
from pipeline.types import FloatArray

PoseMessage = Callable[[int], bytes]  # pose index -> the message's bytes


def _time(index: int) -> dict[str, int]:
    sec, nsec = divmod(index * POSE_PERIOD_NS, 1_000_000_000)
    return {"nsec": nsec, "sec": sec}


def _check_finite(name: str, array: FloatArray) -> None:
    """``ValueError`` when ``array`` holds a non-finite value (the channel models allow none
    there: a bug in whatever built the record, not a user error)."""
    if not np.isfinite(array).all():
        raise ValueError(f"RunRecord.{name} holds non-finite values, which its archive channel cannot carry")


def _finite(name: str, array: FloatArray) -> list[Any]:
    """``array`` as nested lists, checked by :func:`_check_finite`."""
    _check_finite(name, array)
    out: list[Any] = array.tolist()
    return out


def _vectors(values: list[list[float]], axes: str) -> list[dict[str, float]]:
    return [dict(zip(axes, value, strict=True)) for value in values]


_BLOCK_POSES = 256  # poses whose number texts are written at once
_SEC, _NSEC, _POSE = (slot(i) for i in range(3))  # the slots every per-pose template has
_FIRST_NUMBER = 3


class _Numbers:
    """The numbers of one per-pose channel, ``(P, n)``: the columns that hold the same value at
    every pose are written into the template once, the others fill its slots pose by pose."""

    def __init__(self, name: str, values: FloatArray) -> None:
        _check_finite(name, values)
        self._values = np.ascontiguousarray(values, dtype=float).reshape(len(values), -1)
        self._constant = constant_columns(self._values)
        self._slots = np.cumsum(~self._constant) - 1 + _FIRST_NUMBER
        self._variable = np.ascontiguousarray(self._values[:, ~self._constant])
        self._texts: tuple[int, list[str]] = (-1, [])  # the last pose's number texts (channels share them)
        self._block: tuple[int, list[str]] = (-1, [])  # first pose of the block written, its number texts

    def at(self, column: int) -> float | str:
        """Column ``column`` in the skeleton: its value when constant, else its slot."""
        if self._constant[column]:
            return float(self._values[0, column])
        return slot(int(self._slots[column]))

    def columns(self, start: int, stop: int) -> list[float | str]:
        return [self.at(column) for column in range(start, stop)]

    def texts(self, p: int) -> list[str]:
        """Pose ``p``'s slot texts: its stamp (sec, nsec), index and varying numbers. Written once per pose
        for every channel of these numbers (they are asked for pose by pose)."""
        if self._texts[0] != p:
            start = p - p % _BLOCK_POSES
            if self._block[0] != start:  # the numbers of a block of poses are written at once
                self._block = (start, float_texts(self._variable[start : start + _BLOCK_POSES]))
            width = self._variable.shape[1]
            first = (p - start) * width
            sec, nsec = divmod(p * POSE_PERIOD_NS, 1_000_000_000)
            self._texts = (p, [str(sec), str(nsec), str(p), *self._block[1][first : first + width]])
        return self._texts[1]

    def messages(self, skeleton: Any) -> PoseMessage:
        """Pose ``p``'s bytes of ``skeleton`` (stamp slots ``_SEC``/``_NSEC``, ``_POSE`` the index)."""
        template = JsonTemplate(skeleton)
        return lambda p: template.fill(self.texts(p))


_STAMP = {"nsec": _NSEC, "sec": _SEC}


def _transforms(record: RunRecord) -> PoseMessage:
    """Pose ``p``'s ``foxglove.FrameTransforms``: every URDF joint's parent-from-child transform
    (a revolute joint's translation and a fixed joint's whole transform are the same at every pose)."""
    frames = record.joint_frames
    numbers = _Numbers("tcp_poses (joint transforms)", frames.values)  # (P, J x [x y z, qx qy qz qw])
    entries = []
    for j, joint in enumerate(frames.joints):
        x, y, z, qx, qy, qz, qw = numbers.columns(7 * j, 7 * j + 7)
        entries.append(
            {
                "timestamp": _STAMP,
                "parent_frame_id": joint.parent,
                "child_frame_id": joint.child,
                "translation": {"x": x, "y": y, "z": z},
                "rotation": {"x": qx, "y": qy, "z": qz, "w": qw},
            }
        )
    return numbers.messages({"transforms": entries})


def _row_messages(rows: list[dict[str, Any]], table: RowTable | None) -> PoseMessage:
    """Pose ``p``'s ``/plan/poses`` row as canonical JSON bytes: the compact texts of ``table`` (the
    rows' :class:`~pipeline.record.json_rows.RowTable`, shared with ``summary.json``), or without one
    written a block of poses at a time (:func:`~pipeline.record.json_rows.row_texts`; poses are asked
    for in path order)."""
    if table is not None:
        texts = table.texts()
        if len(texts) != len(rows):
            raise ValueError(f"the pose-row table holds {len(texts)} rows, the summary {len(rows)}")
        return lambda p: texts[p].encode("utf-8")
    block: list[Any] = [-1, []]  # first pose of the block written, its rows' texts

    def message(p: int) -> bytes:
        start = p - p % _BLOCK_POSES
        if block[0] != start:
            block[:] = [start, row_texts(rows[start : start + _BLOCK_POSES])]
        text: str = block[1][p - start]
        return text.encode("utf-8")

    return message


def _pose_messages(record: RunRecord, pose_rows: RowTable | None) -> dict[str, PoseMessage]:
    """The message of every per-pose channel for pose ``p``, by topic."""
    rows = record.json_summary["poses"]
    names = list(record.joint_names)
    n, q = len(names), record.q_rad
    for name, array in (
        ("summary poses q_rad", q),
        ("tcp_poses", record.tcp_poses),
        ("wrench_base", record.wrench_base),
    ):
        _check_finite(name, array)
    joints = _Numbers("joint_torques_nm", np.hstack([q, record.joint_torques_nm]))
    position, effort = joints.columns(0, n), joints.columns(n, 2 * n)
    tcp = _Numbers("tcp_poses", np.hstack([record.tcp_poses.reshape(-1, 16), record.wrench_base]))
    matrix = tcp.columns(0, 16)
    messages = {
        "/plan/poses": _row_messages(rows, pose_rows),
        "/plan/tcp": tcp.messages(
            {
                "pose_index": _POSE,
                "frame_id": BASE_FRAME,
                "matrix": [matrix[4 * i : 4 * i + 4] for i in range(4)],
                "force_n": tcp.columns(16, 19),
                "moment_nm": tcp.columns(19, 22),
            }
        ),
        "/robot/joint_states": joints.messages(
            {"timestamp": _STAMP, "name": names, "position": position, "effort": effort}
        ),
        "/tf": _transforms(record),
        "/joint_states": joints.messages(
            {
                "timestamp": _STAMP,
                "joints": [
                    {"name": name, "position": angle, "effort": torque}
                    for name, angle, torque in zip(names, position, effort, strict=True)
                ],
            }
        ),
    }
    if record.heatmap is not None:
        messages["/plan/heatmap"] = grid_messages(record.heatmap)
    if record.clearance_heatmap is not None:
        messages["/plan/clearance_heatmap"] = grid_messages(record.clearance_heatmap)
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
    # The task's object is written as built (checked by its model, which keeps the document as it is):
    # dumping the model would copy the whole document and convert it once more.
    task = {
        "name": record.task_name,
        "file_sha256": record.task_file_sha256,
        "document": json_codec.json_ready(record.task_document),
    }
    TaskMessage.model_validate(task)
    robot = RobotMessage(
        name=record.robot_name,
        urdf=record.urdf,
        joint_names=list(record.joint_names),
        tau_max_nm=record.tau_max_nm.tolist(),
    )
    config = PlanConfig(
        objective=summary.objective, limits=summary.limits, tool=summary.tool, warnings=summary.warnings
    )
    singles = {
        "/task": task,
        "/robot/urdf": robot.json_object(),
        "/plan/config": config.json_object(),
        "/plan/baselines": summary.baselines.json_object(),
        "/plan/tcp_path": _tcp_path(record),
    }
    if record.heatmap is not None:
        singles["/plan/heatmap_axes"] = axes_object(record.heatmap)
    if record.clearance_heatmap is not None:
        singles["/plan/clearance_heatmap_axes"] = axes_object(record.clearance_heatmap)
    return singles


def archive_topics(record: RunRecord) -> list[str]:
    """The topics of ``record``'s archive, in the order of :data:`~pipeline.record.channels.CHANNELS`."""
    optional = {
        "/plan/heatmap": record.heatmap,
        "/plan/heatmap_axes": record.heatmap,
        "/plan/clearance_heatmap": record.clearance_heatmap,
        "/plan/clearance_heatmap_axes": record.clearance_heatmap,
    }
    return [spec.topic for spec in CHANNELS if spec.required or optional.get(spec.topic) is not None]


def encoded_messages(record: RunRecord, pose_rows: RowTable | None = None) -> Iterator[tuple[str, int, bytes]]:
    """``(topic, sequence, canonical JSON bytes)`` of every archive message, in write order
    (``pose_rows``: the :class:`~pipeline.record.json_rows.RowTable` of the summary's pose rows,
    when ``summary.json`` was written from it).

    Raises ``ValueError`` when the record does not fit the channel models (a bug in
    whatever built it, not a user error), before any message is given.
    """
    singles = _single_messages(record)
    per_pose = _pose_messages(record, pose_rows)
    topics = archive_topics(record)
    for topic in topics:
        if topic in singles:
            yield topic, 0, canonical_bytes(singles[topic])
    ordered = [(topic, per_pose[topic]) for topic in topics if topic in per_pose]
    for p in range(record.pose_count):
        for topic, message in ordered:
            yield topic, p, message(p)
