"""What every export needs of a run, taken from its archive alone.

:class:`ExportPlan` is built from a :class:`~pipeline.record.run_record.RunRecord`, the
record :func:`~pipeline.record.mcap_archive.read_archive` rebuilds from ``plan.mcap``,
so any archived run can be exported later without re-planning. Units are SI: m, rad.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.exceptions import InputError, UnknownNameError
from pipeline.record.mcap_archive import read_archive
from pipeline.record.run_record import RunRecord
from pipeline.robots import ROBOTS, SerialArm
from pipeline.types import FloatArray

ARCHIVE_NAME = "plan.mcap"


@dataclass(frozen=True, eq=False)
class ExportPlan:
    """The planned path of one run: poses in path order, with the robot and tool.

    ``q_rad`` (P, 7) are controller joint angles; ``tcp_base`` (P, 4, 4) the TCP poses
    in the robot's base frame (m); ``tcp_in_flange`` (4, 4) the tool's TCP in KUKA's
    flange frame (m); ``joint_torques_nm`` (P, 7) the planned torques (gravity and task
    wrench); ``rows`` the ``summary.json`` pose rows as archived.
    """

    task_name: str
    robot: SerialArm
    joint_names: tuple[str, ...]
    tool_name: str
    tcp_in_flange: FloatArray
    pose_names: tuple[str, ...]
    q_rad: FloatArray
    tcp_base: FloatArray
    e1_rad: FloatArray
    status: np.ndarray
    turn: np.ndarray
    joint_torques_nm: FloatArray
    rows: tuple[dict[str, Any], ...]
    objective: str


def plan_of_record(record: RunRecord) -> ExportPlan:
    """The :class:`ExportPlan` of ``record``; :class:`InputError` if its robot is unknown."""
    if record.robot_name not in ROBOTS:
        raise UnknownNameError("robot", record.robot_name, sorted(ROBOTS), field="/robot/urdf")
    rows = tuple(record.summary["poses"])
    tool = record.summary["tool"]
    return ExportPlan(
        task_name=record.task_name,
        robot=ROBOTS[record.robot_name],
        joint_names=tuple(record.joint_names),
        tool_name=str(tool["name"]),
        tcp_in_flange=np.array(tool["tcp"], dtype=float),
        pose_names=tuple(str(row["name"]) for row in rows),
        q_rad=np.array([row["q_rad"] for row in rows], dtype=float),
        tcp_base=np.asarray(record.tcp_poses, dtype=float),
        e1_rad=np.array([row["e1_rad"] for row in rows], dtype=float),
        status=np.array([row["status"] for row in rows], dtype=np.int64),
        turn=np.array([row["turn"] for row in rows], dtype=np.int64),
        joint_torques_nm=np.asarray(record.joint_torques_nm, dtype=float),
        rows=rows,
        objective=str(record.summary["objective"]["kind"]),
    )


def archive_of(run_dir: Path) -> Path:
    """``run_dir/plan.mcap``; :class:`InputError` when ``run_dir`` is not a run folder."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise InputError("not a run folder (no such folder)", file=str(run_dir))
    archive = run_dir / ARCHIVE_NAME
    if not archive.is_file():
        raise InputError(f"no {ARCHIVE_NAME} in the run folder; export reads the run's archive", file=str(run_dir))
    return archive


def load_plan(run_dir: Path) -> ExportPlan:
    """The :class:`ExportPlan` of the run folder ``run_dir``, read from its ``plan.mcap`` only."""
    return plan_of_record(read_archive(archive_of(run_dir)))
