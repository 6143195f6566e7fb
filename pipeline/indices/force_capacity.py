"""Force capacity index λ_sat (seed ``001`` §III-B, Busson & Béarée 2018).

The motors hold the arm against gravity and make the tool apply ``λ w`` to the
environment: ``τ(λ) = τ_g + λ Jᵀ w`` (N·m). λ_sat is the largest ``λ ≥ 0`` for which
every joint stays within ``τ_min ≤ τ ≤ τ_max``; per joint (the paper's λ_i)

    λ_i = (τ_max,i − τ_g,i) / τ_w,i   if τ_w,i > 0
    λ_i = (τ_min,i − τ_g,i) / τ_w,i   if τ_w,i < 0
    λ_i = +∞                          if τ_w,i = 0

with ``τ_w = Jᵀ w``, and ``λ_sat = min_i λ_i``. The wrench may have any dimension m
(6 for a spatial wrench, 3 for a pure force, 2 for a planar force) with a Jacobian
of shape ``(..., m, n)`` mapping joint rates to the matching task velocities.

Exact zero: ``τ_w,i`` counts as zero when ``|τ_w,i| ≤ ε · max(|τ_min,i|, |τ_max,i|)``,
``ε = zero_tolerance`` (default ``1e-12``): a joint whose torque changes by at most
ε times its limit per unit of λ counts as unloaded, ``λ_i = +∞`` (a multiple of
order ``1/ε = 1e12`` would be needed to move it by its own limit). The round-off of
``Jᵀ w`` (about ``1e-16 · |J| |w|``) stays below this threshold for any wrench below
about 1e4 times the torque limits per metre of lever, and a real load of physical
size stays far above it, so the threshold catches exact structural zeros (a joint
axis through the line of a force) and nothing else.

Gravity alone: when ``τ_g`` already lies outside the limits of some joint (strictly),
no λ ≥ 0 is feasible; that joint's λ_i is 0, λ_sat is 0 and ``gravity_infeasible``
says so. A joint exactly on its limit under gravity is feasible at λ = 0 and has
λ_i = 0 only when the wrench pushes it outwards.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.types import BoolArray, FloatArray, IntArray

DEFAULT_ZERO_TOLERANCE = 1e-12


@dataclass(frozen=True)
class ForceCapacity:
    """Force capacity of configurations with leading shape ``S`` and n joints.

    ``lambda_sat[S]``: the largest multiple of the wrench no joint saturates below
    (dimensionless, ``+inf`` when unloaded, 0 when gravity alone is infeasible).
    ``saturating_joint[S]``: 0-based index of the first joint to saturate (the
    lowest index among ties), −1 when λ_sat is ``+inf``.
    ``lambda_joint[S, n]``: the per-joint λ_i (``+inf`` where ``τ_w,i`` is zero, 0 where
    gravity alone puts the joint outside its limits).
    ``gravity_infeasible[S]``: gravity alone puts some joint outside its limits.
    ``unloaded[S]``: the wrench loads no joint (every ``τ_w,i`` is zero).
    ``tau_wrench[S, n]``: ``Jᵀ w`` (N·m), the torque per unit of λ.
    """

    lambda_sat: FloatArray
    saturating_joint: IntArray
    lambda_joint: FloatArray
    gravity_infeasible: BoolArray
    unloaded: BoolArray
    tau_wrench: FloatArray


def joint_torques_per_wrench(jacobian: FloatArray, wrench: FloatArray) -> FloatArray:
    """``τ_w = Jᵀ w``: torques (N·m) the wrench ``w[..., m]`` costs, shape ``(..., n)``."""
    jacobian = np.asarray(jacobian, dtype=float)
    wrench = np.asarray(wrench, dtype=float)
    if jacobian.ndim < 2 or wrench.shape[-1:] != jacobian.shape[-2:-1]:
        raise ValueError(f"wrench of shape {wrench.shape} does not match a Jacobian of shape {jacobian.shape}")
    out: FloatArray = np.matmul(wrench[..., None, :], jacobian)[..., 0, :]
    return out


def force_capacity(
    jacobian: FloatArray,
    tau_gravity: FloatArray,
    tau_min: FloatArray,
    tau_max: FloatArray,
    wrench_base: FloatArray,
    zero_tolerance: float = DEFAULT_ZERO_TOLERANCE,
) -> ForceCapacity:
    """λ_sat of the wrench ``wrench_base[..., m]`` for Jacobians ``jacobian[..., m, n]``.

    ``tau_gravity[..., n]`` are the holding torques against gravity (N·m, the sign of
    :func:`pipeline.kinematics.gravity.gravity_torques`), ``tau_min``/``tau_max`` the joint torque
    limits (N·m, shape ``(n,)``, ``tau_min ≤ tau_max``). The wrench is the one the tool
    applies to the environment, in the frame and at the point of the Jacobian's
    rows (base frame at the TCP for :func:`pipeline.kinematics.forward.tcp_jacobians`).
    Leading shapes broadcast.
    """
    tau_w = joint_torques_per_wrench(jacobian, wrench_base)
    return force_capacity_from_torques(tau_w, tau_gravity, tau_min, tau_max, zero_tolerance)


def gravity_outside_limits(tau_gravity: FloatArray, tau_min: FloatArray, tau_max: FloatArray) -> BoolArray:
    """Whether gravity alone takes a joint outside its limits: ``tau_gravity[..., n]`` (N·m) against
    ``tau_min``/``tau_max`` ``(n,)``, shape ``(...)``; :func:`force_capacity`'s ``gravity_infeasible``
    without the wrench."""
    from pipeline.indices.capacity_kernels import outside_limits  # loads numba on first use

    tau_g = np.asarray(tau_gravity, dtype=float)
    n = tau_g.shape[-1]
    rows = np.ascontiguousarray(tau_g).reshape(-1, n)
    outside = np.empty(rows.shape[0], dtype=bool)
    outside_limits(rows, np.asarray(tau_min, dtype=float), np.asarray(tau_max, dtype=float), outside)
    out: BoolArray = outside.reshape(tau_g.shape[:-1])
    return out


def force_capacity_from_torques(
    tau_wrench: FloatArray,
    tau_gravity: FloatArray,
    tau_min: FloatArray,
    tau_max: FloatArray,
    zero_tolerance: float = DEFAULT_ZERO_TOLERANCE,
) -> ForceCapacity:
    """λ_sat from ``τ_w = Jᵀ w`` (N·m, ``(..., n)``) directly; see :func:`force_capacity`.

    Useful when ``τ_w`` is shared between configurations (IK branches whose Jacobian
    columns differ only in sign).
    """
    tau_w = np.asarray(tau_wrench, dtype=float)
    tau_g = np.asarray(tau_gravity, dtype=float)
    low = np.asarray(tau_min, dtype=float)
    high = np.asarray(tau_max, dtype=float)
    n = tau_w.shape[-1]
    if low.shape != (n,) or high.shape != (n,) or tau_g.shape[-1:] != (n,):
        raise ValueError(
            f"tau_min {low.shape}, tau_max {high.shape} and tau_gravity {tau_g.shape} must have {n} joints like Jᵀw"
        )
    if np.any(low > high):
        raise ValueError(f"tau_min {low} exceeds tau_max {high}")
    if not zero_tolerance >= 0.0:
        raise ValueError(f"zero_tolerance must be non-negative, got {zero_tolerance}")
    from pipeline.indices.capacity_kernels import capacity_rows  # loads numba on first use

    lead = np.broadcast_shapes(tau_w.shape, tau_g.shape)[:-1]
    rows_w = np.ascontiguousarray(np.broadcast_to(tau_w, lead + (n,))).reshape(-1, n)
    rows_g = np.ascontiguousarray(np.broadcast_to(tau_g, lead + (n,))).reshape(-1, n)
    count = rows_w.shape[0]
    lam, lam_sat = np.empty((count, n)), np.empty(count)
    joint = np.empty(count, dtype=np.int64)
    outside, unloaded = np.empty(count, dtype=bool), np.empty(count, dtype=bool)
    zero_limit = zero_tolerance * np.maximum(np.abs(low), np.abs(high))
    capacity_rows(rows_w, rows_g, low, high, zero_limit, lam, lam_sat, joint, outside, unloaded)
    return ForceCapacity(
        lambda_sat=lam_sat.reshape(lead),
        saturating_joint=joint.reshape(lead),
        lambda_joint=lam.reshape(lead + (n,)),
        gravity_infeasible=outside.reshape(lead),
        unloaded=unloaded.reshape(lead),
        tau_wrench=rows_w.reshape(lead + (n,)),
    )
