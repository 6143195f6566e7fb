"""Per-pose redundancy grids: closed-form IK over (tool rotation × β × branch) and indices.

For every pose of a task the sampler solves the inverse kinematics exactly at every
grid point — tool rotation ``a`` about the TCP z axis (drill poses only), redundancy
parameter ``b`` (swivel angle β or joint-3 angle E1) and the 8 branches ``k`` — and
evaluates every index there. Arrays have shape ``(P, A, B, K)`` (``(P, A, B, K, 7)``
for joint vectors). Poses are processed in chunks so peak memory stays bounded.

Non-drill poses (mill, contact) constrain all six TCP DOF: they are evaluated at
rotation 0 and valid only at the grid column ``a0`` whose rotation is closest to 0.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pipeline.exceptions import UnreachablePoseError
from pipeline.gravity import gravity_torques
from pipeline.ik_srs import ik_e1, ik_swivel
from pipeline.indices import (
    cartesian_compliance,
    condition_number,
    deflection,
    directional_stiffness,
    force_capacity,
    wrench_in_base,
)
from pipeline.kinematics import chain_frames, tcp_jacobians
from pipeline.robots.model import FloatArray
from pipeline.tasks import Parameterisation, PoseKind, Task, TaskPose

N_BRANCHES = 8
# Above this condition number a configuration is flagged singular (σ_max/σ_min of J).
SINGULAR_CONDITION_NUMBER = 1e6
_CHUNK_CONFIGURATIONS = 400_000


@dataclass(frozen=True)
class SampledGrid:
    """Everything known about every grid state of a task.

    ``valid`` = reachable, finite and inside joint limits (constraints of the objective
    are applied later, by the planner's problem builder). Index arrays hold NaN where
    the state is not valid. ``saturating_joint`` is 0-based, −1 when none.
    """

    parameter_rad: FloatArray  # (B,) β or E1 values
    tool_rotation_rad: FloatArray  # (A,)
    q: FloatArray  # (P, A, B, K, 7)
    valid: np.ndarray  # (P, A, B, K) bool
    reachable: np.ndarray  # (P, A, B) bool
    singular: np.ndarray  # (P, A, B, K) bool
    lambda_sat: FloatArray  # (P, A, B, K)
    saturating_joint: np.ndarray  # (P, A, B, K) int
    gravity_infeasible: np.ndarray  # (P, A, B, K) bool
    stiffness_n_per_m: FloatArray  # (P, A, B, K) along each pose's η
    condition_number: FloatArray  # (P, A, B, K)
    deflection_m: FloatArray  # (P, A, B, K) |translation| under the task wrench

    @property
    def shape(self) -> tuple[int, int, int, int]:
        """``(P, A, B, K)``."""
        return self.valid.shape  # type: ignore[return-value]


def stiffness_direction(task: Task, pose: TaskPose, tcp_rotation: FloatArray, wrench_base: FloatArray) -> FloatArray:
    """Unit direction η (base frame) along which a pose's stiffness is reported.

    The pose's own direction, else the objective's, else the task force's direction,
    else the TCP z axis. Shapes: ``tcp_rotation (A, 3, 3)``, ``wrench_base (A, 6)``;
    returns ``(A, 3)``.
    """
    count = tcp_rotation.shape[0]
    for given in (pose.stiffness_direction, task.objective.stiffness_direction):
        if given is not None:
            return np.broadcast_to(given / np.linalg.norm(given), (count, 3)).copy()
    force = wrench_base[:, :3]
    norm = np.linalg.norm(force, axis=-1, keepdims=True)
    axis = tcp_rotation[:, :, 2]
    return np.where(norm > 0, force / np.where(norm > 0, norm, 1.0), axis)


def _rotations_about_z(angles: FloatArray) -> FloatArray:
    c, s = np.cos(angles), np.sin(angles)
    out = np.zeros(angles.shape + (4, 4))
    out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1] = c, -s, s, c
    out[..., 2, 2] = out[..., 3, 3] = 1.0
    return out


def pose_targets(task: Task, pose: TaskPose, rotations: FloatArray) -> tuple[FloatArray, FloatArray]:
    """TCP and flange targets (base frame) of ``pose`` turned by ``rotations`` (rad) about TCP z.

    Returns ``(tcp (A, 4, 4), flange (A, 4, 4))``.
    """
    tcp = pose.matrix @ _rotations_about_z(rotations)
    flange = tcp @ np.linalg.inv(task.tool.tcp_matrix)
    return tcp, flange


def sample_task(task: Task, progress: Callable[[int, int], None] | None = None) -> SampledGrid:
    """Sample every pose of ``task`` over its redundancy grid.

    ``progress(done, total)`` is called after each chunk of poses. Raises
    :class:`UnreachablePoseError` naming the first pose that is out of reach or has
    no joint-limit-feasible configuration anywhere on the grid.
    """
    robot, tool = task.robot, task.tool
    params = task.redundancy.parameter_values()
    rotations = task.redundancy.tool_rotation_values()
    if not any(p.kind is PoseKind.DRILL for p in task.poses):
        rotations = np.array([0.0])
    n_p, n_a, n_b, n_j = len(task.poses), rotations.size, params.size, robot.n_joints
    a0 = int(np.argmin(np.abs(rotations)))
    shape = (n_p, n_a, n_b, N_BRANCHES)
    out = {
        "q": np.full(shape + (n_j,), np.nan),
        "valid": np.zeros(shape, dtype=bool),
        "reachable": np.zeros(shape[:3], dtype=bool),
        "singular": np.zeros(shape, dtype=bool),
        "lambda_sat": np.full(shape, np.nan),
        "saturating_joint": np.full(shape, -1, dtype=np.int64),
        "gravity_infeasible": np.zeros(shape, dtype=bool),
        "stiffness_n_per_m": np.full(shape, np.nan),
        "condition_number": np.full(shape, np.nan),
        "deflection_m": np.full(shape, np.nan),
    }
    solve = ik_e1 if task.redundancy.parameterisation is Parameterisation.E1 else ik_swivel
    tau_max = np.asarray(robot.tau_max_nm)
    stiffness = robot.joint_stiffness_nm_per_rad
    per_pose = n_a * n_b * N_BRANCHES
    chunk = max(1, _CHUNK_CONFIGURATIONS // per_pose)
    for start in range(0, n_p, chunk):
        stop = min(n_p, start + chunk)
        for p in range(start, stop):
            pose = task.poses[p]
            drill = pose.kind is PoseKind.DRILL
            pose_rot = rotations if drill else np.zeros(1)
            columns = slice(None) if drill else slice(a0, a0 + 1)
            tcp, flange = pose_targets(task, pose, pose_rot)
            sol = solve(robot, flange[:, None], params[None, :])
            q = sol.q  # (A', B, K, 7)
            wrench = wrench_in_base(tcp[:, :3, :3], pose.wrench, pose.wrench_frame.value)  # (A', 6)
            eta = stiffness_direction(task, pose, tcp[:, :3, :3], wrench)
            finite = np.isfinite(q).all(axis=-1)
            q_eval = np.where(finite[..., None], q, 0.0)
            frames = chain_frames(robot, q_eval)
            jac = tcp_jacobians(robot, tool, q_eval, frames)
            tau_g = gravity_torques(robot, task.masses, tool, q_eval, frames)
            w = wrench[:, None, None, :]
            cap = force_capacity(jac, tau_g, -tau_max, tau_max, w)
            cond = condition_number(jac)
            nan = np.where(finite, 1.0, np.nan)
            out["q"][p, columns] = q
            out["valid"][p, columns] = sol.valid
            out["reachable"][p, columns] = sol.reachable
            singular = sol.wrist_singular | sol.shoulder_singular[..., None] | sol.elbow_singular[..., None]
            out["singular"][p, columns] = (singular | (cond > SINGULAR_CONDITION_NUMBER)) & finite
            out["lambda_sat"][p, columns] = cap.lambda_sat * nan
            out["saturating_joint"][p, columns] = np.where(finite, cap.saturating_joint, -1)
            out["gravity_infeasible"][p, columns] = cap.gravity_infeasible & finite
            out["condition_number"][p, columns] = cond * nan
            if stiffness is not None:
                compliance = cartesian_compliance(jac, np.asarray(stiffness))
                out["stiffness_n_per_m"][p, columns] = directional_stiffness(compliance, eta[:, None, None, :]) * nan
                shift = deflection(compliance, w)[..., :3]
                out["deflection_m"][p, columns] = np.linalg.norm(shift, axis=-1) * nan
        if progress is not None:
            progress(stop, n_p)
    _check_every_pose_feasible(task, out["reachable"], out["valid"])
    return SampledGrid(parameter_rad=params, tool_rotation_rad=rotations, **out)


def _check_every_pose_feasible(task: Task, reachable: np.ndarray, valid: np.ndarray) -> None:
    robot = task.robot
    shoulder = np.array([0.0, 0.0, robot.d_bs])
    reach = robot.d_se + robot.d_ew
    for p, pose in enumerate(task.poses):
        if valid[p].any():
            continue
        flange = pose_targets(task, pose, np.zeros(1))[1][0]
        wrist = flange[:3, 3] - robot.d_wf * flange[:3, 2]
        distance = float(np.linalg.norm(wrist - shoulder))
        if not reachable[p].any():
            message = (
                f"out of reach: the wrist point is {distance:.4f} m from the shoulder, "
                f"the arm reaches {abs(robot.d_se - robot.d_ew):.3f} to {reach:.3f} m"
            )
        else:
            message = (
                "no configuration inside the joint limits anywhere on the redundancy grid "
                f"(wrist point {distance:.4f} m from the shoulder, reach {reach:.3f} m)"
            )
        raise UnreachablePoseError(message, file=task.source, line=pose.line, pose=pose.name, field="position_m")
