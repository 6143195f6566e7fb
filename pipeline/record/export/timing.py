"""Timing of a planned path: synchronised rest-to-rest joint moves within the joint limits.

Between consecutive poses every joint follows the same normalised profile
``q(t) = q_a + (q_b − q_a) s(t / T)``, where ``s`` is the time-optimal trapezoidal
velocity profile from 0 to 1 under ``|ṡ| ≤ min_i v_i / |Δq_i|`` and
``|s̈| ≤ min_i a_i / |Δq_i|`` (``v_i``, ``a_i`` the joint limits times the speed
fraction). So all joints start and stop together, the joint that needs longest sets
the time, and no joint exceeds its velocity or acceleration limit. The arm is at rest
at every pose (a drilling or inspection path stops there). Times in s, angles in rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipeline.exceptions import InputError
from pipeline.types import FloatArray

DEFAULT_SAMPLE_PERIOD_S = 0.02
_REST_TOL_RAD = 1e-15  # a segment moving every joint less than this takes no time


@dataclass(frozen=True)
class TimedPath:
    """Trajectory points in time order; ``pose_point[p]`` is the point of pose ``p``.

    ``time_s`` (N,), ``position_rad``/``velocity_rad_s``/``acceleration_rad_s2`` (N, 7).
    At a pose the velocity is 0 and the acceleration is reported as 0 (the profile
    switches there from braking to accelerating).
    """

    time_s: FloatArray
    position_rad: FloatArray
    velocity_rad_s: FloatArray
    acceleration_rad_s2: FloatArray
    pose_point: np.ndarray
    segment_s: FloatArray


def _check_limits(name: str, values: FloatArray, joints: int) -> FloatArray:
    values = np.asarray(values, dtype=float)
    if values.shape != (joints,) or not np.all(np.isfinite(values)) or np.any(values <= 0.0):
        raise InputError(f"{name} must be {joints} positive finite values, got {values.tolist()}", field=name)
    return values


def segment_profiles(
    delta_rad: FloatArray, v_max: FloatArray, a_max: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(T, ṡ_peak, s̈)`` of each synchronised move by a row of ``delta_rad`` (S, 7): durations
    (s), peaks and accelerations of the normalised path parameter (1/s, 1/s²); all 0 for a
    move of every joint by at most :data:`_REST_TOL_RAD`."""
    span = np.abs(np.asarray(delta_rad, dtype=float))
    moving = span > 0.0
    rest = span.max(axis=-1, initial=0.0) <= _REST_TOL_RAD
    with np.errstate(divide="ignore"):
        sd_max = np.min(np.where(moving, v_max / span, np.inf), axis=-1, initial=np.inf)
        sdd = np.min(np.where(moving, a_max / span, np.inf), axis=-1, initial=np.inf)
    sd_max, sdd = np.where(rest, 1.0, sd_max), np.where(rest, 1.0, sdd)
    triangular = sd_max * sd_max / sdd >= 1.0  # the peak is reached at s = 1/2
    peak = np.where(triangular, np.sqrt(sdd), sd_max)
    duration = np.where(triangular, 2.0 / peak, 1.0 / sd_max + sd_max / sdd)
    zero = np.zeros_like(duration)
    return np.where(rest, zero, duration), np.where(rest, zero, peak), np.where(rest, zero, sdd)


def _normalised(
    t: FloatArray, duration: FloatArray, peak: FloatArray, sdd: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """s, ṡ, s̈ of the trapezoids at times ``t`` in [0, duration] (arrays of one shape)."""
    ramp = peak / sdd
    up = t < ramp
    down = t > duration - ramp
    back = duration - t
    s = np.where(up, 0.5 * sdd * t**2, np.where(down, 1.0 - 0.5 * sdd * back**2, peak * (t - 0.5 * ramp)))
    sd = np.where(up, sdd * t, np.where(down, sdd * back, peak))
    sdd_t = np.where(up, sdd, np.where(down, -sdd, 0.0))
    return s, sd, sdd_t


def time_path(
    q_rad: FloatArray,
    v_max_rad_s: FloatArray,
    a_max_rad_s2: FloatArray,
    speed: float = 1.0,
    sample_period_s: float = DEFAULT_SAMPLE_PERIOD_S,
) -> TimedPath:
    """Time the path ``q_rad`` (P, 7) with synchronised moves at ``speed`` × the limits.

    Each segment is sampled at ``ceil(T / sample_period_s)`` equal steps, its ends
    being the poses themselves, so ``position_rad[pose_point]`` equals ``q_rad``
    exactly (a pose repeating the previous configuration shares its point, so times
    increase strictly). Raises :class:`InputError` for a speed outside (0, 1].
    """
    q = np.asarray(q_rad, dtype=float)
    if not (math.isfinite(speed) and 0.0 < speed <= 1.0):
        raise InputError(f"speed must be a fraction in (0, 1], got {speed}", field="--speed")
    joints = q.shape[-1]
    v_max = _check_limits("velocity limits", v_max_rad_s, joints) * speed
    a_max = _check_limits("acceleration limits", a_max_rad_s2, joints) * speed
    delta = np.diff(q, axis=0)
    durations, peaks, sdds = segment_profiles(delta, v_max, a_max)
    moves = np.flatnonzero(durations > 0.0)  # a repeated configuration adds no point
    steps = np.maximum(1, np.ceil(durations[moves] / sample_period_s)).astype(np.int64)
    segment = np.repeat(moves, steps)  # the segment of every new point
    last = np.cumsum(steps) - 1  # each segment's last point, among the new ones
    k = np.arange(segment.size) - np.repeat(last - steps + 1, steps) + 1  # 1 … steps within a segment
    t = durations[segment] * k / np.repeat(steps, steps)
    s, sd, sdd_t = _normalised(t, durations[segment], peaks[segment], sdds[segment])
    s[last], sd[last], sdd_t[last] = 1.0, 0.0, 0.0
    positions = q[segment] + s[:, None] * delta[segment]
    positions[last] = q[moves + 1]  # the pose itself, not a + 1·Δ, ends the segment
    starts = np.concatenate([[0.0], np.cumsum(durations)[:-1]])  # summed in path order
    added = np.zeros(len(durations), dtype=np.int64)
    added[moves] = steps
    return TimedPath(
        time_s=np.concatenate([[0.0], starts[segment] + t]),
        position_rad=np.vstack([q[:1], positions]),
        velocity_rad_s=np.vstack([np.zeros((1, joints)), sd[:, None] * delta[segment]]),
        acceleration_rad_s2=np.vstack([np.zeros((1, joints)), sdd_t[:, None] * delta[segment]]),
        pose_point=np.concatenate([[0], np.cumsum(added)]).astype(np.int64),
        segment_s=durations,
    )
