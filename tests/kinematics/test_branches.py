"""The eight SRS branches: flips keep the flange; Jacobians differ by column signs; gravity does not."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pipeline.indices import cartesian_compliance
from pipeline.kinematics.branches import (
    branch_gravity_torques,
    branch_signs,
    flip,
    flip_configurations,
)
from pipeline.kinematics.forward import chain_frames, flange_poses, tcp_jacobians
from pipeline.kinematics.gravity import gravity_torques
from pipeline.kinematics.ik_srs import ik_swivel
from tests.indices.pinocchio_reference import ARM, K_Q, MASSES, TOOL, random_q, reference


def test_flips_keep_the_flange_and_joint_origins() -> None:
    q = random_q(500, seed=80)
    flipped = flip_configurations(q)
    assert flipped.shape == (500, 8, 7)
    np.testing.assert_allclose(
        flange_poses(ARM, flipped), np.broadcast_to(flange_poses(ARM, q)[:, None], (500, 8, 4, 4)), rtol=0, atol=1e-14
    )  # m and rotation entries
    origins = chain_frames(ARM, flipped).positions
    np.testing.assert_allclose(origins, np.broadcast_to(origins[:, :1], origins.shape), rtol=0, atol=1e-14)  # m
    for bit, joint in enumerate((1, 3, 5)):  # bit b negates q2, q4, q6
        has_bit = (np.arange(8) >> bit & 1).astype(bool)
        np.testing.assert_allclose(flipped[:, has_bit, joint], -q[:, None, joint].repeat(4, 1), rtol=0, atol=1e-15)
        np.testing.assert_allclose(flipped[:, ~has_bit, joint], q[:, None, joint].repeat(4, 1), rtol=0, atol=1e-15)


def test_branch_signs_of_the_iiwa() -> None:
    signs = branch_signs(ARM)
    expected = np.ones((8, 7))
    for b in range(8):
        for bit, joint in enumerate((1, 3, 5)):
            if b >> bit & 1:
                expected[b, joint] = -1.0
    np.testing.assert_array_equal(signs.joint_axes, expected)
    assert set(np.unique(signs.link_axes)) == {-1.0, 1.0}


def test_branch_jacobians_differ_by_column_signs_only() -> None:
    q = random_q(300, seed=81)
    flipped = flip_configurations(q)
    signs = branch_signs(ARM).joint_axes
    jac = tcp_jacobians(ARM, TOOL, flipped)
    np.testing.assert_allclose(jac, tcp_jacobians(ARM, TOOL, q)[:, None] * signs[:, None, :], rtol=0, atol=1e-14)
    # Hence C_x and the singular values are the same on all eight branches.
    c_x = cartesian_compliance(jac, K_Q)
    np.testing.assert_allclose(c_x, np.broadcast_to(c_x[:, :1], c_x.shape), rtol=0, atol=1e-18)  # m/N scale 1e-5
    sigma = np.linalg.svd(jac, compute_uv=False)
    np.testing.assert_allclose(sigma, np.broadcast_to(sigma[:, :1], sigma.shape), rtol=1e-12)


def test_branch_gravity_matches_gravity_of_every_branch() -> None:
    q = random_q(400, seed=82)
    flipped = flip_configurations(q)
    ours = branch_gravity_torques(ARM, MASSES, TOOL, chain_frames(ARM, q), branch_signs(ARM))
    assert ours.shape == (400, 8, 7)
    np.testing.assert_allclose(ours, gravity_torques(ARM, MASSES, TOOL, flipped), rtol=0, atol=1e-11)  # N·m
    _, pinocchio_gravity, _, _ = reference(flipped[:50].reshape(-1, 7))
    np.testing.assert_allclose(ours[:50].reshape(-1, 7), pinocchio_gravity, rtol=0, atol=1e-11)  # N·m
    # Gravity is what tells the branches apart.
    assert np.all(np.ptp(ours, axis=1).max(axis=-1) > 1e-3)


def test_branch_signs_reject_an_arm_with_offsets() -> None:
    xyz = list(ARM.joint_xyz_m)
    xyz[3] = (0.02, 0.0, 0.2155)  # an elbow offset breaks the SRS structure
    with pytest.raises(ValueError, match=r"does not have the SRS flip structure"):
        branch_signs(dataclasses.replace(ARM, joint_xyz_m=tuple(xyz)))


# ----------------------------------------------------------------------------- on the swivel IK


def _swivel_grid(n_poses: int, n_beta: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Seeded reachable flange poses (FK of configurations within the limits) and a β grid."""
    poses = flange_poses(ARM, random_q(n_poses, seed))
    return poses, np.linspace(0.0, 2.0 * math.pi, n_beta, endpoint=False)


def test_ik_branches_at_one_swivel_angle_are_flips_of_one_configuration() -> None:
    poses, beta = _swivel_grid(60, 24, seed=90)
    sol = ik_swivel(ARM, poses[:, None], beta[None, :])
    assert 0.3 < sol.valid.mean() < 1.0
    branch = np.broadcast_to(np.arange(8), sol.valid.shape)
    back = flip(np.where(sol.valid[..., None], sol.q, 0.0), branch)  # every branch taken to branch 0
    first = np.argmax(sol.valid, axis=-1)
    reference = np.take_along_axis(back, first[..., None, None], axis=-2)
    gap = np.angle(np.exp(1j * (back - reference)))[sol.valid]
    np.testing.assert_allclose(gap, 0.0, rtol=0, atol=1e-12)  # rad, modulo 2π


def test_branch_structure_holds_on_ik_solutions() -> None:
    """J differs by column signs, so C_x and σ(J) are shared; gravity is not."""
    poses, beta = _swivel_grid(12, 6, seed=91)
    sol = ik_swivel(ARM, poses[:, None], beta[None, :])
    first = np.argmax(sol.valid, axis=-1)
    has_valid = sol.valid.any(axis=-1)
    chosen = np.take_along_axis(sol.q, first[..., None, None], axis=-2)[..., 0, :]
    q_ref = flip(np.where(has_valid[..., None], chosen, 0.0), first)[has_valid]
    valid = sol.valid[has_valid]
    q_valid = sol.q[has_valid][valid]
    jac, grav, _, _ = reference(q_valid)  # Pinocchio, one configuration at a time
    signs = branch_signs(ARM)
    branch = np.nonzero(valid)[1]
    jac_ref, _, _, _ = reference(q_ref)
    owner = np.nonzero(valid)[0]
    np.testing.assert_allclose(jac, jac_ref[owner] * signs.joint_axes[branch][:, None, :], rtol=0, atol=1e-13)
    np.testing.assert_allclose(
        cartesian_compliance(jac, K_Q), cartesian_compliance(jac_ref, K_Q)[owner], rtol=0, atol=1e-18
    )  # entries ~1e-5 m/N
    sigma = np.linalg.svd(jac, compute_uv=False)
    np.testing.assert_allclose(sigma, np.linalg.svd(jac_ref, compute_uv=False)[owner], rtol=1e-12, atol=1e-15)
    ours = branch_gravity_torques(ARM, MASSES, TOOL, chain_frames(ARM, q_ref), signs)[owner, branch]
    np.testing.assert_allclose(ours, grav, rtol=0, atol=1e-11)  # N·m


def test_branch_gravity_of_chosen_flips_equals_the_direct_gravity() -> None:
    q = random_q(400, seed=86)
    signs = branch_signs(ARM)
    frames = chain_frames(ARM, q)
    every = branch_gravity_torques(ARM, MASSES, TOOL, frames, signs)
    own = branch_gravity_torques(ARM, MASSES, TOOL, frames, signs, flips=(0,))
    assert own.shape == (400, 1, 7)
    np.testing.assert_allclose(own[:, 0], gravity_torques(ARM, MASSES, TOOL, q), rtol=1e-13, atol=1e-12)  # N·m
    picked = branch_gravity_torques(ARM, MASSES, TOOL, frames, signs, flips=(4, 1))
    np.testing.assert_allclose(picked, every[:, [4, 1]], rtol=1e-14, atol=1e-13)  # N·m
