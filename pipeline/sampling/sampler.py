"""Per-pose redundancy grids: closed-form IK over (tool rotation × β × branch) and indices.

For every pose of a task the sampler solves the inverse kinematics exactly at every
grid point — tool rotation ``a`` about the TCP z axis (drill poses only), redundancy
parameter ``b`` (swivel angle β or joint-3 angle E1) and the 8 branches ``k`` — and
evaluates every index there. Grid arrays have shape ``(P, A, B, K)`` (``(P, A, B, K, 7)``
for joint vectors). States are processed in chunks so peak memory stays bounded.

Non-drill poses (mill, contact) constrain all six TCP DOF: they are evaluated at tool
rotation 0 and are valid only in the grid column ``a0`` whose rotation is closest to 0.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from pipeline.collision.cell import cell_model, state_clearance
from pipeline.exceptions import UnreachablePoseError
from pipeline.geometry import axis_rotation, homogeneous
from pipeline.indices import (
    cartesian_compliance,
    condition_number,
    deflection,
    directional_stiffness,
    force_capacity_from_torques,
    joint_torques_per_wrench,
    wrench_in_base,
)
from pipeline.kinematics.branches import N_BRANCHES, branch_gravity_torques, branch_signs, flip
from pipeline.kinematics.forward import chain_frames, tcp_jacobians
from pipeline.kinematics.gravity import gravity_torques
from pipeline.kinematics.ik_srs import IKSolutions, ik_e1_of_poses, ik_swivel_of_rows, self_motions
from pipeline.kinematics.swivel_reference import SwivelReference
from pipeline.robots import serial_arm
from pipeline.robots.planar3 import PlanarArm
from pipeline.sampling.constraints import fields_read, states_allowed
from pipeline.sampling.grid import SampledGrid
from pipeline.sampling.planar import sample_planar_task
from pipeline.sampling.reach import reach_message
from pipeline.sampling.threads import chunks_in_threads
from pipeline.tasks.task import Parameterisation, PoseKind, Task, WrenchFrame
from pipeline.types import FloatArray

# Above this condition number (σ_max/σ_min of the TCP Jacobian) a configuration is
# flagged singular.
SINGULAR_CONDITION_NUMBER = 1e6
# (pose, rotation, parameter) states per chunk, × 8 branches: small enough that the chunk's
# temporaries stay near the cache (measured on a 1,000-pose E1 line: 4,096 samples faster
# than 25,000 and peaks 240 MiB lower).
CHUNK_STATES = 4_096


@dataclass(frozen=True)
class TaskArrays:
    """A task's poses stacked for vectorised evaluation (base frame, SI)."""

    tcp: FloatArray  # (P, 4, 4) TCP poses at tool rotation 0
    wrench: FloatArray  # (P, 6) as written in the task
    wrench_in_tcp: np.ndarray  # (P,) bool: the wrench is expressed in the TCP frame
    drill: np.ndarray  # (P,) bool: the tool rotation is free
    eta: FloatArray  # (P, 3) stiffness direction, NaN where the default applies


def task_arrays(task: Task) -> TaskArrays:
    """Stack the poses of ``task``."""
    default = task.objective.stiffness_direction
    eta = np.full((len(task.poses), 3), np.nan)
    for p, pose in enumerate(task.poses):
        given = pose.stiffness_direction if pose.stiffness_direction is not None else default
        if given is not None:
            eta[p] = np.asarray(given) / np.linalg.norm(given)
    return TaskArrays(
        tcp=np.stack([pose.matrix for pose in task.poses]),
        wrench=np.stack([np.asarray(pose.wrench, dtype=float) for pose in task.poses]),
        wrench_in_tcp=np.array([pose.wrench_frame is WrenchFrame.TCP for pose in task.poses]),
        drill=np.array([pose.kind is PoseKind.DRILL for pose in task.poses]),
        eta=eta,
    )


@dataclass(frozen=True)
class StateEvaluation:
    """Indices of N states (pose, tool rotation, parameter) × 8 branches.

    Shapes ``(N, 8)`` unless stated. Index arrays hold NaN where ``valid`` is False.
    ``saturating_joint`` is 0-based, −1 when none. ``torque_nm`` is ``τ_g + Jᵀ w``
    under the task wrench itself (λ = 1).
    """

    q: FloatArray  # (N, 8, 7)
    valid: np.ndarray
    reachable: np.ndarray  # (N,)
    singular: np.ndarray
    lambda_sat: FloatArray
    lambda_joint: FloatArray  # (N, 8, 7)
    saturating_joint: np.ndarray
    gravity_infeasible: np.ndarray
    stiffness_n_per_m: FloatArray
    condition_number: FloatArray
    deflection_m: FloatArray
    torque_nm: FloatArray  # (N, 8, 7)
    tcp: FloatArray  # (N, 4, 4) TCP target at the state's tool rotation
    wrench_base: FloatArray  # (N, 6)
    clearance_m: FloatArray  # (N, 8) smallest signed distance to the cell and itself; NaN: not modelled
    clearance_pair: np.ndarray  # (N, 8) its pair (pipeline.collision.cell.CellModel.pair_names), -1 none

    def index(self, name: str) -> FloatArray:
        """The ``(N, 8)`` values of index ``name`` (a :class:`SampledGrid` field name)."""
        return np.asarray(getattr(self, name), dtype=float)


def _shared_branch_geometry(
    task: Task, q: FloatArray, finite: np.ndarray, wrench_base: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray | None]:
    """Torques and conditioning of the 8 swivel branches from one reference configuration.

    At a fixed swivel angle the branches are flips of one another
    (:mod:`pipeline.kinematics.branches`, tested against the IK): their Jacobians differ by
    column signs, so the condition number and ``C_x`` are shared and ``Jᵀ w`` changes
    sign per joint, while gravity follows from the reference frames by one product.
    ``q (N, 8, 7)`` holds NaN for branches outside the limits; the reference is any
    finite branch flipped back to branch 0. Returns ``τ_g (N, 8, n)``, ``τ_w = Jᵀ w
    (N, 8, n)``, the condition number ``(N, 8)`` and ``C_x (N, 1, 6, 6)`` (``None``
    without identified joint stiffness).
    """
    robot, tool = serial_arm(task.robot), task.tool
    rows = np.arange(q.shape[0])
    first = np.argmax(finite, axis=-1)
    reference = flip(np.where(np.any(finite, axis=-1)[:, None], q[rows, first], 0.0), first)
    frames = chain_frames(robot, reference)
    jac = tcp_jacobians(robot, tool, reference, frames)
    signs = branch_signs(robot)
    tau_g = branch_gravity_torques(robot, task.masses, tool, frames, signs)
    tau_w = joint_torques_per_wrench(jac, wrench_base)[:, None, :] * signs.joint_axes
    cond = np.broadcast_to(condition_number(jac)[:, None], finite.shape)
    stiffness_q = robot.joint_stiffness_nm_per_rad
    compliance = None if stiffness_q is None else cartesian_compliance(jac, np.asarray(stiffness_q))[:, None]
    return tau_g, tau_w, cond, compliance


def _distinct_rows(pose: np.ndarray, rotation_bits: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique`` of the keys ``(pose, rotation_bits)`` ``(N,)``: the first occurrence of each distinct key
    (in sorted key order) and each row's key. Sampled states come in runs of one key, so only the
    runs' keys are sorted; the result is the same."""
    change = (pose[1:] != pose[:-1]) | (rotation_bits[1:] != rotation_bits[:-1])
    starts = np.concatenate([[0], np.flatnonzero(change) + 1]) if pose.size else np.zeros(0, dtype=np.int64)
    run_pose, run_bits = pose[starts], rotation_bits[starts]
    # A stable sort by (pose, bits): the first run of each key comes first among its equals, as
    # np.unique(axis=0, return_index=True) returns it, without sorting rows as structured values.
    order = np.lexsort((run_bits, run_pose))
    sorted_pose, sorted_bits = run_pose[order], run_bits[order]
    new = np.ones(order.size, dtype=bool)
    new[1:] = (sorted_pose[1:] != sorted_pose[:-1]) | (sorted_bits[1:] != sorted_bits[:-1])
    run_key = np.empty(order.size, dtype=np.int64)
    run_key[order] = np.cumsum(new) - 1
    run = np.cumsum(np.concatenate([[0], change.astype(np.int64)])) if pose.size else starts
    return starts[order[new]], run_key[run]


@dataclass(frozen=True)
class SolvedStates:
    """The IK of N states and their distinct TCP targets (one per (pose, tool rotation) that occurs)."""

    solutions: IKSolutions  # leading shape (N,)
    target: np.ndarray  # (N,) int: each state's target
    target_pose: np.ndarray  # (T,) int: each target's pose
    target_tcp: FloatArray  # (T, 4, 4) TCP targets (base frame)


def solve_targets(
    task: Task, arrays: TaskArrays, pose_index: np.ndarray, tool_rotation: FloatArray, parameter: FloatArray
) -> SolvedStates:
    """:func:`solve_states` with the TCP targets given once per distinct (pose, tool rotation)."""
    pose_index = np.asarray(pose_index, dtype=np.int64)
    rotation = np.where(arrays.drill[pose_index], np.asarray(tool_rotation, dtype=float), 0.0)
    pose_index, rotation = np.broadcast_arrays(pose_index, rotation)
    # The TCP targets (and for β the self-motions) of each distinct (pose, rotation) once, the
    # rotation told apart by its bits: per target the same arithmetic, so the same values.
    first, inverse = _distinct_rows(pose_index.ravel(), np.ascontiguousarray(rotation).ravel().view(np.int64))
    inverse = inverse.reshape(pose_index.shape)
    target_pose = pose_index.ravel()[first]
    tcp_once = arrays.tcp[target_pose] @ homogeneous(axis_rotation("z", rotation.ravel()[first]))
    flange = tcp_once @ np.linalg.inv(task.tool.tcp_matrix)
    parameter = np.asarray(parameter, dtype=float)
    if task.redundancy.parameterisation is Parameterisation.E1:
        sol = ik_e1_of_poses(serial_arm(task.robot), flange, inverse, parameter)
    else:
        reference = SwivelReference(task.redundancy.swivel_reference)
        motion = self_motions(serial_arm(task.robot), flange, reference)
        sol = ik_swivel_of_rows(motion, inverse, parameter)
    return SolvedStates(solutions=sol, target=inverse, target_pose=target_pose, target_tcp=tcp_once)


def solve_states(
    task: Task, arrays: TaskArrays, pose_index: np.ndarray, tool_rotation: FloatArray, parameter: FloatArray
) -> tuple[IKSolutions, FloatArray]:
    """The closed-form IK of N states ``(N,)`` and their TCP targets ``(N, 4, 4)`` (base frame).

    The one place states are solved, so that joint angles recomputed later
    (:mod:`pipeline.sampling.joint_angles`) equal the sampled ones bit for bit.
    """
    solved = solve_targets(task, arrays, pose_index, tool_rotation, parameter)
    return solved.solutions, solved.target_tcp[solved.target]


def wrench_and_direction(arrays: TaskArrays, pose_index: np.ndarray, tcp: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The task wrench in the base frame ``(N, 6)`` and the stiffness direction η ``(N, 3)`` of N states.

    ``tcp (N, 4, 4)`` are the states' TCP targets (base frame). η is the pose's
    direction where given, else the force's direction, else the TCP z axis.
    """
    rot = tcp[:, :3, :3]
    wrench = arrays.wrench[pose_index]
    wrench_base = np.where(arrays.wrench_in_tcp[pose_index, None], wrench_in_base(rot, wrench, "tcp"), wrench)
    eta = arrays.eta[pose_index]
    force = wrench_base[:, :3]
    # The force's direction, scaled by its largest component first so that huge finite
    # forces (1e308 N) do not overflow the norm; none (TCP z) for a zero or infinite force.
    scale = np.max(np.abs(force), axis=-1, keepdims=True)
    usable = np.isfinite(scale) & (scale > 0)
    scaled = force / np.where(usable, scale, 1.0)
    norm = np.linalg.norm(scaled, axis=-1, keepdims=True)
    fallback = np.where(usable, scaled / np.where(usable, norm, 1.0), rot[:, :, 2])
    return wrench_base, np.where(np.isnan(eta), fallback, eta)


def evaluate_states(
    task: Task,
    arrays: TaskArrays,
    pose_index: np.ndarray,
    tool_rotation: FloatArray,
    parameter: FloatArray,
    branch_structure: bool = True,
    branch: np.ndarray | None = None,
) -> StateEvaluation:
    """Solve the IK and every index at N states given as ``(N,)`` arrays.

    The tool rotation (rad, about the TCP z axis) of non-drill poses is taken as 0
    whatever is passed; ``parameter`` is β or E1 (rad) per the task's parameterisation.
    With ``branch_structure`` (swivel parameterisation only) the Jacobian-based indices
    are computed once per state and shared by its 8 branches; without it, per branch.
    ``branch (N,)``: only that branch of each state needs its clearance (the others get NaN).
    """
    robot, tool = serial_arm(task.robot), task.tool
    pose_index = np.asarray(pose_index, dtype=np.int64)
    sol, tcp = solve_states(task, arrays, pose_index, tool_rotation, parameter)
    q = sol.q
    wrench_base, eta = wrench_and_direction(arrays, pose_index, tcp)

    finite: np.ndarray = np.all(np.isfinite(q), axis=-1)
    nan = np.where(finite, 1.0, np.nan)
    w = wrench_base[:, None, :]
    if branch_structure and task.redundancy.parameterisation is Parameterisation.SWIVEL:
        tau_g, tau_w, cond, compliance = _shared_branch_geometry(task, q, finite, wrench_base)
    else:
        q_eval = np.where(finite[..., None], q, 0.0)
        frames = chain_frames(robot, q_eval)
        jac = tcp_jacobians(robot, tool, q_eval, frames)
        tau_g = gravity_torques(robot, task.masses, tool, q_eval, frames)
        tau_w = joint_torques_per_wrench(jac, w)
        cond = condition_number(jac)
        stiffness_q = robot.joint_stiffness_nm_per_rad
        compliance = None if stiffness_q is None else cartesian_compliance(jac, np.asarray(stiffness_q))
    tau_max = np.asarray(robot.tau_max_nm)
    cap = force_capacity_from_torques(tau_w, tau_g, -tau_max, tau_max)
    stiffness = np.full(finite.shape, np.nan)
    shift = np.full(finite.shape, np.nan)
    if compliance is not None:
        stiffness = (
            directional_stiffness(compliance, np.broadcast_to(eta[:, None, :], compliance.shape[:-2] + (3,))) * nan
        )
        shift = (
            np.linalg.norm(deflection(compliance, np.broadcast_to(w, compliance.shape[:-2] + (6,)))[..., :3], axis=-1)
            * nan
        )
    singular = sol.wrist_singular | sol.shoulder_singular[..., None] | sol.elbow_singular[..., None]
    wanted = sol.valid & finite
    if branch is not None:
        wanted &= np.arange(q.shape[1])[None, :] == np.asarray(branch, dtype=np.int64)[:, None]
    clearance, clearance_pair = state_clearance(task, q, wanted)
    return StateEvaluation(
        q=q,
        valid=sol.valid & finite,
        reachable=sol.reachable,
        singular=(singular | (cond > SINGULAR_CONDITION_NUMBER)) & finite,
        lambda_sat=cap.lambda_sat * nan,
        lambda_joint=cap.lambda_joint * nan[..., None],
        saturating_joint=np.where(finite, cap.saturating_joint, -1),
        gravity_infeasible=cap.gravity_infeasible & finite,
        stiffness_n_per_m=stiffness,
        condition_number=cond * nan,
        deflection_m=shift,
        torque_nm=(tau_g + tau_w) * nan[..., None],
        tcp=tcp,
        wrench_base=wrench_base,
        clearance_m=clearance * nan,
        clearance_pair=np.where(finite, clearance_pair, -1),
    )


# The joint angles are not stored: pipeline.sampling.joint_angles solves them again on demand.
_GRID_FIELDS = tuple(
    f.name for f in fields(SampledGrid) if f.name not in ("parameter_rad", "tool_rotation_rad", "q", "allowed")
)
# Fields every grid stores, whatever it is asked to keep.
_ALWAYS_STORED = ("valid", "reachable")


def grid_rotations(task: Task) -> FloatArray:
    """The tool rotations (rad) sampled: the task's grid, or ``[0]`` with no drill pose."""
    if not any(p.kind is PoseKind.DRILL for p in task.poses):
        return np.array([0.0])
    return task.redundancy.tool_rotation_values()


def sample_task(
    task: Task, progress: Callable[[int, int], None] | None = None, keep: Collection[str] | None = None
) -> SampledGrid:
    """Sample every pose of ``task`` over its redundancy grid.

    ``progress(done, total)`` is called after each chunk of states. ``keep`` names the
    index fields to store (default: every one); the others are
    :class:`~pipeline.sampling.grid_index.SolvedIndex`, evaluated again where they are
    read. ``valid``, ``reachable`` and ``allowed`` (the task's constraints applied chunk
    by chunk) are always stored. Raises :class:`UnreachablePoseError` naming the first
    pose that is out of reach or has no joint-limit-feasible configuration anywhere on
    the grid.
    """
    if isinstance(task.robot, PlanarArm):
        return sample_planar_task(task)
    params = task.redundancy.parameter_values()
    rotations = grid_rotations(task)
    arrays = task_arrays(task)
    n_p, n_a, n_b = len(task.poses), rotations.size, params.size
    a0 = int(np.argmin(np.abs(rotations)))
    total = n_p * n_a * n_b
    from pipeline.sampling.grid_index import SolvedIndex  # they build on this module
    from pipeline.sampling.grid_states import GridStates, grid_states

    # Without a cell the clearance is NaN (pair −1) everywhere: one broadcast value, not two grids.
    model = cell_model(task)
    unmodelled = model is None
    # the nearest pair, −1 … pairs − 1: two bytes a state for any cell of fewer than 32,767 pairs
    pair_dtype = np.dtype(np.int16 if model is None or len(model.pair_names) < 2**15 - 1 else np.int64)
    names = [n for n in _GRID_FIELDS if not (unmodelled and n in ("clearance_m", "clearance_pair"))]
    stored = [n for n in names if keep is None or n in keep or n in _ALWAYS_STORED]
    needed = frozenset(stored) | fields_read(task)  # the fields left out are evaluated again where read
    flat: dict[str, np.ndarray] = {"allowed": np.empty((total, N_BRANCHES), dtype=bool)}
    from pipeline.sampling.joint_angles import GridJointAngles, keeps_angles  # it builds on this module

    n_joints = int(task.robot.n_joints)
    # A grid small enough for its joint angles to be kept keeps the ones solved here.
    solved_q = np.empty((total, N_BRANCHES, n_joints)) if keeps_angles(total, n_joints) else None
    lazy: dict[str, np.dtype[Any]] = {}

    def evaluate(start: int) -> tuple[slice, np.ndarray, GridStates, np.ndarray]:
        """The chunk of states from ``start``: its rows, grid column flag, fields and allowed states."""
        rows = slice(start, min(total, start + CHUNK_STATES))
        p_idx, a_idx, b_idx = np.unravel_index(np.arange(rows.start, rows.stop), (n_p, n_a, n_b))
        ev = grid_states(task, arrays, p_idx, rotations[a_idx], params[b_idx], needed)
        in_column = arrays.drill[p_idx] | (a_idx == a0)
        allowed = states_allowed(
            task, ev.valid & in_column[:, None], ev.gravity_infeasible, ev.lambda_sat, ev.condition_number,
            ev.stiffness_n_per_m, ev.clearance_m,
        )  # fmt: skip
        return rows, in_column, ev, allowed

    # The products here are of small matrices: BLAS threads bring no speed, and their spin-waiting
    # takes a core from the sampler on a shared machine (their number does not change the values).
    # The clearance's exact distances share one Pinocchio data object, so they stay on one thread.
    workers = 1 if "clearance_m" in needed or "clearance_pair" in needed else None
    with threadpool_limits(limits=1, user_api="blas"):
        for rows, in_column, ev, allowed in chunks_in_threads(evaluate, range(0, total, CHUNK_STATES), workers):
            if solved_q is not None:
                solved_q[rows] = ev.q
            flat["allowed"][rows] = allowed
            for name in names:
                value = getattr(ev, name)
                dtype = np.dtype(np.int8) if name == "saturating_joint" else value.dtype  # −1 … 6
                dtype = pair_dtype if name == "clearance_pair" else dtype
                if name not in stored:
                    lazy[name] = dtype
                    continue
                if name not in flat:
                    flat[name] = np.empty((total,) + value.shape[1:], dtype=dtype)
                if name in ("valid", "reachable"):
                    value = value & (in_column if value.ndim == 1 else in_column[:, None])
                flat[name][rows] = value
            if progress is not None:
                progress(rows.stop, total)
    grid: dict[str, Any] = {name: value.reshape((n_p, n_a, n_b) + value.shape[1:]) for name, value in flat.items()}
    for name, dtype in lazy.items():
        grid[name] = SolvedIndex(task, arrays, params, rotations, name, dtype)
    if unmodelled:
        shape = grid["valid"].shape
        grid["clearance_m"] = np.broadcast_to(np.float64(np.nan), shape)
        grid["clearance_pair"] = np.broadcast_to(np.int64(-1), shape)
    _check_every_pose_feasible(task, grid["valid"], rotations)
    solved = None if solved_q is None else solved_q.reshape((n_p, n_a, n_b, N_BRANCHES, n_joints))
    q = GridJointAngles(task, arrays, params, rotations, solved)
    return SampledGrid(parameter_rad=params, tool_rotation_rad=rotations, q=q, **grid)


def _check_every_pose_feasible(task: Task, valid: np.ndarray, rotations: FloatArray) -> None:
    """Raise :class:`UnreachablePoseError` for the first pose with no valid state (see :mod:`.reach`)."""
    for p, pose in enumerate(task.poses):
        if valid[p].any():
            continue
        message = reach_message(task, pose, rotations)
        field = f"position_m, {pose.orientation_field}"
        raise UnreachablePoseError(message, file=task.source, line=pose.line, pose=pose.name, field=field)


@dataclass(frozen=True)
class PoseLandscape:
    """Best and worst of each index over a pose's valid grid states (NaN when none)."""

    feasible_fraction: float
    lambda_sat: tuple[float, float]  # (worst, best)
    stiffness_n_per_m: tuple[float, float]
    condition_number: tuple[float, float]  # (worst = largest, best = smallest)


def _span(values: FloatArray, larger_is_better: bool) -> tuple[float, float]:
    """(worst, best) of ``values`` ignoring NaN; NaN twice when none is left."""
    picked = values[~np.isnan(values)]
    if picked.size == 0:
        return float("nan"), float("nan")
    lo, hi = float(picked.min()), float(picked.max())
    return (lo, hi) if larger_is_better else (hi, lo)


def landscapes(grid: SampledGrid) -> list[PoseLandscape]:
    """The per-pose landscape ``plan sample`` prints before planning."""
    out = []
    for p in range(grid.shape[0]):
        valid = grid.valid[p]
        out.append(
            PoseLandscape(
                feasible_fraction=float(valid.mean()),
                lambda_sat=_span(grid.lambda_sat[p][valid], True),
                stiffness_n_per_m=_span(grid.stiffness_n_per_m[p][valid], True),
                condition_number=_span(grid.condition_number[p][valid], False),
            )
        )
    return out
