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
    exact zeros (the iiwa's origins are signed axis permutations), working on one
    contiguous array per matrix entry; the entries equal those of the plain matrix
    products bit for bit whenever the fixed entries are 0 or ±1 (tested).
    """
    q = np.asarray(q, dtype=float)
    n = arm.n_joints
    if q.shape[-1:] != (n,):
        raise ValueError(f"q must have shape (..., {n}), got {q.shape}")
    lead = q.shape[:-1]
    count = math.prod(lead)
    cos_q, sin_q = np.cos(q).reshape(count, n), np.sin(q).reshape(count, n)
    rotations = np.empty((count, n, 3, 3))
    positions = np.empty((count, n, 3))
    origin_rot, origin_pos = arm.origin_rotations(), arm.origin_translations()
    rot_block, pos_block = np.empty((n, 3, 3, _FRAME_BLOCK)), np.empty((n, 3, _FRAME_BLOCK))
    for start in range(0, count, _FRAME_BLOCK):
        stop = min(count, start + _FRAME_BLOCK)
        size = stop - start
        rot_b, pos_b = rot_block[..., :size], pos_block[..., :size]
        c_b, s_b = np.ascontiguousarray(cos_q[start:stop].T), np.ascontiguousarray(sin_q[start:stop].T)
        _frames_block(origin_rot, origin_pos, c_b, s_b, rot_b, pos_b)
        rotations[start:stop] = np.moveaxis(rot_b, -1, 0)
        positions[start:stop] = np.moveaxis(pos_b, -1, 0)
    return ChainFrames(rotations=rotations.reshape(lead + (n, 3, 3)), positions=positions.reshape(lead + (n, 3)))


# Configurations per block of chain_frames: one row of every entry stays in cache.
_FRAME_BLOCK = 2048


def _frames_block(
    origin_rot: FloatArray,
    origin_pos: FloatArray,
    cos_q: FloatArray,
    sin_q: FloatArray,
    rot_out: FloatArray,
    pos_out: FloatArray,
) -> None:
    """Link frames of one block: ``cos_q, sin_q (n, m)`` → ``rot_out (n, 3, 3, m)``, ``pos_out (n, 3, m)``."""
    # Entry (r, c) of the current link rotation and position, as arrays or exact scalars.
    rot: list[list[FloatArray | float]] = [[float(r == c) for c in range(3)] for r in range(3)]
    pos: list[FloatArray | float] = [0.0, 0.0, 0.0]
    scratch = np.empty_like(cos_q[0])
    for i in range(origin_rot.shape[0]):
        for r in range(3):
            pos_out[i, r] = pos[r] + _row_product(rot[r], origin_pos[i])
        fixed = [[_row_product(rot[r], origin_rot[i][:, c]) for c in range(3)] for r in range(3)]
        c, s = cos_q[i], sin_q[i]
        for r in range(3):
            x, y = rot_out[i, r, 0], rot_out[i, r, 1]
            np.multiply(fixed[r][0], c, out=x)
            x += np.multiply(fixed[r][1], s, out=scratch)
            np.multiply(fixed[r][1], c, out=y)
            y -= np.multiply(fixed[r][0], s, out=scratch)
            rot_out[i, r, 2] = fixed[r][2]
        rot = [[rot_out[i, r, k] for k in range(3)] for r in range(3)]
        pos = [pos_out[i, r] for r in range(3)]


def _row_product(row: list[FloatArray | float], column: FloatArray) -> FloatArray | float:
    """``Σ_k row[k] column[k]`` over the non-zero ``column[k]``, in k order, plus 0.0.

    The leading 0.0 is the accumulator a matrix product starts from: it turns a −0.0
    into 0.0 exactly as the product does.
    """
    total: FloatArray | float = 0.0
    for k in range(3):
        if column[k] != 0.0:
            total = total + row[k] * column[k]
    return total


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
    frames = chain_frames(arm, q) if frames is None else frames
    p_tcp = tcp_poses(arm, tool, q, frames)[..., :3, 3]
    axes = frames.axes
    lever = p_tcp[..., None, :] - frames.positions
    linear = np.cross(axes, lever)
    jac = np.empty(axes.shape[:-2] + (6, arm.n_joints))
    jac[..., :3, :] = np.swapaxes(linear, -1, -2)
    jac[..., 3:, :] = np.swapaxes(axes, -1, -2)
    return jac
