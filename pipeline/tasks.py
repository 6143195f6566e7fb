"""Task models: what the planner reads.

A :class:`Task` is the validated, SI-unit form of a task file. Every pose is the TCP
pose in the robot's base frame (m, rotation matrix); every wrench is the force and
moment the tool applies to the environment (N, N·m), expressed in the frame named by
``wrench_frame`` ("tcp" or "base"), the moment taken about the TCP point.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from pipeline.robots.model import FloatArray, MassSet, SerialArm, Tool


class PoseKind(str, Enum):
    """How many TCP DOF a pose constrains."""

    DRILL = "drill"  # five: the rotation about the tool z axis is free
    MILL = "mill"  # six
    CONTACT = "contact"  # six


class WrenchFrame(str, Enum):
    """The frame a wrench's components are expressed in (moment about the TCP point)."""

    TCP = "tcp"
    BASE = "base"


class ObjectiveKind(str, Enum):
    """The index whose worst value along the path is optimised."""

    LAMBDA_SAT = "lambda_sat"  # maximise the worst force capacity
    STIFFNESS = "stiffness"  # maximise the worst translational stiffness along η
    CONDITION_NUMBER = "condition_number"  # minimise the worst condition number


class Parameterisation(str, Enum):
    """The 1-D redundancy parameter of the arm."""

    SWIVEL = "swivel"  # β, the elbow's swivel angle (seed 000 §2.2)
    E1 = "e1"  # the joint-3 angle, KUKA's redundancy value E1 (seed 002 §II-B)


class PlanMode(str, Enum):
    """How the redundancy may vary along the path."""

    VARYING = "varying"
    CONSTANT_BETA = "constant-beta"
    CONSTANT_E1 = "constant-e1"
    FIXED = "fixed"


@dataclass(frozen=True)
class TaskPose:
    """One TCP pose of the path, in the base frame."""

    name: str
    position_m: FloatArray  # (3,)
    rotation: FloatArray  # (3, 3), columns are the TCP axes in the base frame
    kind: PoseKind
    wrench: FloatArray  # (6,) [force N; moment N·m], applied by the tool
    wrench_frame: WrenchFrame
    stiffness_direction: FloatArray | None  # (3,) unit, base frame, or None
    segment_break: bool  # True: the robot may reconfigure freely before this pose
    line: int | None  # line of the pose in its task file

    @property
    def matrix(self) -> FloatArray:
        """The 4×4 TCP pose in the base frame."""
        out = np.eye(4)
        out[:3, :3] = self.rotation
        out[:3, 3] = self.position_m
        return out


@dataclass(frozen=True)
class RedundancyGrid:
    """The redundancy to explore at every pose (rad).

    The 1-D parameter (β or E1) is sampled over ``[-π, π)`` at ``step_rad``; for drill
    poses the free rotation about the tool z axis is sampled over
    ``[tool_rotation_min_rad, tool_rotation_max_rad]`` at ``tool_rotation_step_rad``.
    """

    parameterisation: Parameterisation
    step_rad: float
    tool_rotation_min_rad: float
    tool_rotation_max_rad: float
    tool_rotation_step_rad: float

    def parameter_values(self) -> FloatArray:
        """The sampled β or E1 values (rad), ascending, in ``[-π, π)``."""
        count = max(1, int(round(2 * np.pi / self.step_rad)))
        return -np.pi + 2 * np.pi * np.arange(count) / count

    def tool_rotation_values(self) -> FloatArray:
        """The sampled tool rotations (rad), ascending, both ends included."""
        span = self.tool_rotation_max_rad - self.tool_rotation_min_rad
        if span <= 0 or self.tool_rotation_step_rad <= 0:
            return np.array([self.tool_rotation_min_rad])
        count = int(np.floor(span / self.tool_rotation_step_rad + 1e-9)) + 1
        return self.tool_rotation_min_rad + self.tool_rotation_step_rad * np.arange(count)


@dataclass(frozen=True)
class Objective:
    """What to optimise and the constraints masking states (``None``: no bound)."""

    kind: ObjectiveKind
    stiffness_direction: FloatArray | None  # default η for poses that give none
    lambda_sat_min: float | None
    condition_number_max: float | None
    stiffness_min_n_per_m: float | None


@dataclass(frozen=True)
class PathLimits:
    """Largest steps between consecutive poses (rad) and whether branches may change."""

    max_parameter_step_rad: float
    max_tool_rotation_step_rad: float
    max_joint_step_rad: float
    allow_branch_change: bool


@dataclass(frozen=True)
class Task:
    """A validated task: robot, tool, redundancy grid, objective, limits and poses."""

    name: str
    source: str  # the task file's path, or "<memory>"
    robot: SerialArm
    masses: MassSet
    tool: Tool
    redundancy: RedundancyGrid
    objective: Objective
    limits: PathLimits
    mode: PlanMode
    fixed_value_rad: float  # β or E1 of the `fixed` mode and of the standard baseline
    poses: tuple[TaskPose, ...]
