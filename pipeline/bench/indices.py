"""Benchmark ``indices``: IK, gravity and every task index per configuration.

Workload: seeded random flange poses of the iiwa 14 (forward kinematics of uniform
configurations within the joint limits, so every pose is reachable), each solved
at a grid of swivel angles β for all 8 branches, carrying a 5 kg drilling tool
that pushes 200 N along its TCP z axis (seed 001 Fig. 6). For every configuration:
gravity torques, λ_sat and the saturating joint, ``C_x`` with the axis stiffness,
the stiffness along the TCP z axis, the deflection, the condition number and the
manipulability.

Ours: one batched IK call per chunk of poses, then the indices of the 8 branches
from branch 0's frames (:mod:`pipeline.kinematics.branches`: the branches' Jacobians
differ by column signs, their gravity follows from one matrix product), chunked so
the traced peak memory stays bounded. Baseline: the same work one configuration
at a time — the IK one pose and one β at a time (8 solutions per call), Pinocchio
for forward kinematics, the Jacobian and gravity, numpy for the indices — timed
on a few thousand configurations in the same process. Both are checked against
each other on the baseline's configurations (``max_rel_diff``).

Benchmark ``condition_number``: κ of TCP Jacobians at seeded uniform configurations, the
compiled extreme eigenvalues of ``J Jᵀ`` (:mod:`pipeline.indices.gram_kernels`) against
numpy's batched ``eigvalsh`` (:func:`pipeline.indices.conditioning`), with their errors
from the SVD's κ in units of ``ε κ²``.

Both run with numpy's OpenBLAS held to one thread (:func:`single_blas_thread`);
ours is also timed with BLAS's default threads (``per_second_default_blas_threads``).
Timing runs without :mod:`tracemalloc`, which slows numpy's allocations several-fold;
the peak memory is traced on two chunks, all chunks being the same size.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pipeline.bench import BenchResult, benchmark, measure, single_blas_thread
from pipeline.indices import (
    DEFAULT_ZERO_TOLERANCE,
    GRAM_CONDITION_LIMIT,
    axis_stiffness,
    cartesian_compliance,
    condition_number,
    conditioning,
    deflection,
    directional_stiffness,
    force_capacity_from_torques,
    joint_torques_per_wrench,
    wrench_in_base,
)
from pipeline.kinematics.branches import (
    N_BRANCHES,
    BranchSigns,
    branch_gravity_torques,
    branch_signs,
    flip,
)
from pipeline.kinematics.forward import chain_frames, flange_poses, tcp_jacobians
from pipeline.kinematics.ik_srs import ik_swivel
from pipeline.robots import MassSet, SerialArm, Tool, get_robot
from pipeline.robots.model import tcp_from_offset_tilt
from pipeline.robots.reference import pinocchio_arm
from pipeline.types import BoolArray, FloatArray

SEED = 2017
CHUNK_CONFIGURATIONS = 16_384
# seed 001 Fig. 6: 5 kg end-effector, tool pushes 200 N along its z axis (TCP frame).
TOOL = Tool(
    name="drill-5kg",
    mass_kg=5.0,
    com_m=(0.0, 0.02, 0.08),
    tcp=tcp_from_offset_tilt(0.04, math.radians(20.0), 0.2),
    inertia_kgm2=(0.02, 0.02, 0.01),
)
WRENCH_TCP = np.array([0.0, 0.0, 200.0, 0.0, 0.0, 0.0])
# (poses, β values): 2,500 × 50 × 8 = 1,000,000 configurations; baseline 40 × 10 × 8.
FULL_SIZE = (2_500, 50)
FULL_BASELINE = (40, 10)
QUICK_SIZE = (40, 25)
QUICK_BASELINE = (8, 5)
INDEX_NAMES = (
    "lambda_sat",
    "saturating_joint",
    "tau_gravity",
    "k_trans",
    "k_rot",
    "k_eta",
    "deflection",
    "condition_number",
    "manipulability",
)


@dataclass(frozen=True)
class Workload:
    """Flange targets ``(P, 4, 4)``, TCP rotations ``(P, 3, 3)``, base-frame wrenches
    ``(P, 6)``, stiffness directions ``(P, 3)`` and the swivel grid ``(B,)`` (rad)."""

    flange: FloatArray
    tcp_rotation: FloatArray
    wrench: FloatArray
    eta: FloatArray
    beta: FloatArray

    @property
    def configurations(self) -> int:
        """Configurations evaluated: poses × β values × branches."""
        return int(self.flange.shape[0] * self.beta.size * N_BRANCHES)


def make_workload(arm: SerialArm, n_poses: int, n_beta: int, seed: int) -> Workload:
    """Seeded reachable poses and a uniform β grid over [0, 2π)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.0, 1.0, (n_poses, 7)) * np.asarray(arm.q_max_rad)
    flange = flange_poses(arm, q)
    tcp_rotation = (flange @ TOOL.tcp_matrix)[:, :3, :3]
    return Workload(
        flange=flange,
        tcp_rotation=tcp_rotation,
        wrench=wrench_in_base(tcp_rotation, WRENCH_TCP, "tcp"),
        eta=tcp_rotation[:, :, 2].copy(),
        beta=np.linspace(0.0, 2.0 * math.pi, n_beta, endpoint=False),
    )


def evaluate_batched(
    arm: SerialArm, masses: MassSet, signs: BranchSigns, work: Workload
) -> tuple[dict[str, FloatArray], BoolArray]:
    """Every index of every configuration of ``work``, shapes ``(P, B, 8, ...)``, and ``valid``.

    Indices shared by the branches (stiffness, conditioning) are computed once per
    (pose, β) and broadcast over the branches (read them where ``valid``); λ_sat and
    gravity hold NaN (the joint −1) outside the joint limits.
    """
    sol = ik_swivel(arm, work.flange[:, None], work.beta[None, :])
    # Branch 0's frames serve all eight: take it back from the first valid branch
    # (the IK leaves NaN where a branch leaves the joint limits).
    first = np.argmax(sol.valid, axis=-1)
    any_valid = np.any(sol.valid, axis=-1)
    chosen = np.take_along_axis(sol.q, first[..., None, None], axis=-2)[..., 0, :]
    q_ref = flip(np.where(any_valid[..., None], chosen, 0.0), first)
    frames = chain_frames(arm, q_ref)
    jac = tcp_jacobians(arm, TOOL, q_ref, frames)
    tau_g = branch_gravity_torques(arm, masses, TOOL, frames, signs)
    wrench = work.wrench[:, None, :]
    tau_w = joint_torques_per_wrench(jac, wrench)[..., None, :] * signs.joint_axes
    tau_max = np.asarray(arm.tau_max_nm)
    capacity = force_capacity_from_torques(tau_w, tau_g, -tau_max, tau_max)
    compliance = cartesian_compliance(jac, np.asarray(arm.joint_stiffness_nm_per_rad))
    k_trans, k_rot = axis_stiffness(compliance)
    cond = conditioning(jac)
    nan = np.where(sol.valid, 1.0, np.nan)

    def per_branch(shared: FloatArray) -> FloatArray:
        return np.broadcast_to(shared[:, :, None], shared.shape[:2] + (N_BRANCHES,) + shared.shape[2:])

    out = {
        "lambda_sat": capacity.lambda_sat * nan,
        "saturating_joint": np.where(sol.valid, capacity.saturating_joint, -1),
        "tau_gravity": tau_g * nan[..., None],
        "k_trans": per_branch(k_trans),
        "k_rot": per_branch(k_rot),
        "k_eta": per_branch(directional_stiffness(compliance, work.eta[:, None, :])),
        "deflection": per_branch(deflection(compliance, wrench)),
        "condition_number": per_branch(cond.condition_number),
        "manipulability": per_branch(cond.manipulability),
    }
    return out, sol.valid


def evaluate_loop(arm: SerialArm, masses: MassSet, work: Workload) -> tuple[dict[str, FloatArray], float]:
    """The same indices one configuration at a time: Pinocchio FK, Jacobian, gravity; numpy indices.

    Also returns the seconds spent in the IK calls (one per pose and β).
    """
    ref = pinocchio_arm(arm, TOOL, masses)
    model, data, frame = ref.model, ref.model.createData(), ref.tcp_frame
    tau_max = np.asarray(arm.tau_max_nm)
    compliance_q = np.diag(1.0 / np.asarray(arm.joint_stiffness_nm_per_rad))
    n_p, n_b = work.flange.shape[0], work.beta.size
    out = {
        "lambda_sat": np.full((n_p, n_b, N_BRANCHES), np.nan),
        "saturating_joint": np.full((n_p, n_b, N_BRANCHES), -1),
        "tau_gravity": np.full((n_p, n_b, N_BRANCHES, 7), np.nan),
        "k_trans": np.full((n_p, n_b, N_BRANCHES, 3), np.nan),
        "k_rot": np.full((n_p, n_b, N_BRANCHES, 3), np.nan),
        "k_eta": np.full((n_p, n_b, N_BRANCHES), np.nan),
        "deflection": np.full((n_p, n_b, N_BRANCHES, 6), np.nan),
        "condition_number": np.full((n_p, n_b, N_BRANCHES), np.nan),
        "manipulability": np.full((n_p, n_b, N_BRANCHES), np.nan),
    }
    ik_seconds = 0.0
    for p in range(n_p):
        for b in range(n_b):
            start = time.perf_counter()
            sol = ik_swivel(arm, work.flange[p], work.beta[b])
            ik_seconds += time.perf_counter() - start
            for k in range(N_BRANCHES):
                q = sol.q[k]
                if not np.all(np.isfinite(q)):
                    continue
                pin.framesForwardKinematics(model, data, q)
                rot = data.oMf[frame].rotation
                wrench = np.concatenate([rot @ WRENCH_TCP[:3], rot @ WRENCH_TCP[3:]])
                eta = rot[:, 2]
                jac = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
                tau_g = pin.computeGeneralizedGravity(model, data, q)
                tau_w = jac.T @ wrench
                limit = np.where(tau_w > 0, tau_max, -tau_max)
                lam = np.full(7, np.inf)
                loaded = np.abs(tau_w) > DEFAULT_ZERO_TOLERANCE * tau_max
                lam[loaded] = (limit[loaded] - tau_g[loaded]) / tau_w[loaded]
                lam[(tau_g > tau_max) | (tau_g < -tau_max)] = 0.0
                compliance = jac @ compliance_q @ jac.T
                sigma = np.linalg.svd(jac, compute_uv=False)
                diagonal = np.diag(compliance)
                out["lambda_sat"][p, b, k] = lam.min()
                out["saturating_joint"][p, b, k] = int(np.argmin(lam))
                out["tau_gravity"][p, b, k] = tau_g
                out["k_trans"][p, b, k] = 1.0 / diagonal[:3]
                out["k_rot"][p, b, k] = 1.0 / diagonal[3:]
                out["k_eta"][p, b, k] = 1.0 / (eta @ compliance[:3, :3] @ eta)
                out["deflection"][p, b, k] = -compliance @ wrench
                out["condition_number"][p, b, k] = sigma[0] / sigma[-1]
                out["manipulability"][p, b, k] = np.prod(sigma)
    return out, ik_seconds


def max_relative_difference(ours: dict[str, FloatArray], valid: BoolArray, loop: dict[str, FloatArray]) -> float:
    """Largest relative difference between the two versions over the valid configurations.

    Relative to each value, except for vectors with mixed-size components (gravity,
    deflection), relative to the largest component; ``inf`` when the loop found a
    different set of configurations.
    """
    if not np.array_equal(valid, np.isfinite(loop["lambda_sat"])):
        return math.inf
    worst = 0.0
    for name in INDEX_NAMES:
        a, b = np.asarray(ours[name], dtype=float)[valid], np.asarray(loop[name], dtype=float)[valid]
        scale = np.max(np.abs(b)) if name in ("tau_gravity", "deflection") else np.abs(b)
        worst = max(worst, float(np.max(np.abs(a - b) / np.maximum(scale, 1e-300), initial=0.0)))
    return worst


def _run_batched(arm: SerialArm, masses: MassSet, signs: BranchSigns, chunks: list[Workload]) -> tuple[int, float]:
    """Evaluate every chunk; returns the number of valid configurations and the best λ_sat."""
    valid_count = 0
    best_lambda = 0.0
    for chunk in chunks:
        out, valid = evaluate_batched(arm, masses, signs, chunk)
        valid_count += int(valid.sum())
        best_lambda = max(best_lambda, float(np.nanmax(out["lambda_sat"], initial=0.0)))
    return valid_count, best_lambda


def _chunks(work: Workload, chunk_configurations: int) -> list[Workload]:
    per_pose = work.beta.size * N_BRANCHES
    step = max(1, chunk_configurations // per_pose)
    return [
        Workload(
            flange=work.flange[s : s + step],
            tcp_rotation=work.tcp_rotation[s : s + step],
            wrench=work.wrench[s : s + step],
            eta=work.eta[s : s + step],
            beta=work.beta,
        )
        for s in range(0, work.flange.shape[0], step)
    ]


@benchmark("indices")
def bench_indices(quick: bool) -> BenchResult:
    """Configurations per second for IK + gravity + every index, against a one-at-a-time loop."""
    arm = get_robot("iiwa14")
    masses = arm.mass_set()
    signs = branch_signs(arm)
    n_poses, n_beta = QUICK_SIZE if quick else FULL_SIZE
    work = make_workload(arm, n_poses, n_beta, SEED)
    chunks = _chunks(work, CHUNK_CONFIGURATIONS)
    # Timed without tracing (tracemalloc slows numpy's allocations several-fold), once
    # with BLAS on one thread (the figure) and once with its default threads ...
    with single_blas_thread() as pinned, measure(trace_memory=False) as ours:
        valid_count, best_lambda = _run_batched(arm, masses, signs, chunks)
    with measure(trace_memory=False) as threaded:
        _run_batched(arm, masses, signs, chunks)
    # ... and traced on two chunks: every chunk has the same size, so this is the peak.
    with measure() as memory:
        _run_batched(arm, masses, signs, chunks[:2])
    base_poses, base_beta = QUICK_BASELINE if quick else FULL_BASELINE
    small = make_workload(arm, base_poses, base_beta, SEED + 1)
    with single_blas_thread():
        start = time.perf_counter()
        loop, loop_ik_seconds = evaluate_loop(arm, masses, small)
        loop_seconds = time.perf_counter() - start
    check, check_valid = evaluate_batched(arm, masses, signs, small)
    return BenchResult(
        name="indices",
        unit="configurations",
        per_second=work.configurations / ours.seconds,
        baseline_per_second=small.configurations / loop_seconds,
        peak_mib=memory.peak_mib,
        description=(
            "iiwa 14, 5 kg drill pushing 200 N: swivel IK (8 branches) + gravity + λ_sat, C_x, "
            "axis and directional stiffness, deflection, condition number, manipulability"
        ),
        extra={
            "configurations": work.configurations,
            "seconds": ours.seconds,
            "blas_single_thread": pinned,
            "per_second_default_blas_threads": work.configurations / threaded.seconds,
            "baseline_configurations": small.configurations,
            "valid_fraction": valid_count / work.configurations,
            "best_lambda_sat": best_lambda,
            "baseline_ik_share": loop_ik_seconds / loop_seconds,
            "max_rel_diff": max_relative_difference(check, check_valid, loop),
        },
    )


# Jacobians of the condition-number benchmark (full and quick).
CONDITION_FULL = 200_000
CONDITION_QUICK = 5_000


@benchmark("condition_number")
def bench_condition_number(quick: bool) -> BenchResult:
    """Condition numbers per second: the compiled extreme eigenvalues of J Jᵀ against LAPACK's batched eigvalsh."""
    arm = get_robot("iiwa14")
    count = CONDITION_QUICK if quick else CONDITION_FULL
    rng = np.random.default_rng(SEED + 2)
    q = rng.uniform(-1.0, 1.0, (count, 7)) * np.asarray(arm.q_max_rad)
    jac = tcp_jacobians(arm, TOOL, q)
    condition_number(jac[:10])  # loads the compiled kernel
    with single_blas_thread(), measure() as ours:
        kappa = condition_number(jac)
    with single_blas_thread():
        start = time.perf_counter()
        lapack = conditioning(jac).condition_number
        baseline_seconds = time.perf_counter() - start
    sigma = np.linalg.svd(jac, compute_uv=False)
    exact = sigma[:, 0] / sigma[:, -1]
    gram = exact <= GRAM_CONDITION_LIMIT
    eps = float(np.finfo(float).eps)

    def error(values: FloatArray) -> float:
        return float(np.max(np.abs(values - exact)[gram] / (eps * exact[gram] ** 3)))

    return BenchResult(
        name="condition_number",
        unit="Jacobians",
        per_second=count / ours.seconds,
        baseline_per_second=count / baseline_seconds,
        peak_mib=ours.peak_mib,
        description=(
            "κ = σ_max/σ_min of iiwa 14 TCP Jacobians at uniform configurations within the limits: Householder "
            "tridiagonalisation and QL (numba) against numpy's batched eigvalsh, both with the SVD beyond κ = 1000"
        ),
        extra={
            "jacobians": count,
            "seconds": ours.seconds,
            "baseline_seconds": baseline_seconds,
            "max_rel_diff_lapack_kappa_le_50": float(np.max(np.abs(kappa - lapack)[exact <= 50] / lapack[exact <= 50])),
            "max_rel_err_over_eps_kappa2": error(kappa),
            "lapack_max_rel_err_over_eps_kappa2": error(lapack),
        },
    )
