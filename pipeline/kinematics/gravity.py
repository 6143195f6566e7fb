"""Batched gravity torques of an arm carrying a tool.

``gravity_torques`` returns the joint torques (N·m) the motors must produce to hold
the arm and its tool still, ``τ_g = ∂U/∂q`` — the same vector as Pinocchio's
``computeGeneralizedGravity``. Gravity points along −z of the base frame.
"""

from __future__ import annotations

import numpy as np

from pipeline.kinematics.forward import ChainFrames, chain_frames
from pipeline.robots.model import MassSet, SerialArm, Tool
from pipeline.types import FloatArray

STANDARD_GRAVITY_M_S2 = 9.81  # the value Pinocchio's default model uses


def link_masses_and_coms(arm: SerialArm, masses: MassSet, tool: Tool) -> tuple[FloatArray, FloatArray]:
    """Masses (kg, shape ``(n + 1,)``) and centres of mass in their link frames.

    The last row is the tool, its centre of mass expressed in link n's frame (the
    flange is link n's frame shifted by the flange offset along z).
    """
    mass = np.append(np.asarray(masses.mass_kg, dtype=float), tool.mass_kg)
    tool_com = np.asarray(tool.com_m, dtype=float) + np.array([0.0, 0.0, arm.flange_offset_m])
    com = np.vstack([np.asarray(masses.com_m, dtype=float), tool_com])
    return mass, com


def gravity_torques(
    arm: SerialArm,
    masses: MassSet,
    tool: Tool,
    q: FloatArray,
    frames: ChainFrames | None = None,
    gravity_m_s2: float = STANDARD_GRAVITY_M_S2,
) -> FloatArray:
    """Holding torques against gravity, shape ``(..., n)`` (N·m).

    ``τ_j = g · e_z · (z_j × (Σ_{i≥j} m_i c_i − M_j o_j))`` with ``M_j = Σ_{i≥j} m_i``,
    summed over the links beyond joint j and the tool.
    """
    frames = chain_frames(arm, q) if frames is None else frames
    mass, com_local = link_masses_and_coms(arm, masses, tool)
    n = arm.n_joints
    rot, pos = frames.rotations, frames.positions
    # World centres of mass of links 1..n, the tool riding on link n.
    com_world = pos + np.einsum("...ij,...j->...i", rot, com_local[:n])
    tool_world = pos[..., -1, :] + rot[..., -1, :, :] @ com_local[n]
    weighted = com_world * mass[:n, None]
    weighted[..., -1, :] += tool_world * mass[n]
    suffix_moment = np.flip(np.cumsum(np.flip(weighted, axis=-2), axis=-2), axis=-2)
    suffix_mass = np.flip(np.cumsum(np.flip(mass[:n]))) + mass[n]
    lever = suffix_moment - suffix_mass[:, None] * pos
    axes = frames.axes
    # z-component of z_j × lever_j
    torque_z = axes[..., 0] * lever[..., 1] - axes[..., 1] * lever[..., 0]
    out: FloatArray = gravity_m_s2 * torque_z
    return out


def gravity_torque_bound(
    arm: SerialArm, masses: MassSet, tool: Tool, gravity_m_s2: float = STANDARD_GRAVITY_M_S2
) -> FloatArray:
    """An upper bound of ``|τ_g,j|`` (N·m) over every configuration, shape ``(n,)``.

    From :func:`gravity_torques`, ``|τ_j| ≤ g |L_j| ≤ g Σ_{i≥j} m_i |c_i − o_j|`` (``z_j`` and
    ``e_z`` are unit vectors). Each joint origin sits at a fixed distance from the one
    before (``o_l = o_{l−1} + R_{l−1} t_l``, ``t_l`` the joint's origin translation), and each
    centre of mass at a fixed distance from its link's origin, so ``|c_i − o_j| ≤ Σ_{j<l≤i}
    |t_l| + |c_i^{local}|`` whatever the angles; the tool rides on link n.
    """
    mass, com_local = link_masses_and_coms(arm, masses, tool)
    n = arm.n_joints
    step = np.linalg.norm(arm.origin_translations(), axis=1)  # |t_l|
    reach = np.linalg.norm(com_local, axis=1)  # |c_i^{local}|, the tool's last
    out = np.empty(n)
    for j in range(n):
        # Distance bound from o_j to link i's origin, i = j … n − 1, then to each centre of mass.
        to_origin = np.concatenate([[0.0], np.cumsum(step[j + 1 :])])
        links = mass[j:n] * (to_origin + reach[j:n])
        out[j] = gravity_m_s2 * (links.sum() + mass[n] * (to_origin[-1] + reach[n]))
    return out
