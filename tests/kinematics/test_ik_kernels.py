"""The compiled E1 inverse kinematics against its numpy formulation, bit for bit, signed zeros included."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.geometry import axis_rotation
from pipeline.kinematics import ik_srs
from pipeline.kinematics.forward import flange_poses
from pipeline.kinematics.ik_srs import IKSolutions, ik_e1, ik_e1_of_poses
from pipeline.robots import SerialArm, get_robot

ARM = get_robot("iiwa14")


def _turned(rotation: np.ndarray, angles: tuple[np.ndarray, ...]) -> list[list[np.ndarray]]:
    """``Ry(a₃) Rz(a₂) Ry(a₁) Rz(a₀) R`` entry by entry on whole arrays, ``out[r][k] (..., 2, 2)``."""
    rows = [[rotation[..., None, None, r, k] for k in range(3)] for r in range(3)]
    for (i, j), angle in zip(((0, 1), (2, 0), (0, 1), (2, 0)), angles, strict=True):
        c, s = np.cos(angle), np.sin(angle)
        row_i, row_j = rows[i], rows[j]
        rows[i] = [c * a - s * b for a, b in zip(row_i, row_j, strict=True)]
        rows[j] = [s * a + c * b for a, b in zip(row_i, row_j, strict=True)]
    return rows


def _wrap(angle: np.ndarray) -> np.ndarray:
    out: np.ndarray = (angle + math.pi) % (2.0 * math.pi) - math.pi
    return out


def numpy_ik_e1(arm: SerialArm, poses: np.ndarray, e1: np.ndarray) -> IKSolutions:
    """The E1 IK as whole-array numpy operations (the formulation the kernels follow)."""
    geo = ik_srs._geometry(arm)
    lead = np.broadcast_shapes(poses.shape[:-2], e1.shape)
    wg = ik_srs._wrist_geometry(geo, poses)
    sign = np.array([1.0, -1.0])
    sin_q4 = wg.sin4[..., None] * sign
    e1_b = np.broadcast_to(e1, lead)[..., None]
    v_x = -geo.d_ew * sin_q4 * np.cos(e1_b)
    v_y = -geo.d_ew * sin_q4 * np.sin(e1_b)
    v_z = np.broadcast_to(geo.d_se + geo.d_ew * wg.cos4[..., None], v_x.shape)
    phi = np.arctan2(-v_x, v_z)
    sw_x, sw_y = wg.shoulder_wrist[..., 0], wg.shoulder_wrist[..., 1]
    rho = np.hypot(sw_x, sw_y)[..., None]
    feasible = np.abs(v_y) <= rho + ik_srs.REACH_TOL_M
    x_abs = np.sqrt(np.maximum((rho - v_y) * (rho + v_y), 0.0))
    gamma = np.arctan2(x_abs, wg.shoulder_wrist[..., 2, None])
    q2 = _wrap(phi[..., None] + sign * gamma[..., None])
    x_a1 = sign * x_abs[..., None]
    on_axis = rho[..., None] <= ik_srs.DEGENERATE
    q1 = _wrap(np.arctan2(sw_y, sw_x)[..., None, None] - np.arctan2(v_y[..., None], x_a1))
    q1 = np.where(on_axis, 0.0, q1)
    q4 = np.broadcast_to((np.arctan2(wg.sin4, wg.cos4)[..., None] * sign)[..., None], q1.shape)
    q3 = np.broadcast_to(e1_b[..., None], q1.shape)
    m0, m1, m2 = _turned(wg.rotation, (-q1, -q2, -q3, q4))
    q5, q6, q7 = ik_srs._zyz(m0[0], m1[0], m0[1], m1[1], m0[2], m1[2], m2[2])
    wrist = np.stack([np.stack([q5, q6, q7], -1), np.stack([ik_srs._flip(q5), -q6, ik_srs._flip(q7)], -1)], axis=-4)
    arm_q = np.stack([q1, q2, q3, q4], -1)[..., None, :, :, :]
    q = np.concatenate([np.broadcast_to(arm_q, wrist.shape[:-1] + (4,)), wrist], axis=-1).reshape(lead + (8, 7))
    exists = np.broadcast_to(
        (np.broadcast_to(wg.reachable, lead)[..., None] & feasible)[..., None, :, None], wrist.shape[:-1]
    ).reshape(lead + (8,))
    valid = exists & np.all(np.abs(q) <= np.asarray(geo.q_max), axis=-1)
    sin6 = np.broadcast_to(np.hypot(m0[2], m1[2])[..., None, :, :], wrist.shape[:-1]).reshape(lead + (8,))
    horizontal = np.hypot(wg.wrist_point[..., 0], wg.wrist_point[..., 1])
    return IKSolutions(
        q=np.where(valid[..., None], q, np.nan),
        reachable=np.broadcast_to(wg.reachable, lead),
        within_limits=valid,
        valid=valid,
        wrist_singular=exists & (sin6 < ik_srs.SINGULAR_SIN),
        shoulder_singular=np.broadcast_to(wg.reachable & (horizontal < ik_srs.SHOULDER_SINGULAR_M), lead),
        elbow_singular=np.broadcast_to(wg.reachable & (wg.sin4 < ik_srs.SINGULAR_SIN), lead),
    )


def _assert_same(ours: IKSolutions, want: IKSolutions) -> None:
    assert ours.q.shape == want.q.shape
    assert ours.q.tobytes() == want.q.tobytes()  # bit for bit, NaN and the sign of zero included
    for field in ("reachable", "within_limits", "valid", "wrist_singular", "shoulder_singular", "elbow_singular"):
        np.testing.assert_array_equal(getattr(ours, field), getattr(want, field), err_msg=field)
    # The sampler reads "q is finite" off `valid` (pipeline.sampling.grid_states).
    np.testing.assert_array_equal(np.isfinite(ours.q).all(axis=-1), ours.valid)


def _special_poses() -> tuple[np.ndarray, np.ndarray]:
    """Flange poses at the E1 IK's special cases and their configurations' q3 (NaN for the last three):
    singular wrist (q6 = 0), wrist point on axis 1, stretched arm, q2 = 0, a joint at ±π, beyond reach,
    and non-finite entries."""
    q = np.array(
        [
            [0.3, 0.5, 0.2, 1.0, -0.4, 0.0, 0.7],  # q6 = 0: the wrist's ZYZ split
            [0.0, 0.0, 0.0, 1.2, 0.0, 0.0, 0.0],  # q2 = q6 = 0 on axis 1
            [0.5, 0.0, 0.3, 0.0, 0.2, 0.6, -0.1],  # stretched, wrist point on axis 1
            [0.1, 0.7, -0.4, 0.0, 0.9, -0.8, 2.0],  # stretched
            [1.0, -0.3, 0.6, -2.0, 0.4, 1.1, -math.pi],
            [-2.9, 2.0, -2.9, 2.0, -2.9, 2.0, -3.0],
            [0.0, 1.5707963267948966, 0.0, 0.0, 0.0, 0.0, 0.0],
        ]
    )
    poses = flange_poses(ARM, q)
    far = poses[0].copy()
    far[:3, 3] = [2.0, 0.0, 0.4]
    nan = poses[1].copy()
    nan[0, 3] = np.nan
    inf = poses[2].copy()
    inf[1, 1] = np.inf
    return np.concatenate([poses, far[None], nan[None], inf[None]]), np.append(q[:, 2], [np.nan] * 3)


def test_e1_kernels_equal_the_numpy_formulation_on_random_poses() -> None:
    rng = np.random.default_rng(52)
    q = rng.uniform(-1.0, 1.0, (400, 7)) * np.asarray(ARM.q_max_rad)
    poses = flange_poses(ARM, q)
    e1 = np.concatenate([q[:, 2], rng.uniform(-math.pi, math.pi, 400)])
    rows = np.concatenate([np.arange(400), rng.integers(0, 400, 400)])
    _assert_same(ik_e1_of_poses(ARM, poses, rows, e1), numpy_ik_e1(ARM, poses[rows], e1))


@pytest.mark.parametrize("e1", [0.0, -0.0, 0.5, -2.1, math.pi, -math.pi, 2.9670597283903604])
def test_e1_kernels_equal_the_numpy_formulation_at_special_poses(e1: float) -> None:
    poses, _ = _special_poses()
    _assert_same(ik_e1(ARM, poses, np.asarray(e1)), numpy_ik_e1(ARM, poses, np.asarray(e1)))


def test_e1_kernels_equal_the_numpy_formulation_at_the_special_configurations() -> None:
    # At its own q3 each special pose has the solution it was made from: q6 = 0 (the wrist's
    # even split), the stretched arm, the wrist point on axis 1.
    poses, q3 = _special_poses()
    e1 = np.where(np.isnan(q3), 0.0, q3)
    ours = ik_e1(ARM, poses, e1)
    _assert_same(ours, numpy_ik_e1(ARM, poses, e1))
    assert ours.wrist_singular[0].any() and ours.shoulder_singular[2] and ours.elbow_singular[3]


def test_e1_broadcasts_poses_against_angles() -> None:
    rng = np.random.default_rng(53)
    poses = np.broadcast_to(np.eye(4), (3, 1, 4, 4)).copy()
    poses[..., :3, :3] = axis_rotation("y", rng.uniform(-1, 1, (3, 1)))
    poses[..., :3, 3] = [0.5, 0.1, 0.6]
    e1 = rng.uniform(-math.pi, math.pi, (1, 5))
    ours = ik_e1(ARM, poses, e1)
    assert ours.q.shape == (3, 5, 8, 7) and ours.reachable.shape == (3, 5)
    _assert_same(ours, numpy_ik_e1(ARM, poses, e1))


def numpy_ik_swivel(motion: ik_srs.SelfMotion, beta: np.ndarray) -> IKSolutions:
    """The swivel IK as whole-array numpy operations (the formulation the kernels follow)."""
    lead = np.broadcast_shapes(motion.reachable.shape, beta.shape)
    full = ik_srs.SelfMotion(
        reachable=np.broadcast_to(motion.reachable, lead),
        elbow=np.broadcast_to(motion.elbow, lead),
        shoulder=np.broadcast_to(motion.shoulder, lead + (3, 3, 3)),
        wrist=np.broadcast_to(motion.wrist, lead + (3, 3, 3)),
        wrist_point=np.broadcast_to(motion.wrist_point, lead + (3,)),
        q_max=motion.q_max,
    )
    base = ik_srs._base_branch(full, np.broadcast_to(beta, lead))
    valid = ik_srs._within_limits(base, full.reachable, motion.q_max)
    f1, f3, f5, f7 = base.flipped()
    q = np.empty(lead + (8, 7))
    for b in range(8):
        b0, b1, b2 = b & 1, (b >> 1) & 1, (b >> 2) & 1
        q[..., b, 0] = f1 if b0 else base.q1
        q[..., b, 1] = -base.q2 if b0 else base.q2
        q[..., b, 2] = f3 if b0 ^ b1 else base.q3
        q[..., b, 3] = -base.q4 if b1 else base.q4
        q[..., b, 4] = f5 if b1 ^ b2 else base.q5
        q[..., b, 5] = -base.q6 if b2 else base.q6
        q[..., b, 6] = f7 if b2 else base.q7
    np.copyto(q, np.nan, where=~valid[..., None])
    horizontal = np.hypot(full.wrist_point[..., 0], full.wrist_point[..., 1])
    wrist_singular = full.reachable & (base.sin6 < ik_srs.SINGULAR_SIN)
    return IKSolutions(
        q=q,
        reachable=full.reachable,
        within_limits=valid,
        valid=valid,
        wrist_singular=np.repeat(wrist_singular[..., None], 8, axis=-1),
        shoulder_singular=full.reachable & (horizontal < ik_srs.SHOULDER_SINGULAR_M),
        elbow_singular=full.reachable & (np.sin(full.elbow) < ik_srs.SINGULAR_SIN),
    )


def test_swivel_kernels_equal_the_numpy_formulation_on_random_poses() -> None:
    rng = np.random.default_rng(54)
    q = rng.uniform(-1.0, 1.0, (300, 7)) * np.asarray(ARM.q_max_rad)
    motion = ik_srs.self_motions(ARM, flange_poses(ARM, q))
    beta = np.concatenate([ik_srs.swivel_angles(ARM, q), rng.uniform(-math.pi, math.pi, 600)])
    rows = np.concatenate([np.arange(300), rng.integers(0, 300, 600)])
    picked = ik_srs.SelfMotion(
        reachable=motion.reachable[rows],
        elbow=motion.elbow[rows],
        shoulder=motion.shoulder[rows],
        wrist=motion.wrist[rows],
        wrist_point=motion.wrist_point[rows],
        q_max=motion.q_max,
    )
    _assert_same(ik_srs.ik_swivel_of_rows(motion, rows, beta), numpy_ik_swivel(picked, beta))


def test_swivel_kernels_equal_the_numpy_formulation_at_special_configurations() -> None:
    # At each special configuration's own β: q2 = 0 and q6 = 0 (the ZYZ splits of both
    # rotations), the stretched arm, the wrist point on axis 1; then unreachable and non-finite poses.
    poses, _ = _special_poses()
    q = np.array([[0.3, 0.5, 0.2, 1.0, -0.4, 0.0, 0.7], [0.0, 0.0, 0.0, 1.2, 0.0, 0.0, 0.0]])
    q = np.concatenate([q, [[0.5, 0.0, 0.3, 0.0, 0.2, 0.6, -0.1], [0.0, 1e-13, 0.0, 0.9, 0.0, -1e-14, 0.0]]])
    beta = np.concatenate([ik_srs.swivel_angles(ARM, q), [0.0, -0.0, math.pi, 1.0, -2.0, 3.0, 0.5]])
    poses = np.concatenate([flange_poses(ARM, q), poses[: beta.size - q.shape[0]]])
    poses[-3:] = _special_poses()[0][-3:]
    motion = ik_srs.self_motions(ARM, poses)
    ours = ik_srs.ik_swivel(ARM, poses, beta)
    _assert_same(ours, numpy_ik_swivel(motion, beta))
    assert ours.wrist_singular[0].all() and ours.shoulder_singular[2] and ours.elbow_singular[2]


def test_swivel_broadcasts_poses_against_angles() -> None:
    rng = np.random.default_rng(55)
    q = rng.uniform(-1.0, 1.0, (4, 1, 7)) * np.asarray(ARM.q_max_rad)
    poses = flange_poses(ARM, q)
    beta = rng.uniform(-math.pi, math.pi, (1, 6))
    ours = ik_srs.ik_swivel(ARM, poses, beta)
    assert ours.q.shape == (4, 6, 8, 7) and ours.wrist_singular.shape == (4, 6, 8)
    _assert_same(ours, numpy_ik_swivel(ik_srs.self_motions(ARM, poses), beta))


def test_blocks_of_states_give_the_same_solutions(monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(56)
    q = rng.uniform(-1.0, 1.0, (40, 7)) * np.asarray(ARM.q_max_rad)
    poses = flange_poses(ARM, q)
    rows, values = rng.integers(0, 40, 100), rng.uniform(-math.pi, math.pi, 100)
    whole_e1 = ik_e1_of_poses(ARM, poses, rows, values)
    motion = ik_srs.self_motions(ARM, poses)
    whole_swivel = ik_srs.ik_swivel_of_rows(motion, rows, values)
    monkeypatch.setattr(ik_srs, "_BLOCK", 7)
    _assert_same(ik_e1_of_poses(ARM, poses, rows, values), whole_e1)
    _assert_same(ik_srs.ik_swivel_of_rows(motion, rows, values), whole_swivel)
