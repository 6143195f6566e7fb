"""The compiled passes of the branch gravity torques against their numpy formulation, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.kinematics.branches import N_BRANCHES, BranchSigns, branch_gravity_torques, branch_signs
from pipeline.kinematics.forward import ChainFrames, chain_frames
from pipeline.kinematics.gravity import link_masses_and_coms
from pipeline.robots import SerialArm, Tool
from pipeline.robots.model import MassSet
from tests.indices.pinocchio_reference import ARM, MASSES, TOOL


def numpy_branch_gravity(
    arm: SerialArm, masses: MassSet, tool: Tool, frames: ChainFrames, signs: BranchSigns, flips: tuple[int, ...]
) -> np.ndarray:
    """The lever-sum product with its operands and its result handled as whole numpy arrays."""
    mass, com = link_masses_and_coms(arm, masses, tool)
    n = arm.n_joints
    link_mass = mass[:n].copy()
    link_mass[-1] += mass[n]
    moment = mass[:n, None] * com[:n]
    moment[-1] += mass[n] * com[n]
    rot, pos = frames.rotations, frames.positions
    lead = pos.shape[:-2]
    lower = np.tril(np.ones((n, n)))
    picked = list(flips)
    count = len(picked)
    rotation_part = (signs.link_axes[picked] * moment)[:, :, :, None] * lower[None, :, None, :]
    rotation_part = np.moveaxis(rotation_part, 0, 2).reshape(3 * n, count * n)
    position_part = link_mass[:, None] * lower - np.diag(lower.T @ link_mass)
    table = np.vstack([rotation_part, np.tile(position_part, (1, count))])
    rows = np.concatenate(
        [np.swapaxes(rot[..., :2, :], -3, -2).reshape(lead + (2, 3 * n)), np.swapaxes(pos[..., :2], -1, -2)],
        axis=-1,
    )
    lever = (rows.reshape(-1, 4 * n) @ table).reshape(lead + (2, count, n))
    axis_x = np.ascontiguousarray(rot[..., :, 0, 2])[..., None, :]
    axis_y = np.ascontiguousarray(rot[..., :, 1, 2])[..., None, :]
    torque_z = axis_x * lever[..., 1, :, :] - axis_y * lever[..., 0, :, :]
    out: np.ndarray = 9.81 * signs.joint_axes[picked] * torque_z
    return out


@pytest.mark.parametrize("flips", [tuple(range(N_BRANCHES)), (0, 3, 4, 7), (0,)])
def test_branch_gravity_equals_the_numpy_formulation_bit_for_bit(flips: tuple[int, ...]) -> None:
    rng = np.random.default_rng(57)
    q = rng.uniform(-1.0, 1.0, (3, 700, 7)) * np.asarray(ARM.q_max_rad)
    q[0, :5] = 0.0
    frames = chain_frames(ARM, q)
    signs = branch_signs(ARM)
    ours = branch_gravity_torques(ARM, MASSES, TOOL, frames, signs, flips=flips)
    want = numpy_branch_gravity(ARM, MASSES, TOOL, frames, signs, flips)
    assert ours.shape == (3, 700, len(flips), 7) and ours.tobytes() == want.tobytes()
