"""Every index at N states, each on one given IK branch: the refinement's evaluations.

The refinement and the per-pose continuous best move each pose on its own branch, so
they need one configuration per state, not the eight of
:func:`~pipeline.sampling.sampler.evaluate_states`. :func:`branch_states` solves the
closed-form IK as the sampler does (:func:`~pipeline.sampling.sampler.solve_states`,
so the joint angles are the sampled ones bit for bit), keeps the asked branch, and
evaluates the Jacobian, gravity and every index on those N configurations only —
an eighth of the work for E1 tasks, and no branch-sign expansion for the swivel angle.
Values equal :func:`~pipeline.sampling.sampler.evaluate_states` at the same branch to
round-off (tested to 1e-9 relative; the sampler's swivel path derives branches by sign
flips of branch 0, so its round-off differs, most in large λ_i).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.collision.cell import state_clearance
from pipeline.indices import (
    cartesian_compliance,
    condition_number,
    directional_stiffness,
    force_capacity_from_torques,
    joint_torques_per_wrench,
)
from pipeline.kinematics.forward import chain_frames, tcp_jacobians
from pipeline.kinematics.gravity import gravity_torques
from pipeline.robots import serial_arm
from pipeline.sampling.sampler import TaskArrays, solve_states, wrench_and_direction
from pipeline.tasks.task import Task
from pipeline.types import FloatArray


@dataclass(frozen=True)
class BranchStates:
    """N states on their branch: joint angles ``q (N, 7)`` (rad) and the indices, ``(N,)`` unless
    stated; NaN where ``valid`` (reachable, inside the joint limits) is False."""

    q: FloatArray
    valid: np.ndarray
    gravity_infeasible: np.ndarray
    lambda_sat: FloatArray
    lambda_joint: FloatArray  # (N, 7): the multiple of the wrench that saturates each joint
    stiffness_n_per_m: FloatArray
    condition_number: FloatArray
    clearance_m: FloatArray

    def index(self, name: str) -> FloatArray:
        """The ``(N,)`` values of index ``name`` (a :class:`~pipeline.sampling.grid.SampledGrid` field name)."""
        return np.asarray(getattr(self, name), dtype=float)


def branch_states(
    task: Task,
    arrays: TaskArrays,
    pose_index: np.ndarray,
    tool_rotation: FloatArray,
    parameter: FloatArray,
    branch: np.ndarray,
) -> BranchStates:
    """The indices at N states ``(pose, tool rotation, β or E1)`` on ``branch``, all ``(N,)`` arrays
    (angles in rad; the tool rotation of a non-drill pose is taken as 0, as in the sampler)."""
    robot, tool = serial_arm(task.robot), task.tool
    pose_index = np.asarray(pose_index, dtype=np.int64)
    rows = np.arange(pose_index.size)
    sol, tcp = solve_states(task, arrays, pose_index, tool_rotation, parameter)
    picked = (rows, np.asarray(branch, dtype=np.int64))
    q = sol.q[picked]
    valid = sol.valid[picked] & np.all(np.isfinite(q), axis=-1)
    nan = np.where(valid, 1.0, np.nan)
    q_eval = np.where(valid[:, None], q, 0.0)
    wrench_base, eta = wrench_and_direction(arrays, pose_index, tcp)
    frames = chain_frames(robot, q_eval)
    jac = tcp_jacobians(robot, tool, q_eval, frames)
    tau_g = gravity_torques(robot, task.masses, tool, q_eval, frames)
    tau_max = np.asarray(robot.tau_max_nm)
    cap = force_capacity_from_torques(joint_torques_per_wrench(jac, wrench_base), tau_g, -tau_max, tau_max)
    stiffness = np.full(pose_index.size, np.nan)
    if robot.joint_stiffness_nm_per_rad is not None:
        compliance = cartesian_compliance(jac, np.asarray(robot.joint_stiffness_nm_per_rad))
        stiffness = directional_stiffness(compliance, eta) * nan
    clearance, _ = state_clearance(task, q, valid)
    return BranchStates(
        q=q,
        valid=valid,
        gravity_infeasible=cap.gravity_infeasible & valid,
        lambda_sat=cap.lambda_sat * nan,
        lambda_joint=cap.lambda_joint * nan[:, None],
        stiffness_n_per_m=stiffness,
        condition_number=condition_number(jac) * nan,
        clearance_m=clearance * nan,
    )
