"""Synchronised joint moves: within the limits, as fast as the limits allow, through every pose."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.exceptions import InputError
from pipeline.record.export.timing import segment_profiles, time_path
from pipeline.robots import get_robot

ARM = get_robot("iiwa14")
V_MAX = np.asarray(ARM.qd_max_rad_s)
A_MAX = np.asarray(ARM.qdd_max_rad_s2)
TOL = 1e-9  # relative slack on the limits (rounding of the sampled profile)


def _random_path(seed: int, poses: int, scale: float) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(0.0, scale, (poses, 7)), axis=0)


@pytest.mark.parametrize(("seed", "scale", "speed"), [(0, 0.3, 1.0), (1, 0.02, 0.5), (2, 1.0, 0.1), (3, 0.001, 1.0)])
def test_every_point_is_within_the_scaled_limits_and_poses_are_exact(seed: int, scale: float, speed: float) -> None:
    q = _random_path(seed, 9, scale)
    timed = time_path(q, V_MAX, A_MAX, speed)
    assert np.all(np.diff(timed.time_s) > 0.0)
    assert timed.time_s[0] == 0.0
    np.testing.assert_array_equal(timed.position_rad[timed.pose_point], q)
    assert np.all(np.abs(timed.velocity_rad_s) <= V_MAX * speed * (1 + TOL))
    assert np.all(np.abs(timed.acceleration_rad_s2) <= A_MAX * speed * (1 + TOL))
    np.testing.assert_array_equal(timed.velocity_rad_s[timed.pose_point], 0.0)
    # Velocities are the derivative of the positions: the trapezoid rule over each step is exact
    # for a piecewise-linear velocity except on steps that straddle a phase switch.
    dt = np.diff(timed.time_s)[:, None]
    mean_velocity = np.diff(timed.position_rad, axis=0) / dt
    trapezoid = 0.5 * (timed.velocity_rad_s[1:] + timed.velocity_rad_s[:-1])
    err = np.abs(mean_velocity - trapezoid)
    assert np.median(err) < 1e-9 and err.max() <= (A_MAX * speed).max() * dt.max()


def test_the_slowest_joint_meets_a_limit_in_every_segment() -> None:
    """Time-optimal for the synchronised profile: a joint is at its acceleration limit in every segment."""
    q = _random_path(4, 30, 0.4)
    profiles = zip(np.diff(q, axis=0), *segment_profiles(np.diff(q, axis=0), V_MAX, A_MAX), strict=True)
    for delta, duration, peak, sdd in profiles:
        velocity_use = np.max(np.abs(delta) * peak / V_MAX)
        acceleration_use = np.max(np.abs(delta) * sdd / A_MAX)
        assert math.isclose(acceleration_use, 1.0, rel_tol=1e-12)
        assert velocity_use <= 1.0 + 1e-12
        # Lower bounds of any rest-to-rest move of the bottleneck joints.
        assert duration >= np.max(np.abs(delta) / V_MAX) - 1e-12
        assert duration >= np.max(2.0 * np.sqrt(np.abs(delta) / A_MAX)) - 1e-12
        if velocity_use < 1.0 - 1e-12:  # triangular profile: exactly the acceleration bound
            assert math.isclose(duration, np.max(2.0 * np.sqrt(np.abs(delta) / A_MAX)), rel_tol=1e-12)


def test_a_repeated_configuration_adds_no_point_and_one_pose_is_one_point() -> None:
    q = np.array([[0.0] * 7, [0.1] * 7, [0.1] * 7, [0.3] * 7])
    timed = time_path(q, V_MAX, A_MAX)
    assert timed.pose_point[1] == timed.pose_point[2] and timed.segment_s[1] == 0.0
    assert np.all(np.diff(timed.time_s) > 0.0)
    single = time_path(q[:1], V_MAX, A_MAX)
    assert single.time_s.tolist() == [0.0] and single.pose_point.tolist() == [0]


def test_half_speed_takes_longer_within_the_same_bounds() -> None:
    q = _random_path(5, 5, 0.5)
    full, half = time_path(q, V_MAX, A_MAX, 1.0), time_path(q, V_MAX, A_MAX, 0.5)
    # Both limits halve: a move limited by acceleration alone takes √2 times as long, one that cruises up to 2 times.
    ratio = half.segment_s / full.segment_s
    assert np.all(ratio >= math.sqrt(2.0) * (1 - 1e-12)) and np.all(ratio <= 2.0 * (1 + 1e-12))


@pytest.mark.parametrize("speed", [0.0, -0.5, 1.5, math.nan])
def test_a_speed_outside_the_unit_interval_is_refused(speed: float) -> None:
    with pytest.raises(InputError, match=r"speed must be a fraction in \(0, 1\]") as caught:
        time_path(np.zeros((2, 7)), V_MAX, A_MAX, speed)
    assert caught.value.field == "--speed"
