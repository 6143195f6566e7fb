"""Pose generators against hand-computed positions (tolerances beside each check)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.exceptions import InputError
from pipeline.tasks.generators import (
    MAX_POINTS,
    arc_points,
    hole_pattern,
    hole_row,
    line_points,
)

# Sums of a few float products: exact to a few ulps of 1 m.
TOL_M = 1e-12


def test_hole_row_is_first_plus_multiples_of_the_pitch() -> None:
    points = hole_row(np.array([0.58, -0.30, 0.74]), np.array([0.0, 0.05, 0.0]), 13)
    assert points.shape == (13, 3)
    np.testing.assert_allclose(points[0], [0.58, -0.30, 0.74], rtol=0, atol=TOL_M)
    np.testing.assert_allclose(points[6], [0.58, 0.0, 0.74], rtol=0, atol=TOL_M)
    np.testing.assert_allclose(points[12], [0.58, 0.30, 0.74], rtol=0, atol=TOL_M)
    np.testing.assert_allclose(np.diff(points, axis=0), np.tile([0.0, 0.05, 0.0], (12, 1)), rtol=0, atol=TOL_M)


def test_hole_row_of_one_is_the_first_point() -> None:
    np.testing.assert_array_equal(hole_row(np.array([1.0, 2.0, 3.0]), np.array([9.0, 9.0, 9.0]), 1), [[1.0, 2.0, 3.0]])


def test_hole_pattern_runs_row_by_row() -> None:
    first = np.array([0.5, -0.1, 0.7])
    pitch = np.array([[0.0, 0.1, 0.0], [0.05, 0.0, 0.0]])
    points = hole_pattern(first, pitch, (3, 2), serpentine=False)
    expected = [
        [0.5, -0.1, 0.7], [0.5, 0.0, 0.7], [0.5, 0.1, 0.7],
        [0.55, -0.1, 0.7], [0.55, 0.0, 0.7], [0.55, 0.1, 0.7],
    ]  # fmt: skip
    np.testing.assert_allclose(points, expected, rtol=0, atol=TOL_M)


def test_serpentine_grid_reverses_odd_rows_so_every_step_is_one_pitch() -> None:
    first = np.array([0.5, -0.1, 0.7])
    pitch = np.array([[0.0, 0.1, 0.0], [0.05, 0.0, 0.0]])
    points = hole_pattern(first, pitch, (3, 3), serpentine=True)
    expected = [
        [0.5, -0.1, 0.7], [0.5, 0.0, 0.7], [0.5, 0.1, 0.7],
        [0.55, 0.1, 0.7], [0.55, 0.0, 0.7], [0.55, -0.1, 0.7],
        [0.6, -0.1, 0.7], [0.6, 0.0, 0.7], [0.6, 0.1, 0.7],
    ]  # fmt: skip
    np.testing.assert_allclose(points, expected, rtol=0, atol=TOL_M)
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    np.testing.assert_allclose(steps, [0.1, 0.1, 0.05, 0.1, 0.1, 0.05, 0.1, 0.1], rtol=0, atol=TOL_M)


def test_line_with_a_spacing_that_divides_the_length_exactly() -> None:
    # 0.5 m / 0.025 m is 20.000000000000004 in floating point: still 20 steps.
    points = line_points(np.array([-0.25, 0.5, 0.975]), np.array([0.25, 0.5, 0.975]), 0.025)
    assert points.shape == (21, 3)
    np.testing.assert_allclose(points[:, 0], np.linspace(-0.25, 0.25, 21), rtol=0, atol=TOL_M)
    np.testing.assert_allclose(points[:, 1:], np.tile([0.5, 0.975], (21, 1)), rtol=0, atol=TOL_M)


def test_line_rounds_the_step_count_up_and_keeps_both_ends() -> None:
    start, end = np.array([0.0, 0.0, 0.0]), np.array([0.3, 0.4, 0.0])  # 0.5 m long
    points = line_points(start, end, 0.2)  # 2.5 steps → 3 steps of 0.5/3 m
    assert points.shape == (4, 3)
    np.testing.assert_array_equal(points[0], start)
    np.testing.assert_array_equal(points[-1], end)
    np.testing.assert_allclose(np.linalg.norm(np.diff(points, axis=0), axis=1), [0.5 / 3] * 3, rtol=0, atol=TOL_M)


def test_line_shorter_than_the_spacing_is_its_two_ends() -> None:
    points = line_points(np.array([0.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.01]), 1.0)
    np.testing.assert_array_equal(points, [[0.0, 0.0, 0.0], [0.0, 0.0, 0.01]])


def test_quarter_arc_about_z_by_hand() -> None:
    # Radius 0.1 m, 90° → arc length 0.1 π / 2 ≈ 0.157 m; spacing 0.08 m → 2 steps of 45°.
    points = arc_points(np.array([0.5, 0.0, 0.3]), np.array([0.6, 0.0, 0.3]), np.array([0.0, 0.0, 2.0]),
                        math.pi / 2, 0.08)  # fmt: skip
    h = 0.1 / math.sqrt(2)
    expected = [[0.6, 0.0, 0.3], [0.5 + h, h, 0.3], [0.5, 0.1, 0.3]]
    np.testing.assert_allclose(points, expected, rtol=0, atol=TOL_M)


def test_negative_angle_turns_clockwise() -> None:
    points = arc_points(np.array([0.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]),
                        -math.pi, 10.0)  # fmt: skip
    # π at a spacing of 10 m (> π m of arc): one step, straight to the far side.
    np.testing.assert_allclose(points, [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], rtol=0, atol=TOL_M)
    half = arc_points(np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]), -math.pi, 2.0)
    np.testing.assert_allclose(half[1], [0.0, -1.0, 0.0], rtol=0, atol=TOL_M)


def test_arc_in_a_tilted_plane_keeps_its_radius_and_plane() -> None:
    rng = np.random.default_rng(7)
    axis = rng.normal(size=3)
    unit = axis / np.linalg.norm(axis)
    radius_vector = np.cross(unit, rng.normal(size=3))
    centre = rng.normal(size=3)
    points = arc_points(centre, centre + radius_vector, axis, 2.0, 0.01)
    offsets = points - centre
    radius = np.linalg.norm(radius_vector)
    np.testing.assert_allclose(np.linalg.norm(offsets, axis=1), radius, rtol=0, atol=TOL_M)
    np.testing.assert_allclose(offsets @ unit, 0.0, rtol=0, atol=TOL_M)
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    step_angle = 2.0 / (len(points) - 1)
    np.testing.assert_allclose(chords, 2 * radius * math.sin(step_angle / 2), rtol=0, atol=TOL_M)
    assert radius * step_angle <= 0.01
    # The last point is the start turned by 2 rad (Rodrigues, written out independently).
    k = np.array([[0, -unit[2], unit[1]], [unit[2], 0, -unit[0]], [-unit[1], unit[0], 0]])
    turn = np.eye(3) + math.sin(2.0) * k + (1 - math.cos(2.0)) * k @ k
    np.testing.assert_allclose(points[-1], centre + turn @ radius_vector, rtol=0, atol=TOL_M)


@pytest.mark.parametrize(
    ("call", "field", "message"),
    [
        (lambda: arc_points(np.zeros(3), np.zeros(3), np.array([0, 0, 1.0]), 1.0, 0.1), "start_m", "zero radius"),
        (lambda: arc_points(np.zeros(3), np.array([1.0, 0, 0.1]), np.array([0, 0, 1.0]), 1.0, 0.1), "start_m",
         r"0\.1 m off the plane"),
        (lambda: arc_points(np.zeros(3), np.array([1.0, 0, 0]), np.zeros(3), 1.0, 0.1), "axis", "non-zero"),
        (lambda: line_points(np.ones(3), np.ones(3), 0.1), "end_m", "same point"),
        (lambda: line_points(np.zeros(3), np.array([1.0, 0, 0]), 1e-6), "spacing_m", f"more than {MAX_POINTS}"),
        (lambda: hole_row(np.zeros(3), np.ones(3), MAX_POINTS + 1), "count", f"1 to {MAX_POINTS}"),
        (lambda: hole_pattern(np.zeros(3), np.ones((2, 3)), (101, 100), False), "count", r"101 × 100"),
    ],
)  # fmt: skip
def test_generator_errors_name_their_argument(call: object, field: str, message: str) -> None:
    with pytest.raises(InputError, match=message) as caught:
        call()  # type: ignore[operator]
    assert caught.value.field == field
