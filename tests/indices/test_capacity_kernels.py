"""The compiled force capacity against numpy's evaluation of the same definition, bit for bit."""

from __future__ import annotations

import numpy as np

from pipeline.indices import DEFAULT_ZERO_TOLERANCE, force_capacity_from_torques, gravity_outside_limits
from tests.indices.pinocchio_reference import TAU_MAX


def numpy_capacity(
    tau_w: np.ndarray, tau_g: np.ndarray, low: np.ndarray, high: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """λ_sat, the saturating joint, λ_i, gravity infeasibility and unloaded, array by array."""
    zero = np.abs(tau_w) <= DEFAULT_ZERO_TOLERANCE * np.maximum(np.abs(low), np.abs(high))
    outside = (tau_g > high) | (tau_g < low)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        lam = (np.where(tau_w > 0.0, high, low) - tau_g) / tau_w
    lam = np.maximum(np.where(zero, np.inf, lam), 0.0)
    lam = np.where(outside, 0.0, lam)
    joint = np.argmin(lam, axis=-1)
    lam_sat = np.take_along_axis(lam, joint[..., None], axis=-1)[..., 0]
    return lam_sat, np.where(np.isinf(lam_sat), -1, joint), lam, outside.any(-1), zero.all(-1)


def hard_rows(seed: int, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Random torques with every special case mixed in: zeros, tiny τ_w, limits hit exactly, NaN, ±inf."""
    rng = np.random.default_rng(seed)
    high = np.asarray(TAU_MAX)
    tau_w = rng.normal(size=(count, 7)) * 50.0
    tau_g = rng.uniform(-1.2, 1.2, size=(count, 7)) * high
    pick = rng.uniform(size=(count, 7))
    tau_w[pick < 0.1] = 0.0
    tau_w[(pick >= 0.1) & (pick < 0.15)] = 1e-13 * rng.normal(size=int(np.sum((pick >= 0.1) & (pick < 0.15))))
    tau_w[(pick >= 0.15) & (pick < 0.17)] = 1e-300
    on_limit = (pick >= 0.2) & (pick < 0.25)
    tau_g[on_limit] = (
        np.where(rng.uniform(size=int(on_limit.sum())) < 0.5, 1.0, -1.0) * np.broadcast_to(high, tau_g.shape)[on_limit]
    )
    tau_w[(pick >= 0.3) & (pick < 0.31)] = np.nan
    tau_g[(pick >= 0.31) & (pick < 0.32)] = np.nan
    tau_w[(pick >= 0.32) & (pick < 0.33)] = np.inf
    tau_w[(pick >= 0.33) & (pick < 0.34)] = -np.inf
    tau_w[:20] = 0.0  # whole rows unloaded
    return tau_w, tau_g


def test_kernel_equals_numpy_bit_for_bit() -> None:
    high = np.asarray(TAU_MAX)
    low = -high
    tau_w, tau_g = hard_rows(90, 20_000)
    ours = force_capacity_from_torques(tau_w, tau_g, low, high)
    ref = numpy_capacity(tau_w, tau_g, low, high)
    for got, want in zip(
        (ours.lambda_sat, ours.saturating_joint, ours.lambda_joint, ours.gravity_infeasible, ours.unloaded),
        ref,
        strict=True,
    ):
        np.testing.assert_array_equal(got, want)
        assert got.shape == want.shape
    # Signed zeros too (a joint on its lower limit pushed outwards gives +0.0).
    np.testing.assert_array_equal(np.signbit(ours.lambda_joint), np.signbit(ref[2]))
    assert np.isnan(ours.lambda_sat).any() and (ours.saturating_joint == -1).any() and ours.unloaded[:20].all()


def test_asymmetric_limits_and_broadcast_gravity() -> None:
    rng = np.random.default_rng(91)
    low = -np.asarray(TAU_MAX) * rng.uniform(0.5, 1.0, 7)
    high = np.asarray(TAU_MAX) * rng.uniform(0.5, 1.0, 7)
    tau_w, _ = hard_rows(92, 3_000)
    tau_g = rng.uniform(-1.0, 1.0, size=(1, 7)) * high
    shaped = force_capacity_from_torques(tau_w.reshape(30, 100, 7), tau_g, low, high)
    ref = numpy_capacity(tau_w, np.broadcast_to(tau_g, tau_w.shape), low, high)
    np.testing.assert_array_equal(shaped.lambda_sat.ravel(), ref[0])
    np.testing.assert_array_equal(shaped.saturating_joint.ravel(), ref[1])
    np.testing.assert_array_equal(shaped.tau_wrench.reshape(-1, 7), tau_w)
    single = force_capacity_from_torques(tau_w[5], tau_g[0], low, high)
    assert single.lambda_sat.shape == () and single.saturating_joint == ref[1][5]


def test_gravity_check_alone_equals_the_capacity_kernels_flag() -> None:
    high = np.asarray(TAU_MAX)
    tau_w, tau_g = hard_rows(91, 20_000)
    tau_g[:50, 3] = np.inf
    tau_g[50:100, 5] = -np.inf
    want = force_capacity_from_torques(tau_w, tau_g, -high, high).gravity_infeasible
    ours = gravity_outside_limits(tau_g.reshape(100, 200, 7), -high, high)
    assert ours.shape == (100, 200) and ours.dtype == bool
    assert ours.ravel().tobytes() == want.tobytes()
    assert 0 < want.sum() < want.size
