"""The task as the planner reads it: the validated, SI-unit form of a task file.

Every pose is the TCP pose in the robot's base frame (m, rotation matrix); every wrench
is the force and moment the tool applies to the environment (N, N·m), expressed in the
frame named by ``wrench_frame`` ("tcp" or "base"), the moment taken about the TCP point.
For drill poses the sampler turns the TCP about its own z axis: the pose at tool
rotation ``a`` is ``matrix @ Rz(a)``. :mod:`pipeline.tasks.task` builds these from a file.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from pipeline.robots.model import MassSet, SerialArm, Tool
from pipeline.robots.planar3 import PlanarArm
from pipeline.run_warnings import RunWarning
from pipeline.tasks.environment import Environment
from pipeline.types import FloatArray

Robot = SerialArm | PlanarArm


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
    CLEARANCE = "clearance"  # maximise the worst clearance to the cell and to the robot itself


class Parameterisation(str, Enum):
    """The 1-D redundancy parameter of the arm."""

    SWIVEL = "swivel"  # β, the elbow's swivel angle (seed 000 §2.2)
    E1 = "e1"  # the joint-3 angle, KUKA's redundancy value E1 (seed 002 §II-B)
    NONE = "none"  # no such parameter: a planar arm, whose redundancy is the tool rotation θ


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
    line: int | None  # line of the pose (or of its generate: entry) in its task file
    orientation_field: str = "orientation"  # the key its orientation was given by (euler_deg, approach, ...)

    @property
    def matrix(self) -> FloatArray:
        """The 4×4 TCP pose in the base frame."""
        out = np.eye(4)
        out[:3, :3] = self.rotation
        out[:3, 3] = self.position_m
        return out


@dataclass(frozen=True)
class RedundancySampling:
    """How the redundancy is sampled at every pose (rad): the settings the grid is built from.

    The 1-D parameter (β or E1) is sampled over ``[-π, π)`` at ``step_rad``; for drill
    poses the free rotation about the tool z axis is sampled over
    ``[tool_rotation_min_rad, tool_rotation_max_rad]`` at ``tool_rotation_step_rad``.
    With :attr:`Parameterisation.NONE` (planar arms) ``step_rad`` is 2π: one
    parameter value, unused.
    """

    parameterisation: Parameterisation
    step_rad: float
    tool_rotation_min_rad: float
    tool_rotation_max_rad: float
    tool_rotation_step_rad: float
    swivel_reference: str = "seed"  # "seed" or "stereographic": pipeline.kinematics.swivel_reference
    line: int | None = field(default=None, compare=False)  # line of redundancy.step_deg in the task file

    def parameter_values(self) -> FloatArray:
        """The sampled β or E1 values (rad), ascending, in ``[-π, π)``."""
        count = max(1, round(2 * np.pi / self.step_rad))
        return -np.pi + 2 * np.pi * np.arange(count) / count

    def tool_rotation_values(self) -> FloatArray:
        """The sampled tool rotations (rad), ascending, both ends included."""
        span = self.tool_rotation_max_rad - self.tool_rotation_min_rad
        if span <= 0 or self.tool_rotation_step_rad <= 0:
            return np.array([self.tool_rotation_min_rad])
        count = int(np.floor(span / self.tool_rotation_step_rad + 1e-9)) + 1
        out: FloatArray = self.tool_rotation_min_rad + self.tool_rotation_step_rad * np.arange(count, dtype=float)
        return out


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
    min_clearance_m: float | None = None  # None: no collision check (no environment section)


@dataclass(frozen=True)
class Task:
    """A validated task: robot, tool, redundancy grid, objective, limits and poses.

    ``robot`` is a 7-DOF :class:`SerialArm`, or a :class:`PlanarArm` (robot names in
    :data:`~pipeline.tasks.robot_checks.PLANAR_ROBOTS`) whose poses lie in the plane ``z = 0`` with their TCP z axis
    along the plane's normal, so the tool rotation is the pointing angle θ.
    """

    name: str
    source: str  # the task file's path, or "<memory>"
    robot: Robot
    masses: MassSet
    tool: Tool
    redundancy: RedundancySampling
    objective: Objective
    limits: PathLimits
    mode: PlanMode
    fixed_value_rad: float  # β or E1 of the `fixed` mode and of the standard baseline
    poses: tuple[TaskPose, ...]
    # The named frames of the task file and "base", each its read-only 4×4 pose in the base frame.
    frames: Mapping[str, FloatArray] = field(default_factory=dict)
    warnings: tuple[RunWarning, ...] = ()  # found while loading; written with the run
    environment: Environment | None = None  # None: the cell is not modelled, no collision check
