"""Expanding a study into task variants, each an ordinary :class:`~pipeline.tasks.task.Task`.

A variant applies its parameters to the study's base task with
:func:`dataclasses.replace`:

- ``robot``: the robot model, with the base task's mass set of that robot.
- ``tool.*``: a new :class:`~pipeline.robots.model.Tool`; ``offset_m``, ``tilt_deg`` and
  ``length_m`` give the TCP by :func:`~pipeline.robots.model.tcp_from_offset_tilt`
  (parameters not varied keep the base task's design), ``mass_kg`` and ``com_m``
  replace the tool's.
- ``base.*``: a base placement. The base task's poses are read as poses in the cell
  frame; a robot base at ``(x, y, z)`` with yaw ψ about the cell z axis,
  ``T_base = [Rz(ψ), (x, y, z)]``, sees the pose ``T_base⁻¹ · T_pose``. Wrenches and
  stiffness directions written in the base frame rotate by ``Rz(ψ)ᵀ`` (they were
  written in the cell frame); TCP-frame wrenches do not change. Gravity stays along
  −z: a yaw keeps the base upright.

Every variant has a stable ``key``: the SHA-256 of its parameters, the base task file
and the study's grid override, which is what the resume journal matches on.
"""

from __future__ import annotations

import hashlib
import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np

from pipeline.geometry import axis_rotation
from pipeline.record.json_codec import canonical_bytes
from pipeline.robots import get_robot
from pipeline.robots.model import Tool, tcp_from_offset_tilt
from pipeline.sweep.study import (
    TCP_DESIGN_AXES,
    ParameterValue,
    Study,
    TcpDesign,
    parameter_json,
)
from pipeline.tasks.task import Task, TaskPose, WrenchFrame
from pipeline.types import FloatArray

KEY_LENGTH = 16  # hex digits of the variant key


@dataclass(frozen=True)
class Variant:
    """One point of the study: its 0-based index, key, parameters and task."""

    index: int
    key: str
    parameters: Mapping[str, ParameterValue]  # axis name -> value, in study units
    task: Task

    @property
    def label(self) -> str:
        """The parameters as short text, e.g. ``offset_m=0.05 tilt_deg=20``."""
        return parameters_label(self.parameters)


def parameters_label(parameters: Mapping[str, ParameterValue]) -> str:
    """``parameters`` as short text: the last part of each name, ``=``, the value."""
    return " ".join(f"{name.split('.')[-1]}={_text(value)}" for name, value in parameters.items())


def _text(value: ParameterValue) -> str:
    if isinstance(value, tuple):
        return "[" + ",".join(f"{v:g}" for v in value) + "]"
    return value if isinstance(value, str) else f"{value:g}"


def variant_key(study: Study, parameters: Mapping[str, ParameterValue]) -> str:
    """The stable key of the variant with ``parameters`` in ``study``."""
    document = {
        "parameters": {name: parameter_json(value) for name, value in parameters.items()},
        "task_file_sha256": study.task_file_sha256,
        "grid_override_deg": study.redundancy_override_deg,
    }
    return hashlib.sha256(canonical_bytes(document)).hexdigest()[:KEY_LENGTH]


def expand_study(study: Study) -> tuple[Variant, ...]:
    """Every variant of ``study``, in the order of the Cartesian product (last axis fastest)."""
    names = [axis.name for axis in study.axes]
    variants = []
    for index, values in enumerate(itertools.product(*(axis.values for axis in study.axes))):
        parameters = dict(zip(names, values, strict=True))
        variants.append(
            Variant(
                index=index,
                key=variant_key(study, parameters),
                parameters=parameters,
                task=variant_task(study, parameters),
            )
        )
    return tuple(variants)


def variant_task(study: Study, parameters: Mapping[str, ParameterValue]) -> Task:
    """The base task of ``study`` with ``parameters`` applied (see the module doc)."""
    task = study.task
    robot_name = parameters.get("robot")
    if isinstance(robot_name, str):
        robot = get_robot(robot_name)
        task = replace(task, robot=robot, masses=robot.mass_set(task.masses.name))
    if any(name.startswith("tool.") for name in parameters):
        task = replace(task, tool=designed_tool(task.tool, study.tcp_design, parameters))
    if any(name.startswith("base.") for name in parameters):
        position = np.array([_number(parameters.get(f"base.{c}_m", 0.0)) for c in "xyz"])
        task = placed_task(task, position, math.radians(_number(parameters.get("base.yaw_deg", 0.0))))
    return task


def _number(value: ParameterValue) -> float:
    if not isinstance(value, float | int):
        raise TypeError(f"expected a number, got {value!r}")
    return float(value)


def designed_tool(tool: Tool, design: TcpDesign | None, parameters: Mapping[str, ParameterValue]) -> Tool:
    """``tool`` with the ``tool.*`` parameters applied; ``design`` is the base TCP's
    (required when a design parameter is varied, unless all three are)."""
    tcp = tool.tcp
    if any(name in parameters for name in TCP_DESIGN_AXES):
        tcp = tcp_from_offset_tilt(
            _design_value(parameters, "tool.offset_m", 1.0, design.offset_m if design else None),
            _design_value(parameters, "tool.tilt_deg", math.pi / 180.0, design.tilt_rad if design else None),
            _design_value(parameters, "tool.length_m", 1.0, design.length_m if design else None),
        )
    com = parameters.get("tool.com_m", tool.com_m)
    if not isinstance(com, tuple):
        raise TypeError(f"expected a centre of mass [x, y, z], got {com!r}")
    return replace(
        tool,
        tcp=tcp,
        mass_kg=_number(parameters.get("tool.mass_kg", tool.mass_kg)),
        com_m=(float(com[0]), float(com[1]), float(com[2])),
    )


def _design_value(parameters: Mapping[str, ParameterValue], name: str, to_si: float, base: float | None) -> float:
    """The design parameter ``name`` in SI units: the variant's (times ``to_si``), else the base TCP's."""
    if name in parameters:
        return _number(parameters[name]) * to_si  # x · (π/180) is exactly math.radians(x)
    if base is None:  # excluded by the study's validation
        raise ValueError(f"{name} is not varied and the base TCP is not given by design parameters")
    return base


def _frozen(array: FloatArray) -> FloatArray:
    array.flags.writeable = False
    return array


def placed_task(task: Task, base_position_m: FloatArray, yaw_rad: float) -> Task:
    """``task`` (poses in the cell frame) seen from a robot base at ``base_position_m``
    (m, cell frame) turned ``yaw_rad`` about the cell z axis (see the module doc)."""
    rt = axis_rotation("z", yaw_rad).T  # cell -> base rotation
    origin = np.asarray(base_position_m, dtype=float)
    positions = np.stack([pose.position_m for pose in task.poses])
    rotations = np.stack([pose.rotation for pose in task.poses])
    wrenches = np.stack([pose.wrench for pose in task.poses])
    new_positions = (positions - origin) @ rt.T
    new_rotations = rt @ rotations
    in_base = np.array([pose.wrench_frame is WrenchFrame.BASE for pose in task.poses])
    turned = np.concatenate([wrenches[:, :3] @ rt.T, wrenches[:, 3:] @ rt.T], axis=1)
    new_wrenches = np.where(in_base[:, None], turned, wrenches)
    poses = tuple(
        _placed_pose(pose, new_positions[p], new_rotations[p], new_wrenches[p], rt) for p, pose in enumerate(task.poses)
    )
    objective = task.objective
    if objective.stiffness_direction is not None:
        objective = replace(objective, stiffness_direction=_frozen(rt @ objective.stiffness_direction))
    return replace(task, poses=poses, objective=objective)


def _placed_pose(
    pose: TaskPose, position: FloatArray, rotation: FloatArray, wrench: FloatArray, rt: FloatArray
) -> TaskPose:
    direction = pose.stiffness_direction
    return replace(
        pose,
        position_m=_frozen(np.array(position)),
        rotation=_frozen(np.array(rotation)),
        wrench=_frozen(np.array(wrench)),
        stiffness_direction=None if direction is None else _frozen(rt @ direction),
    )
