"""The compiled frames and Jacobian columns against their numpy formulation, bit for bit, NaN included."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.kinematics.forward import chain_frames, tcp_jacobians, tcp_poses
from pipeline.robots import ROBOTS, SerialArm

from .tools import TILTED_DRILL as TOOL

ARMS = [pytest.param(arm, id=name) for name, arm in ROBOTS.items()]


def _hard_q(arm: SerialArm, seed: int, count: int) -> np.ndarray:
    """Random configurations with joint limits hit exactly, stretched/aligned joints (0) and ±π."""
    rng = np.random.default_rng(seed)
    limit = np.asarray(arm.q_max_rad)
    q = rng.uniform(-1.0, 1.0, (count, 7)) * limit
    q[: count // 10] = np.where(rng.uniform(size=(count // 10, 7)) < 0.5, -1.0, 1.0) * limit
    q[count // 10 : count // 5, 1::2] = rng.uniform(-1e-9, 1e-9, (count // 5 - count // 10, 3))
    q[count // 5 : count // 5 + 50] = math.pi
    return q


@pytest.mark.parametrize("arm", ARMS)
def test_jacobian_columns_equal_the_numpy_cross_products(arm: SerialArm) -> None:
    q = _hard_q(arm, 40, 4000)
    frames = chain_frames(arm, q)
    p_tcp = tcp_poses(arm, TOOL, q, frames)[..., :3, 3]
    axes = frames.axes
    linear = np.cross(axes, p_tcp[:, None, :] - frames.positions)
    want = np.concatenate([np.swapaxes(linear, -1, -2), np.swapaxes(axes, -1, -2)], axis=-2)
    jac = tcp_jacobians(arm, TOOL, q, frames)
    np.testing.assert_array_equal(jac, want)
    assert np.signbit(jac).tobytes() == np.signbit(want).tobytes()
    # Leading shapes, and frames passed as non-contiguous views.
    np.testing.assert_array_equal(tcp_jacobians(arm, TOOL, q.reshape(40, 100, 7)), jac.reshape(40, 100, 6, 7))
    every_other = chain_frames(arm, q[::2])
    np.testing.assert_array_equal(tcp_jacobians(arm, TOOL, q[::2], every_other), jac[::2])
    assert tcp_jacobians(arm, TOOL, q[3]).shape == (6, 7)


@pytest.mark.filterwarnings("ignore:invalid value encountered")
@pytest.mark.parametrize("arm", ARMS)
def test_non_finite_joint_angles_give_nan_frames_and_leave_the_others(arm: SerialArm) -> None:
    q = _hard_q(arm, 41, 20)
    q[4, 2] = np.nan
    q[9, 6] = np.inf
    frames = chain_frames(arm, q)
    jac = tcp_jacobians(arm, TOOL, q, frames)
    clean = np.delete(np.arange(20), [4, 9])
    np.testing.assert_array_equal(jac[clean], tcp_jacobians(arm, TOOL, q[clean]))
    # Links before the bad joint are still exact; from it on the frames are NaN.
    finite = chain_frames(arm, np.nan_to_num(q[4], nan=0.0))
    np.testing.assert_array_equal(frames.rotations[4, :2], finite.rotations[:2])
    assert np.isnan(frames.rotations[4, 2]).any() and np.isnan(jac[4]).any() and np.isnan(jac[9]).any()
