"""What the record stage is given: one planned run, as plain data.

The run stage builds a :class:`RunRecord`; the writers (summary, MCAP archive,
rerun recording) read nothing else, and :func:`pipeline.record.mcap_archive.read_archive`
rebuilds the same record from an archive. Arrays are float64 in SI units; poses and
wrenches are expressed in the robot's base frame (URDF link ``link_0``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from pipeline.record.json_codec import JsonValue, json_ready
from pipeline.record.summary import Summary
from pipeline.record.urdf_frames import JointFrames, joint_frames
from pipeline.types import FloatArray, IntArray


def _shape_error(name: str, expected: str, got: tuple[int, ...]) -> ValueError:
    return ValueError(f"RunRecord.{name} must have shape {expected}, got {got}")


@dataclass(frozen=True, eq=False)
class HeatMap:
    """An index over (pose × redundancy parameter × IK branch), with the chosen path.

    ``values[p, b, k]`` is the index ``index_name`` at pose ``p`` with parameter
    ``parameter_rad[b]`` (β or E1, rad) on branch ``k`` (the KUKA status bits),
    best over the tool rotation for 2-D problems, NaN where infeasible. The plan
    visits ``(path_parameter_index[p], path_branch[p])`` at pose ``p``.
    """

    index_name: str
    values: FloatArray  # (P, B, K)
    parameter_rad: FloatArray  # (B,)
    path_parameter_index: IntArray  # (P,) int
    path_branch: IntArray  # (P,) int

    def __post_init__(self) -> None:
        values = np.asarray(self.values, dtype=float)
        if values.ndim != 3:
            raise _shape_error("heatmap.values", "(P, B, K)", values.shape)
        poses, params, branches = values.shape
        parameter = np.asarray(self.parameter_rad, dtype=float)
        if parameter.shape != (params,):
            raise _shape_error("heatmap.parameter_rad", f"({params},)", parameter.shape)
        index = np.asarray(self.path_parameter_index, dtype=np.int64)
        branch = np.asarray(self.path_branch, dtype=np.int64)
        for name, array in (("path_parameter_index", index), ("path_branch", branch)):
            if array.shape != (poses,):
                raise _shape_error(f"heatmap.{name}", f"({poses},)", array.shape)
        if np.any((index < 0) | (index >= params)) or np.any((branch < 0) | (branch >= branches)):
            raise ValueError("RunRecord.heatmap path indices fall outside the heat map")
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "parameter_rad", parameter)
        object.__setattr__(self, "path_parameter_index", index)
        object.__setattr__(self, "path_branch", branch)


@dataclass(frozen=True, eq=False)
class RunRecord:
    """One planned run: the task, the robot, the plan's summary and its per-pose arrays.

    ``summary`` is exactly what ``summary.json`` holds (see
    :mod:`pipeline.record.summary`); ``task_document`` and ``settings`` are JSON-ready
    objects (SI units). Per-pose arrays, P poses in path order: ``joint_torques_nm``
    ``(P, 7)`` at the planned configurations (N·m), ``tcp_poses`` ``(P, 4, 4)`` in the
    base frame (m), ``wrench_base`` ``(P, 6)`` the force (N) and moment about the TCP
    (N·m) the tool applies, base frame. ``tau_max_nm`` ``(7,)`` are the torque limits;
    ``joint_names`` the URDF names of the actuated joints, in order. ``summary_is_json``
    says that ``summary`` is already what :func:`~pipeline.record.json_codec.json_ready`
    makes of it (plain JSON types, nulls with their reasons), as
    :func:`~pipeline.record.assemble.summary_of` builds it: it is then not converted again.
    """

    task_name: str
    task_file_sha256: str
    task_document: dict[str, Any]
    robot_name: str
    urdf: str
    settings: dict[str, Any]
    software_version: str
    summary: dict[str, Any]
    heatmap: HeatMap | None
    joint_torques_nm: FloatArray
    tau_max_nm: FloatArray
    tcp_poses: FloatArray
    wrench_base: FloatArray
    joint_names: tuple[str, ...]
    clearance_heatmap: HeatMap | None = None  # clearance (m) over the grid, with a cell when it is not the objective
    summary_is_json: bool = False

    def __post_init__(self) -> None:
        poses = self.summary.get("poses")
        if not isinstance(poses, list) or not poses:
            raise ValueError("RunRecord.summary['poses'] must be a non-empty list")
        count, joints = len(poses), len(self.joint_names)
        expected = {
            "joint_torques_nm": (count, joints),
            "tau_max_nm": (joints,),
            "tcp_poses": (count, 4, 4),
            "wrench_base": (count, 6),
        }
        for name, shape in expected.items():
            array = np.asarray(getattr(self, name), dtype=float)
            if array.shape != shape:
                raise _shape_error(name, str(shape), array.shape)
            object.__setattr__(self, name, array)
        if self.heatmap is not None and self.heatmap.values.shape[0] != count:
            raise _shape_error("heatmap.values", f"({count}, B, K)", self.heatmap.values.shape)
        object.__setattr__(self, "joint_names", tuple(self.joint_names))

    @cached_property
    def json_summary(self) -> dict[str, JsonValue]:
        """:attr:`summary` as plain JSON, non-finite floats null with their reasons (converted once;
        see :attr:`typed_summary` for the check against the models); ``summary`` itself when
        ``summary_is_json``."""
        ready: dict[str, JsonValue] = self.summary if self.summary_is_json else json_ready(self.summary)
        return ready

    @cached_property
    def typed_summary(self) -> Summary:
        """:attr:`json_summary` as its typed models (checked once)."""
        return Summary.model_validate(self.json_summary)

    @cached_property
    def joint_frames(self) -> JointFrames:
        """The URDF joints' frames along the plan (computed once: the archive's ``/tf`` and the
        recording's joint transforms both show them)."""
        return joint_frames(self.urdf, self.joint_names, self.q_rad)

    def forget_joint_frames(self) -> None:
        """Let go of the cached :attr:`joint_frames` (56 floats a pose; computed again if asked for):
        the recording does once it has logged them, before the memory peak of its encoding."""
        self.__dict__.pop("joint_frames", None)

    @property
    def pose_count(self) -> int:
        """Number of poses P of the path."""
        return len(self.summary["poses"])

    @property
    def q_rad(self) -> FloatArray:
        """Planned joint angles ``(P, n)`` (rad), from the summary's pose rows."""
        return np.array([row["q_rad"] for row in self.summary["poses"]], dtype=float)
