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
    gravity_outside_limits,
    joint_torques_per_wrench,
)
from pipeline.kinematics.forward import chain_frames, tcp_jacobians
from pipeline.kinematics.gravity import gravity_torque_bound, gravity_torques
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


# Indices that only some callers need (``lambda_sat``: λ_sat and the per-joint λ_i); the gravity check is
# always made, from τ_g unless a bound over every configuration proves it passes.
OPTIONAL_FIELDS = frozenset({"lambda_sat", "stiffness_n_per_m", "condition_number", "clearance_m"})


def branch_states(
    task: Task,
    arrays: TaskArrays,
    pose_index: np.ndarray,
    tool_rotation: FloatArray,
    parameter: FloatArray,
    branch: np.ndarray,
    needed: frozenset[str] = OPTIONAL_FIELDS,
) -> BranchStates:
    """The indices at N states ``(pose, tool rotation, β or E1)`` on ``branch``, all ``(N,)`` arrays
    (angles in rad; the tool rotation of a non-drill pose is taken as 0, as in the sampler).

    Of :data:`OPTIONAL_FIELDS`, only those in ``needed`` are evaluated; the others hold NaN.
    """
    robot, tool = serial_arm(task.robot), task.tool
    pose_index = np.asarray(pose_index, dtype=np.int64)
    sol, tcp = solve_states(task, arrays, pose_index, tool_rotation, parameter)
    picked = (np.arange(pose_index.size), np.asarray(branch, dtype=np.int64))
    q = sol.q[picked]
    valid = sol.valid[picked] & np.all(np.isfinite(q), axis=-1)
    # Only the valid states are evaluated (an invalid one at q = 0 would be a stretched,
    # singular arm sent to the SVD fallback); the others hold NaN.
    (inside,) = np.nonzero(valid)
    q_in = q[inside]
    wrench_base, eta = wrench_and_direction(arrays, pose_index[inside], tcp[inside])
    frames = chain_frames(robot, q_in)
    jac = tcp_jacobians(robot, tool, q_in, frames)
    tau_max = np.asarray(robot.tau_max_nm)
    lambda_sat, lambda_joint = np.full(inside.size, np.nan), np.full((inside.size, robot.n_joints), np.nan)
    if "lambda_sat" in needed:
        tau_g = gravity_torques(robot, task.masses, tool, q_in, frames)
        cap = force_capacity_from_torques(joint_torques_per_wrench(jac, wrench_base), tau_g, -tau_max, tau_max)
        gravity_infeasible, lambda_sat, lambda_joint = cap.gravity_infeasible, cap.lambda_sat, cap.lambda_joint
    elif np.all(gravity_torque_bound(robot, task.masses, tool) < tau_max):
        gravity_infeasible = np.zeros(inside.size, dtype=bool)  # proven for every configuration
    else:
        tau_g = gravity_torques(robot, task.masses, tool, q_in, frames)
        gravity_infeasible = gravity_outside_limits(tau_g, -tau_max, tau_max)

    def spread(values: np.ndarray, fill: float | bool) -> np.ndarray:
        out: np.ndarray = np.full((pose_index.size,) + values.shape[1:], fill, dtype=values.dtype)
        out[inside] = values
        return out

    stiffness = np.full(inside.size, np.nan)
    if robot.joint_stiffness_nm_per_rad is not None and "stiffness_n_per_m" in needed:
        compliance = cartesian_compliance(jac, np.asarray(robot.joint_stiffness_nm_per_rad))
        stiffness = directional_stiffness(compliance, eta)
    condition = condition_number(jac) if "condition_number" in needed else np.full(inside.size, np.nan)
    clearance = state_clearance(task, q, valid)[0] if "clearance_m" in needed else np.full(q.shape[0], np.nan)
    return BranchStates(
        q=q,
        valid=valid,
        gravity_infeasible=spread(gravity_infeasible, False),
        lambda_sat=spread(lambda_sat, np.nan),
        lambda_joint=spread(lambda_joint, np.nan),
        stiffness_n_per_m=spread(stiffness, np.nan),
        condition_number=spread(condition, np.nan),
        clearance_m=np.where(valid, clearance, np.nan),
    )
