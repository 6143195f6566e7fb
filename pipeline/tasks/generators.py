"""Pose generators: positions of hole rows, hole patterns, straight lines and circular arcs.

Every function returns the positions ``(n, 3)`` (m, base frame) in path order,
computed without a Python loop over the points. Sampled curves include both ends
and use equal steps no longer than the requested spacing: a segment of length
``L`` sampled at ``s`` has ``ceil(L / s)`` steps. Arguments a person got wrong
(a point on the arc's axis, too many points) raise
:class:`~pipeline.exceptions.InputError` whose ``field`` names the argument; the
task loader adds the file, line and pose.
"""

from __future__ import annotations

import math

import numpy as np

from pipeline.exceptions import InputError
from pipeline.types import FloatArray

MAX_POINTS = 10_000  # per generator, and per task
# A sampled curve's step count is ceil(L / s − this), so that L = 20 s exactly gives 20.
_STEP_ROUNDING = 1e-9
# How far (m) an arc's start may sit off the plane through the centre normal to the axis.
ARC_PLANE_TOLERANCE_M = 1e-6


def _vector(value: object, shape: tuple[int, ...] = (3,)) -> FloatArray:
    out = np.asarray(value, dtype=float)
    if out.shape != shape:
        raise ValueError(f"expected shape {shape}, got {out.shape}")
    return out


def _step_count(length_m: float, spacing_m: float, field: str) -> int:
    if not spacing_m > 0:
        raise InputError(f"the spacing must be positive (got {spacing_m})", field=field)
    ratio = length_m / spacing_m
    if ratio > MAX_POINTS - 1:
        raise InputError(
            f"{length_m:.6g} m at a spacing of {spacing_m:.6g} m makes more than {MAX_POINTS} points",
            field=field,
        )
    return max(1, math.ceil(ratio - _STEP_ROUNDING))


def hole_row(first_m: FloatArray, pitch_m: FloatArray, count: int) -> FloatArray:
    """``count`` points ``first_m + k pitch_m``, ``k = 0 … count − 1``, shape ``(count, 3)``."""
    first, pitch = _vector(first_m), _vector(pitch_m)
    if not 1 <= count <= MAX_POINTS:
        raise InputError(f"count must be 1 to {MAX_POINTS} (got {count})", field="count")
    out: FloatArray = first + np.arange(count)[:, None] * pitch
    return out


def hole_pattern(first_m: FloatArray, pitch_m: FloatArray, count: tuple[int, int], serpentine: bool) -> FloatArray:
    """A hole pattern of ``count[1]`` rows of ``count[0]`` points, row by row, shape ``(n, 3)``.

    The ``generate: grid:`` block of a task file (:class:`~pipeline.tasks.documents.GridModel`).

    Point ``(i, j)`` (``i`` along a row, ``j`` the row) is
    ``first_m + i pitch_m[0] + j pitch_m[1]``. With ``serpentine`` every odd row runs
    backwards, so consecutive points stay one pitch apart.
    """
    first, pitch = _vector(first_m), _vector(pitch_m, (2, 3))
    per_row, rows = count
    if not (per_row >= 1 and rows >= 1 and per_row * rows <= MAX_POINTS):
        raise InputError(f"the grid must have 1 to {MAX_POINTS} points (got {per_row} × {rows})", field="count")
    rows_index, along = np.divmod(np.arange(per_row * rows), per_row)
    if serpentine:
        along = np.where(rows_index % 2 == 1, per_row - 1 - along, along)
    out: FloatArray = first + along[:, None] * pitch[0] + rows_index[:, None] * pitch[1]
    return out


def line_points(start_m: FloatArray, end_m: FloatArray, spacing_m: float) -> FloatArray:
    """Points from ``start_m`` to ``end_m`` at equal steps ``<= spacing_m``, shape ``(n, 3)``."""
    start, end = _vector(start_m), _vector(end_m)
    length = float(np.linalg.norm(end - start))
    if length == 0.0:
        raise InputError("start_m and end_m are the same point", field="end_m")
    steps = _step_count(length, spacing_m, "spacing_m")
    t = np.arange(steps + 1) / steps
    out: FloatArray = start + t[:, None] * (end - start)
    out[-1] = end
    return out


def arc_points(
    centre_m: FloatArray, start_m: FloatArray, axis: FloatArray, angle_rad: float, spacing_m: float
) -> FloatArray:
    """Points of the arc from ``start_m`` turning by ``angle_rad`` about ``axis`` through ``centre_m``.

    The rotation follows the right-hand rule about the unit ``axis``; ``start_m``
    must lie in the plane through ``centre_m`` normal to ``axis`` (within
    :data:`ARC_PLANE_TOLERANCE_M`). Steps are equal in angle with an arc length
    ``<= spacing_m``; both ends are included. Shape ``(n, 3)``.
    """
    centre, start, direction = _vector(centre_m), _vector(start_m), _vector(axis)
    norm = float(np.linalg.norm(direction))
    if norm == 0.0:
        raise InputError("the axis must be non-zero", field="axis")
    unit = direction / norm
    radius_vector = start - centre
    off_plane = float(radius_vector @ unit)
    if abs(off_plane) > ARC_PLANE_TOLERANCE_M:
        raise InputError(
            f"start_m is {off_plane:.6g} m off the plane through centre_m normal to the axis "
            f"(tolerance {ARC_PLANE_TOLERANCE_M} m)",
            field="start_m",
        )
    radius = float(np.linalg.norm(radius_vector))
    if radius == 0.0:
        raise InputError("start_m is the centre: the arc has zero radius", field="start_m")
    if angle_rad == 0.0 or abs(angle_rad) > 2 * math.pi:
        raise InputError(f"the angle must be non-zero and at most one turn (got {angle_rad} rad)", field="angle_deg")
    steps = _step_count(radius * abs(angle_rad), spacing_m, "spacing_m")
    phi = angle_rad * np.arange(steps + 1) / steps
    c, s = np.cos(phi)[:, None], np.sin(phi)[:, None]
    # Rodrigues: the radius vector turned by φ about the unit axis.
    turned = c * radius_vector + s * np.cross(unit, radius_vector) + (1 - c) * off_plane * unit
    out: FloatArray = centre + turned
    return out
