"""Batched forward kinematics and geometric Jacobians of a serial arm.

All functions take joint angles ``q`` of shape ``(..., n)`` (rad, controller
convention) and return arrays with the same leading shape. Poses and Jacobians are
expressed in the robot's base frame; Jacobians are ``[linear; angular]`` (rows
``v_x, v_y, v_z, ω_x, ω_y, ω_z``) of the TCP, i.e. Pinocchio's
``LOCAL_WORLD_ALIGNED`` convention.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipeline.geometry import homogeneous
from pipeline.robots.model import SerialArm, Tool
from pipeline.types import FloatArray


@dataclass(frozen=True)
class ChainFrames:
    """World frames of links 1..n after their joint rotations.

    ``rotations`` has shape ``(..., n, 3, 3)``, ``positions`` ``(..., n, 3)`` (m);
    the joint axis of joint i is ``rotations[..., i, :, 2]`` and its origin
    ``positions[..., i, :]``.
    """

    rotations: FloatArray
    positions: FloatArray

    @property
    def axes(self) -> FloatArray:
        """Joint axes (unit vectors, base frame), shape ``(..., n, 3)``."""
        return self.rotations[..., :, 2]


def chain_frames(arm: SerialArm, q: FloatArray) -> ChainFrames:
    """Compute the world frame of every link for configurations ``q[..., n]``.

    The products with the fixed joint-origin rotations and translations skip their
    exact zeros (the iiwa's origins are signed axis permutations), one configuration
    at a time in a compiled kernel (:mod:`pipeline.kinematics.frame_kernels`); the
    entries equal those of the plain matrix products bit for bit whenever the fixed
    entries are 0 or ±1 (tested).
    """
    from pipeline.kinematics.frame_kernels import link_frames  # loads numba on first use

    q = np.asarray(q, dtype=float)
    n = arm.n_joints
    if q.shape[-1:] != (n,):
        raise ValueError(f"q must have shape (..., {n}), got {q.shape}")
    lead = q.shape[:-1]
    count = math.prod(lead)
    cos_q, sin_q = np.cos(q).reshape(count, n), np.sin(q).reshape(count, n)
    rotations = np.empty((count, n, 3, 3))
    positions = np.empty((count, n, 3))
    link_frames(arm.origin_rotations(), arm.origin_translations(), cos_q, sin_q, rotations, positions)
    return ChainFrames(rotations=rotations.reshape(lead + (n, 3, 3)), positions=positions.reshape(lead + (n, 3)))


def flange_poses(arm: SerialArm, q: FloatArray, frames: ChainFrames | None = None) -> FloatArray:
    """Flange poses in the base frame, shape ``(..., 4, 4)``."""
    frames = chain_frames(arm, q) if frames is None else frames
    rot = frames.rotations[..., -1, :, :]
    pos = frames.positions[..., -1, :] + rot[..., :, 2] * arm.flange_offset_m
    return homogeneous(rot, pos)


def tcp_poses(arm: SerialArm, tool: Tool, q: FloatArray, frames: ChainFrames | None = None) -> FloatArray:
    """TCP poses in the base frame, shape ``(..., 4, 4)``."""
    return flange_poses(arm, q, frames) @ tool.tcp_matrix


def tcp_jacobians(arm: SerialArm, tool: Tool, q: FloatArray, frames: ChainFrames | None = None) -> FloatArray:
    """Geometric Jacobians of the TCP, base frame, shape ``(..., 6, n)``.

    Column i is ``[z_i × (p_tcp − o_i); z_i]`` for revolute joint i with axis ``z_i``
    through ``o_i``.
    """
    from pipeline.kinematics.frame_kernels import jacobian_columns  # loads numba on first use

    frames = chain_frames(arm, q) if frames is None else frames
    n = arm.n_joints
    lead = frames.positions.shape[:-2]
    p_tcp = tcp_poses(arm, tool, q, frames)[..., :3, 3]
    jac = np.empty((math.prod(lead), 6, n))
    jacobian_columns(
        np.ascontiguousarray(frames.rotations).reshape(-1, n, 3, 3),
        np.ascontiguousarray(frames.positions).reshape(-1, n, 3),
        np.ascontiguousarray(p_tcp).reshape(-1, 3),
        jac,
    )
    return jac.reshape(lead + (6, n))
