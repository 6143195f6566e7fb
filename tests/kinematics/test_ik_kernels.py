"""The compiled wrist rotation of the E1 IK against its numpy formulation, bit for bit, NaN included."""

from __future__ import annotations

import numpy as np

from pipeline.geometry import axis_rotation
from pipeline.kinematics.ik_srs import _wrist_rows


def numpy_rows(rotation: np.ndarray, angles: tuple[np.ndarray, ...]) -> list[list[np.ndarray]]:
    """The four turns applied to whole arrays, one per matrix entry."""
    rows = [[rotation[..., None, None, r, k] for k in range(3)] for r in range(3)]
    for (i, j), angle in zip(((0, 1), (2, 0), (0, 1), (2, 0)), angles, strict=True):
        c, s = np.cos(angle), np.sin(angle)
        row_i, row_j = rows[i], rows[j]
        rows[i] = [c * a - s * b for a, b in zip(row_i, row_j, strict=True)]
        rows[j] = [s * a + c * b for a, b in zip(row_i, row_j, strict=True)]
    return rows


def test_wrist_rows_equal_the_numpy_turns_bit_for_bit() -> None:
    rng = np.random.default_rng(50)
    count = 3000
    rotation = axis_rotation("z", rng.uniform(-np.pi, np.pi, count)) @ axis_rotation("y", rng.uniform(0, np.pi, count))
    angles = tuple(rng.uniform(-np.pi, np.pi, (count, 2, 2)) for _ in range(4))
    angles[2][:] = angles[2][:, :1, :1]  # q3 is shared by the solutions, as E1 is
    angles[0][:10] = 0.0
    angles[1][10:20] = np.pi
    angles[3][20, 1, 0] = np.nan
    ours = _wrist_rows(rotation, angles)
    want = numpy_rows(rotation, angles)
    for r in range(3):
        for k in range(3):
            np.testing.assert_array_equal(ours[r][k], want[r][k])
            assert np.signbit(ours[r][k]).tobytes() == np.signbit(want[r][k]).tobytes()
    assert np.isnan(ours[0][0][20, 1, 0]) and np.isfinite(ours[0][0][20, 0]).all()


def test_wrist_rows_broadcast_a_rotation_over_leading_axes() -> None:
    rng = np.random.default_rng(51)
    rotation = axis_rotation("x", rng.uniform(-np.pi, np.pi, (5, 1)))
    angles = tuple(rng.uniform(-np.pi, np.pi, (5, 7, 2, 2)) for _ in range(4))
    ours = _wrist_rows(rotation, angles)
    want = numpy_rows(rotation, angles)
    for r in range(3):
        for k in range(3):
            np.testing.assert_array_equal(ours[r][k], np.broadcast_to(want[r][k], (5, 7, 2, 2)))
