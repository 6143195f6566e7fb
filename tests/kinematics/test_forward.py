"""Batched FK and TCP Jacobians against Pinocchio and against finite differences of FK."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

from pipeline.kinematics.forward import (
    chain_frames,
    flange_poses,
    tcp_jacobians,
    tcp_poses,
)
from pipeline.robots import ROBOTS, SerialArm
from pipeline.robots.reference import pinocchio_arm

from .tools import TILTED_DRILL as TOOL

N_PINOCCHIO = 2000
ARMS = [pytest.param(arm, id=name) for name, arm in ROBOTS.items()]


def _random_q(seed: int, lead: tuple[int, ...]) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-math.pi, math.pi, lead + (7,))


def _pinocchio_reference(arm: SerialArm, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Flange poses, TCP poses and TCP Jacobians (LOCAL_WORLD_ALIGNED) of ``q[m, 7]``, one at a time."""
    ref = pinocchio_arm(arm, TOOL)
    data = ref.model.createData()
    flange = np.empty((len(q), 4, 4))
    tcp = np.empty((len(q), 4, 4))
    jac = np.empty((len(q), 6, 7))
    for k, qk in enumerate(q):
        pin.forwardKinematics(ref.model, data, qk)
        pin.updateFramePlacements(ref.model, data)
        flange[k] = data.oMf[ref.flange_frame].homogeneous
        tcp[k] = data.oMf[ref.tcp_frame].homogeneous
        jac[k] = pin.computeFrameJacobian(ref.model, data, qk, ref.tcp_frame, pin.LOCAL_WORLD_ALIGNED)
    return flange, tcp, jac


@pytest.mark.parametrize("arm", ARMS)
def test_fk_and_jacobian_match_pinocchio(arm: SerialArm) -> None:
    q = _random_q(20, (N_PINOCCHIO,))
    flange, tcp, jac = _pinocchio_reference(arm, q)
    # Two exact implementations of the same chain: 1e-10 (m, rad, m/rad) is generous.
    np.testing.assert_allclose(flange_poses(arm, q), flange, rtol=0, atol=1e-10)
    np.testing.assert_allclose(tcp_poses(arm, TOOL, q), tcp, rtol=0, atol=1e-10)
    np.testing.assert_allclose(tcp_jacobians(arm, TOOL, q), jac, rtol=0, atol=1e-10)


@pytest.mark.parametrize("lead", [(), (9,), (3, 5)], ids=["single", "flat", "grid"])
@pytest.mark.parametrize("arm", ARMS)
def test_any_leading_shape_matches_pinocchio(arm: SerialArm, lead: tuple[int, ...]) -> None:
    q = _random_q(21, lead)
    flange, tcp, jac = _pinocchio_reference(arm, q.reshape(-1, 7))
    frames = chain_frames(arm, q)
    assert frames.rotations.shape == lead + (7, 3, 3)
    assert frames.positions.shape == lead + (7, 3)
    np.testing.assert_allclose(flange_poses(arm, q, frames), flange.reshape(lead + (4, 4)), rtol=0, atol=1e-10)
    np.testing.assert_allclose(tcp_poses(arm, TOOL, q, frames), tcp.reshape(lead + (4, 4)), rtol=0, atol=1e-10)
    np.testing.assert_allclose(tcp_jacobians(arm, TOOL, q, frames), jac.reshape(lead + (6, 7)), rtol=0, atol=1e-10)


@pytest.mark.parametrize("arm", ARMS)
def test_jacobian_matches_central_differences(arm: SerialArm) -> None:
    q = _random_q(22, (500,))
    step = 1e-6  # rad
    shifts = step * np.eye(7)
    plus = tcp_poses(arm, TOOL, q[:, None, :] + shifts)  # (m, joint, 4, 4)
    minus = tcp_poses(arm, TOOL, q[:, None, :] - shifts)
    here = tcp_poses(arm, TOOL, q)
    linear = (plus[..., :3, 3] - minus[..., :3, 3]) / (2 * step)
    # dR/dq_i · Rᵀ = [ω_i]×; read ω_i from the skew part.
    spin = (plus[..., :3, :3] - minus[..., :3, :3]) / (2 * step) @ np.swapaxes(here[:, None, :3, :3], -1, -2)
    angular = 0.5 * np.stack(
        [spin[..., 2, 1] - spin[..., 1, 2], spin[..., 0, 2] - spin[..., 2, 0], spin[..., 1, 0] - spin[..., 0, 1]],
        axis=-1,
    )
    numeric = np.swapaxes(np.concatenate([linear, angular], axis=-1), -1, -2)
    # Central differences with h = 1e-6: O(h²) ≈ 1e-12 truncation, ≈ 1e-10 round-off.
    np.testing.assert_allclose(tcp_jacobians(arm, TOOL, q), numeric, rtol=0, atol=1e-8)


def test_wrong_joint_count_is_rejected() -> None:
    arm = ROBOTS["iiwa14"]
    with pytest.raises(ValueError, match=r"q must have shape \(\.\.\., 7\), got \(2, 8\)"):
        chain_frames(arm, np.zeros((2, 8)))


@pytest.mark.parametrize("arm", ARMS)
def test_elbow_lies_on_the_seed000_self_motion_circle(arm: SerialArm) -> None:
    # Seed 000 §2.2 with shoulder S, elbow E, wrist W at the origins of links 2, 4, 6
    # (the flange d_wf beyond W along its z): E is at distance R from C = S + l'_1 r
    # in the plane normal to r.
    q = _random_q(23, (2000,))
    q[:1000, 2] = 0.0  # E1 = q3 = 0 for the first half
    positions = chain_frames(arm, q).positions
    s, e, w = positions[:, 1], positions[:, 3], positions[:, 5]
    np.testing.assert_allclose(s, np.broadcast_to((0.0, 0.0, arm.d_bs), s.shape), rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(e - s, axis=-1), arm.d_se, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(w - e, axis=-1), arm.d_ew, rtol=0, atol=1e-12)
    flange = flange_poses(arm, q)
    np.testing.assert_allclose(flange[:, :3, 3] - w, arm.d_wf * flange[:, :3, 2], rtol=0, atol=1e-12)
    sw = np.linalg.norm(w - s, axis=-1)
    r = (w - s) / sw[:, None]
    l1_prime = (sw**2 - arm.d_ew**2 + arm.d_se**2) / (2 * sw)
    radius = np.sqrt(arm.d_se**2 - l1_prime**2)
    centre = s + l1_prime[:, None] * r
    np.testing.assert_allclose(np.linalg.norm(e - centre, axis=-1), radius, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("...i,...i", e - centre, r), 0.0, rtol=0, atol=1e-12)
    # With q3 = 0 the arm plane is vertical: E − C is along ±u_pz0 (β = 0 or π).
    z0 = np.array([0.0, 0.0, 1.0])
    u = z0 - (r @ z0)[:, None] * r
    u /= np.linalg.norm(u, axis=-1)[:, None]
    off_plane = np.einsum("...i,...i", e - centre, np.cross(u, r))
    np.testing.assert_allclose(off_plane[:1000], 0.0, rtol=0, atol=1e-12)
    assert np.abs(off_plane[1000:]).max() > 0.1


def _matrix_product_frames(arm: SerialArm, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Link rotations and origins by plain stacked matrix products, one joint at a time."""
    rot = np.broadcast_to(np.eye(3), q.shape[:-1] + (3, 3))
    pos = np.zeros(q.shape[:-1] + (3,))
    rotations, positions = [], []
    for i in range(arm.n_joints):
        pos = pos + rot @ arm.origin_translations()[i]
        fixed = rot @ arm.origin_rotations()[i]
        c, s = np.cos(q[..., i, None]), np.sin(q[..., i, None])
        columns = (fixed[..., 0] * c + fixed[..., 1] * s, fixed[..., 1] * c - fixed[..., 0] * s, fixed[..., 2])
        rot = np.stack(columns, -1)
        rotations.append(rot)
        positions.append(pos)
    return np.stack(rotations, -3), np.stack(positions, -2)


@pytest.mark.parametrize("arm", ARMS)
def test_chain_frames_equal_plain_matrix_products_bit_for_bit(arm: SerialArm) -> None:
    # The iiwa's joint origins are signed axis permutations, so skipping their zero
    # entries changes no bit; several block sizes and leading shapes, zeros and ±π included.
    q = _random_q(31, (5000,))
    q[:50] = 0.0
    q[50:100, ::2] = math.pi
    rotations, positions = _matrix_product_frames(arm, q)
    frames = chain_frames(arm, q)
    np.testing.assert_array_equal(frames.rotations, rotations)
    np.testing.assert_array_equal(frames.positions, positions)
    assert np.signbit(frames.rotations).tobytes() == np.signbit(rotations).tobytes()  # −0.0 where the product has it
    shaped = chain_frames(arm, q.reshape(50, 100, 7))
    np.testing.assert_array_equal(shaped.rotations.reshape(rotations.shape), rotations)
    np.testing.assert_array_equal(chain_frames(arm, q[7]).positions, positions[7])


def test_chain_frames_of_tilted_joint_origins_match_matrix_products() -> None:
    # Off-axis joint origins (generic rotations and translations): round-off only.
    arm = next(iter(ROBOTS.values()))
    rng = np.random.default_rng(32)
    tilted = dataclasses.replace(
        arm,
        joint_rpy_rad=tuple(tuple(rng.uniform(-1.0, 1.0, 3)) for _ in range(arm.n_joints)),
        joint_xyz_m=tuple(tuple(rng.uniform(-0.2, 0.2, 3)) for _ in range(arm.n_joints)),
    )
    q = _random_q(33, (3000,))
    rotations, positions = _matrix_product_frames(tilted, q)
    frames = chain_frames(tilted, q)
    np.testing.assert_allclose(frames.rotations, rotations, rtol=0, atol=1e-14)
    np.testing.assert_allclose(frames.positions, positions, rtol=0, atol=1e-14)  # m
