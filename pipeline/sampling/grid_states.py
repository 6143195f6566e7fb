"""The grid's indices at N states × 8 branches, one evaluation per distinct Jacobian, valid branches only.

:func:`pipeline.sampling.sampler.evaluate_states` evaluates every branch of every state,
including branches outside the joint limits (at q = 0, a stretched singular arm whose
condition number sends the singular values to the SVD fallback). Grid sampling needs
less, so :func:`grid_states` does less, with the same values:

- **Branch flips (swivel).** At a fixed swivel angle the 8 branches are flips of one
  another (:mod:`pipeline.kinematics.branches`): their Jacobians are equal up to column
  signs, so the condition number, ``C_x``, the stiffness and the deflection are shared,
  ``Jᵀ w`` differs by signs and gravity follows from one set of frames. Each state is
  evaluated once, from its first branch inside the limits flipped back to branch 0,
  exactly as :func:`~pipeline.sampling.sampler.evaluate_states` does.
- **E1: in two groups of four.** With q3 held the wrist flip (branch ``b`` XOR 4) and
  the shoulder and elbow flips together (``b`` XOR 3) keep q3, so the E1 branches
  {0, 3, 4, 7} and {1, 2, 5, 6} are flips of one another in the same way: each group
  is evaluated once, from its first branch inside the limits flipped to the group's
  first branch. The four branches of a group then hold equal condition numbers,
  stiffnesses and deflections (mathematically equal; evaluated separately they would
  differ by round-off, about 1e-15 relative), so on such a tie the planner's tie rule
  decides, not the round-off.
- **Valid branches only.** Groups with no branch inside the limits are not evaluated;
  their branches hold NaN as in :func:`~pipeline.sampling.sampler.evaluate_states`.
- **Asked fields only.** Given ``needed``, the condition number (a kernel per Jacobian) is
  evaluated only for it or ``singular``, ``C_x`` only for the stiffness or the deflection,
  ``Jᵀ w`` and the capacities only for λ_sat or its joint (gravity's check against the
  limits is always made, from the torques unless a bound over every configuration,
  :func:`~pipeline.kinematics.gravity.gravity_torque_bound`, proves it passes), the
  clearance only for itself; a field left out holds NaN
  (``singular`` False, ``saturating_joint`` and ``clearance_pair`` −1). The sampler asks
  for the fields it stores and those the task's constraints read
  (:func:`~pipeline.sampling.constraints.fields_read`); a lazily read field asks for itself.

For the swivel angle the values equal :func:`~pipeline.sampling.sampler.evaluate_states`
bit for bit; for E1 they equal it to round-off (``tests/sampling/test_grid_states.py``).
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass, fields

import numpy as np

from pipeline.collision.cell import state_clearance
from pipeline.indices import (
    cartesian_compliance,
    condition_number,
    deflection,
    directional_stiffness,
    force_capacity_from_torques,
    gravity_outside_limits,
    joint_torques_per_wrench,
)
from pipeline.kinematics.branches import N_BRANCHES, branch_gravity_torques, branch_signs, flip
from pipeline.kinematics.forward import chain_frames, tcp_jacobians
from pipeline.kinematics.gravity import gravity_torque_bound
from pipeline.robots import serial_arm
from pipeline.sampling.sampler import SINGULAR_CONDITION_NUMBER, TaskArrays, solve_targets, wrench_and_direction
from pipeline.tasks.task import Parameterisation, Task
from pipeline.types import FloatArray

# Branches that share one Jacobian up to column signs, each row its first branch XOR the
# flips (0, 3, 4, 7) for E1 (q3 held) and every flip for the swivel angle.
_SWIVEL_GROUPS = np.arange(N_BRANCHES)[None, :]
_E1_GROUPS = np.array([[0, 3, 4, 7], [1, 2, 5, 6]])


@dataclass(frozen=True)
class GridStates:
    """The grid fields of N states, shapes ``(N, 8)`` unless stated (see :class:`~pipeline.sampling.grid.SampledGrid`).

    Index arrays hold NaN where ``valid`` is False; ``saturating_joint`` is 0-based,
    −1 when none.
    """

    valid: np.ndarray
    reachable: np.ndarray  # (N,)
    singular: np.ndarray
    lambda_sat: FloatArray
    saturating_joint: np.ndarray  # int8
    gravity_infeasible: np.ndarray
    stiffness_n_per_m: FloatArray
    condition_number: FloatArray
    deflection_m: FloatArray
    clearance_m: FloatArray
    clearance_pair: np.ndarray
    q: FloatArray  # (N, 8, n) joint angles (rad, controller convention), NaN where the IK has no solution


# The index fields (the joint angles are the IK's, not a grid field).
GRID_STATE_FIELDS = frozenset(f.name for f in fields(GridStates)) - {"q"}


def grid_states(
    task: Task,
    arrays: TaskArrays,
    pose_index: np.ndarray,
    tool_rotation: FloatArray,
    parameter: FloatArray,
    needed: Collection[str] = GRID_STATE_FIELDS,
) -> GridStates:
    """The grid fields at N states ``(pose_index, tool_rotation, parameter)`` given as ``(N,)`` arrays.

    Same arguments and values as :func:`~pipeline.sampling.sampler.evaluate_states` (per
    branch for E1, shared by the flips for the swivel angle). Only the fields in ``needed``
    are sure to be evaluated; ``valid``, ``reachable`` and ``gravity_infeasible`` always are.
    The others hold their empty value (module docstring).
    """
    robot, tool = serial_arm(task.robot), task.tool
    pose_index = np.asarray(pose_index, dtype=np.int64)
    solved = solve_targets(task, arrays, pose_index, tool_rotation, parameter)
    sol, q = solved.solutions, solved.solutions.q
    n_states = q.shape[0]
    # The wrench and stiffness direction once per TCP target (row by row, so the same values).
    target_wrench, target_eta = wrench_and_direction(arrays, solved.target_pose, solved.target_tcp)
    finite: np.ndarray = sol.valid  # the IK's q is finite exactly where it is valid (IKSolutions)
    groups = _SWIVEL_GROUPS if task.redundancy.parameterisation is Parameterisation.SWIVEL else _E1_GROUPS
    # One configuration per (state, group) with a branch inside the limits: the group's
    # first such branch flipped to the group's first branch (angles wrapped, as flip does).
    inside = finite[:, groups]  # (N, groups, flips)
    state, group = np.nonzero(inside.any(axis=-1))
    first = groups[group, np.argmax(inside[state, group], axis=-1)]
    reference = flip(q[state, first], first ^ groups[group, 0])
    frames = chain_frames(robot, reference)
    flips = tuple(int(k) for k in groups[0] ^ groups[0, 0])
    signs = branch_signs(robot)
    axis_signs = signs.joint_axes[list(flips)]
    columns = groups[group]  # (M, flips): the branch of each flip
    jac = tcp_jacobians(robot, tool, reference, frames)
    wrench_base, eta = target_wrench[solved.target[state]], target_eta[solved.target[state]]
    tau_max = np.asarray(robot.tau_max_nm)
    want_capacity = "lambda_sat" in needed or "saturating_joint" in needed
    if want_capacity:
        tau_g = branch_gravity_torques(robot, task.masses, tool, frames, signs, flips=flips)  # (M, flips, n)
        tau_w = joint_torques_per_wrench(jac, wrench_base)[:, None, :] * axis_signs
        cap = force_capacity_from_torques(tau_w, tau_g, -tau_max, tau_max)
        gravity_infeasible = cap.gravity_infeasible
    elif np.all(gravity_torque_bound(robot, task.masses, tool) < tau_max):
        gravity_infeasible = np.zeros((state.size, len(flips)), dtype=bool)  # proven for every configuration
    else:
        tau_g = branch_gravity_torques(robot, task.masses, tool, frames, signs, flips=flips)
        gravity_infeasible = gravity_outside_limits(tau_g, -tau_max, tau_max)
    want_cond = "condition_number" in needed or "singular" in needed
    cond = condition_number(jac) if want_cond else np.full(state.size, np.nan)
    stiffness_q = robot.joint_stiffness_nm_per_rad
    stiffness = np.full(state.size, np.nan)
    shift = np.full(state.size, np.nan)
    if stiffness_q is not None and ("stiffness_n_per_m" in needed or "deflection_m" in needed):
        compliance = cartesian_compliance(jac, np.asarray(stiffness_q))
        stiffness = directional_stiffness(compliance, eta)
        shift = np.linalg.norm(deflection(compliance, wrench_base)[..., :3], axis=-1)

    rows = state[:, None]

    def scatter(values: np.ndarray, fill: float | int, dtype: type = float) -> np.ndarray:
        out: np.ndarray = np.full((n_states, N_BRANCHES), fill, dtype=dtype)
        out[rows, columns] = values
        np.copyto(out, fill, where=~finite)
        return out

    empty = np.broadcast_to(np.float64(np.nan), finite.shape)
    empty_joint = np.broadcast_to(np.int8(-1), finite.shape)
    cond_full = scatter(cond[:, None], np.nan) if want_cond else empty
    singular = np.zeros_like(finite)
    if "singular" in needed:
        flags = sol.wrist_singular | sol.shoulder_singular[..., None] | sol.elbow_singular[..., None]
        singular = (flags | (cond_full > SINGULAR_CONDITION_NUMBER)) & finite
    clearance, clearance_pair = empty, np.broadcast_to(np.int64(-1), finite.shape)
    if "clearance_m" in needed or "clearance_pair" in needed:
        clearance, clearance_pair = state_clearance(task, q, sol.valid & finite)
        clearance, clearance_pair = clearance * np.where(finite, 1.0, np.nan), np.where(finite, clearance_pair, -1)
    want_compliance = "stiffness_n_per_m" in needed or "deflection_m" in needed
    return GridStates(
        valid=sol.valid & finite,
        reachable=sol.reachable,
        singular=singular,
        lambda_sat=scatter(cap.lambda_sat, np.nan) if want_capacity else empty,
        saturating_joint=scatter(cap.saturating_joint, -1, np.int8) if want_capacity else empty_joint,
        gravity_infeasible=scatter(gravity_infeasible, False, bool),
        stiffness_n_per_m=scatter(stiffness[:, None], np.nan) if want_compliance else empty,
        condition_number=cond_full,
        deflection_m=scatter(shift[:, None], np.nan) if want_compliance else empty,
        clearance_m=clearance,
        clearance_pair=clearance_pair,
        q=q,
    )
