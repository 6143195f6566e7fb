"""Task indices, batched over leading axes: force capacity, stiffness, conditioning.

The numerical cores take arrays (Jacobians, torques, limits, wrenches), not robot
objects, so they run unchanged on the iiwa (6×7 Jacobians) and on the planar seed
arm (2×3). Wrenches are what the tool applies to the environment; Jacobians are
``[linear; angular]`` in the base frame at the TCP.

:mod:`pipeline.kinematics.branches` (imported on its own: it takes the robot model)
evaluates the eight IK branches of an SRS arm at one redundancy value from one
branch's frames.
"""

from __future__ import annotations

from pipeline.indices.conditioning import (
    GRAM_CONDITION_LIMIT,
    Conditioning,
    condition_number,
    conditioning,
    manipulability,
    natural_length,
    scale_linear_rows,
    scaled_condition_number,
    singular_values,
)
from pipeline.indices.force_capacity import (
    DEFAULT_ZERO_TOLERANCE,
    ForceCapacity,
    force_capacity,
    force_capacity_from_torques,
    gravity_outside_limits,
    joint_torques_per_wrench,
)
from pipeline.indices.stiffness import (
    axis_stiffness,
    cartesian_compliance,
    criterion,
    deflection,
    directional_stiffness,
)
from pipeline.indices.wrench import WRENCH_FRAMES, wrench_in_base

__all__ = [
    "DEFAULT_ZERO_TOLERANCE",
    "GRAM_CONDITION_LIMIT",
    "WRENCH_FRAMES",
    "Conditioning",
    "ForceCapacity",
    "axis_stiffness",
    "cartesian_compliance",
    "condition_number",
    "conditioning",
    "criterion",
    "deflection",
    "directional_stiffness",
    "force_capacity",
    "force_capacity_from_torques",
    "gravity_outside_limits",
    "joint_torques_per_wrench",
    "manipulability",
    "natural_length",
    "scale_linear_rows",
    "scaled_condition_number",
    "singular_values",
    "wrench_in_base",
]
