"""Distance primitives of the compiled clearance model: scalar building blocks that numba compiles into
the kernels of :mod:`pipeline.collision.kernels`, and the batched segment–segment distance.

The building blocks take scalars (a numba call passing arrays costs many times the
arithmetic here). Their values never exceed the exact distance and are negative where a
segment enters a solid:

- segment–segment and point–segment distances, box and cylinder signed distance fields;
- :func:`segment_box`, the exact segment–box distance: the squared distance is a
  quadratic in the segment parameter between the points where the segment crosses a face
  plane, minimised in closed form on each piece;
- :func:`segment_cylinder`, the same between the crossings of the side and the end
  planes, except where both the side and an end are active: there a certified lower
  bound of the convex distance function (tangent lines, bisected until within
  :data:`~pipeline.collision.codes.TANGENT_TOL_M`).

numba's cache notices a change only in the file of a compiled entry point, so
:func:`drop_stale_cache` drops cached kernels whose dependencies are newer.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

import numba
import numpy as np

from pipeline.collision import codes
from pipeline.collision.codes import TANGENT_TOL_M
from pipeline.types import FloatArray


def drop_stale_cache(module: Path, *dependencies: Path) -> None:
    """Remove the numba cache of ``module``'s kernels when a file they compile in is newer: numba checks
    only the stamp of the entry point's own file (a documented limitation of its cache)."""
    newest = max(path.stat().st_mtime for path in dependencies)
    for index in (module.parent / "__pycache__").glob(f"{module.stem}.*.nbi"):
        try:
            if index.stat().st_mtime < newest:
                index.unlink()
        except OSError:  # another process removed or replaced it: numba recompiles either way
            pass


drop_stale_cache(Path(__file__), Path(codes.__file__))

_EPS = 1e-18
_BISECTIONS = 80

_F = TypeVar("_F", bound=Callable[..., Any])


def compiled(function: _F) -> _F:
    """Compiled by numba, cached in ``__pycache__``, without the GIL, IEEE arithmetic (no fast-math)."""
    return cast(_F, numba.njit(cache=True, nogil=True, fastmath=False)(function))


def inlined(function: _F) -> _F:
    """Compiled into each caller (numba's own inlining): a call passing arrays costs more than a small body."""
    return cast(_F, numba.njit(cache=True, nogil=True, fastmath=False, inline="always")(function))


@compiled
def _clip01(x: float) -> float:
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


@compiled
def segment_segment(
    px: float, py: float, pz: float, d1x: float, d1y: float, d1z: float,
    qx: float, qy: float, qz: float, d2x: float, d2y: float, d2z: float,
) -> float:  # fmt: skip
    """Distance between segments ``p + s d1`` and ``q + t d2`` (s, t in [0, 1]; either may be a point)."""
    rx, ry, rz = px - qx, py - qy, pz - qz
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * rx + d2y * ry + d2z * rz
    s, t = 0.0, 0.0
    if a <= _EPS:
        t = _clip01(f / e) if e > _EPS else 0.0
    else:
        c = d1x * rx + d1y * ry + d1z * rz
        if e <= _EPS:
            s = _clip01(-c / a)
        else:
            b = d1x * d2x + d1y * d2y + d1z * d2z
            denom = a * e - b * b
            s = _clip01((b * f - c * e) / denom) if denom > 1e-12 * a * e else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t, s = 0.0, _clip01(-c / a)
            elif t > 1.0:
                t, s = 1.0, _clip01((b - c) / a)
    gx, gy, gz = rx + s * d1x - t * d2x, ry + s * d1y - t * d2y, rz + s * d1z - t * d2z
    return math.sqrt(gx * gx + gy * gy + gz * gz)


@compiled
def box_sdf(x: float, y: float, z: float, hx: float, hy: float, hz: float) -> float:
    """Signed distance of point ``(x, y, z)`` (box frame) to the box ``|x| ≤ hx, |y| ≤ hy, |z| ≤ hz``."""
    gx, gy, gz = abs(x) - hx, abs(y) - hy, abs(z) - hz
    inside = max(gx, gy, gz)
    if inside <= 0.0:
        return inside
    ox, oy, oz = max(gx, 0.0), max(gy, 0.0), max(gz, 0.0)
    return math.sqrt(ox * ox + oy * oy + oz * oz)


@compiled
def cylinder_sdf(x: float, y: float, z: float, radius: float, half_length: float) -> float:
    """Signed distance of point ``(x, y, z)`` (cylinder frame) to ``x² + y² ≤ radius², |z| ≤ half_length``."""
    radial, axial = math.sqrt(x * x + y * y) - radius, abs(z) - half_length
    if radial <= 0.0 and axial <= 0.0:
        return max(radial, axial)
    radial, axial = max(radial, 0.0), max(axial, 0.0)
    return math.sqrt(radial * radial + axial * axial)


@inlined
def _add_breaks(a: float, d: float, level: float, ts: FloatArray, count: int) -> int:
    """Append to ``ts`` the parameters in (0, 1) where ``a + t d = ±level``; the new count."""
    if d != 0.0:
        for target in (level, -level):
            t = (target - a) / d
            if 0.0 < t < 1.0:
                ts[count] = t
                count += 1
    return count


@inlined
def _sort(ts: FloatArray, count: int) -> None:
    """Sort ``ts[:count]`` in place (a handful of values: insertion)."""
    for i in range(1, count):
        v, j = ts[i], i - 1
        while j >= 0 and ts[j] > v:
            ts[j + 1] = ts[j]
            j -= 1
        ts[j + 1] = v


@compiled
def segment_box(
    ax: float, ay: float, az: float, bx: float, by: float, bz: float, hx: float, hy: float, hz: float, ts: FloatArray
) -> float:
    """Distance from segment ``a``–``b`` (box frame) to the box ``|x| ≤ h``; negative where it enters the box."""
    axes = ((ax, bx - ax, hx), (ay, by - ay, hy), (az, bz - az, hz))
    ts[0], ts[1] = 0.0, 1.0
    count = 2
    for a, d, h in axes:
        count = _add_breaks(a, d, h, ts, count)
    _sort(ts, count)
    best = math.inf
    for j in range(count - 1):
        t0, t1 = ts[j], ts[j + 1]
        if t1 <= t0:
            continue
        tm = 0.5 * (t0 + t1)
        # On (t0, t1) each coordinate stays above, below or within its slab: the squared
        # distance is the sum over the ones outside of (x_k(t) ∓ h_k)², a quadratic in t.
        quad, lin, inside = 0.0, 0.0, -math.inf
        for a, d, h in axes:
            x = a + tm * d
            inside = max(inside, abs(x) - h)
            if abs(x) > h:
                quad += d * d
                lin += (a - math.copysign(h, x)) * d
        if inside <= 0.0:
            return inside  # the segment is in the box on this interval
        t = -lin / quad if quad > 0.0 else t0
        t = t0 if t < t0 else (t1 if t > t1 else t)
        total = 0.0
        for a, d, h in axes:
            x = a + tm * d
            if abs(x) > h:
                g = a + t * d - math.copysign(h, x)
                total += g * g
        best = min(best, total)
    return math.sqrt(best)


@compiled
def _rim_distance(
    ax: float, ay: float, az: float, dx: float, dy: float, dz: float, t: float, radius: float, half_length: float,
    side: float,
) -> tuple[float, float]:  # fmt: skip
    """Distance to a cylinder's rim at ``a + t d`` (beyond its side and its end ``side`` = ±1), and its slope."""
    x, y, z = ax + t * dx, ay + t * dy, az + t * dz
    rho = math.sqrt(x * x + y * y)
    radial, axial = rho - radius, side * z - half_length
    value = math.sqrt(radial * radial + axial * axial)
    if value <= 0.0 or rho <= 0.0:
        return 0.0, 0.0  # on the rim: touching
    return value, (radial * (x * dx + y * dy) / rho + axial * side * dz) / value


@compiled
def _rim_lower_bound(
    ax: float, ay: float, az: float, dx: float, dy: float, dz: float, t0: float, t1: float, radius: float,
    half_length: float, side: float,
) -> float:  # fmt: skip
    """A lower bound within :data:`TANGENT_TOL_M` of the convex rim distance's minimum on ``[t0, t1]``.

    A convex function lies above its tangents: where the slope changes sign between
    ``t0`` and ``t1`` the minimum is at least the two tangents' crossing; bisect until that
    is within the tolerance of the least value seen.
    """
    f0, g0 = _rim_distance(ax, ay, az, dx, dy, dz, t0, radius, half_length, side)
    if g0 >= 0.0:
        return f0
    f1, g1 = _rim_distance(ax, ay, az, dx, dy, dz, t1, radius, half_length, side)
    if g1 <= 0.0:
        return f1
    bound = f0
    for _ in range(_BISECTIONS):
        bound = f0 + g0 * ((f1 - f0 + g0 * t0 - g1 * t1) / (g0 - g1) - t0)
        if min(f0, f1) - bound <= TANGENT_TOL_M:
            break
        tm = 0.5 * (t0 + t1)
        fm, gm = _rim_distance(ax, ay, az, dx, dy, dz, tm, radius, half_length, side)
        if gm == 0.0:
            return fm
        if gm < 0.0:
            t0, f0, g0 = tm, fm, gm
        else:
            t1, f1, g1 = tm, fm, gm
    return bound


@compiled
def segment_cylinder(
    ax: float, ay: float, az: float, bx: float, by: float, bz: float, radius: float, half_length: float,
    ts: FloatArray,
) -> float:  # fmt: skip
    """Distance (a lower bound, see the module) from segment ``a``–``b`` (cylinder frame, axis z) to the
    cylinder ``x² + y² ≤ radius², |z| ≤ half_length``; negative where it enters it."""
    dx, dy, dz = bx - ax, by - ay, bz - az
    ts[0], ts[1] = 0.0, 1.0
    count = _add_breaks(az, dz, half_length, ts, 2)
    qa, qb = dx * dx + dy * dy, ax * dx + ay * dy
    disc = qb * qb - qa * (ax * ax + ay * ay - radius * radius)
    if qa > 0.0 and disc > 0.0:
        root = math.sqrt(disc)
        for t in ((-qb - root) / qa, (-qb + root) / qa):
            if 0.0 < t < 1.0:
                ts[count] = t
                count += 1
    _sort(ts, count)
    best = math.inf
    for j in range(count - 1):
        t0, t1 = ts[j], ts[j + 1]
        if t1 <= t0:
            continue
        tm = 0.5 * (t0 + t1)
        xm, ym, zm = ax + tm * dx, ay + tm * dy, az + tm * dz
        radial = math.sqrt(xm * xm + ym * ym) - radius
        axial = abs(zm) - half_length
        side = 1.0 if zm >= 0.0 else -1.0
        if radial <= 0.0 and axial <= 0.0:
            return float(max(radial, axial))  # the segment is in the cylinder on this interval
        if radial <= 0.0:  # beyond an end, within the radius: the height above it, linear in t
            value = min(side * (az + t0 * dz), side * (az + t1 * dz)) - half_length
        elif axial <= 0.0:  # beside the side: ρ(t) − radius, ρ² a quadratic in t
            t = -qb / qa if qa > 0.0 else t0
            t = t0 if t < t0 else (t1 if t > t1 else t)
            x, y = ax + t * dx, ay + t * dy
            value = math.sqrt(x * x + y * y) - radius
        else:
            value = _rim_lower_bound(ax, ay, az, dx, dy, dz, t0, t1, radius, half_length, side)
        best = min(best, value)
    return best


@inlined
def local_point(
    x: float, y: float, z: float, rot: FloatArray, origin: FloatArray, o: int
) -> tuple[float, float, float]:
    """``rot[o]ᵀ (x − origin[o])``: a base-frame point in obstacle ``o``'s frame."""
    dx, dy, dz = x - origin[o, 0], y - origin[o, 1], z - origin[o, 2]
    return (
        rot[o, 0, 0] * dx + rot[o, 1, 0] * dy + rot[o, 2, 0] * dz,
        rot[o, 0, 1] * dx + rot[o, 1, 1] * dy + rot[o, 2, 1] * dz,
        rot[o, 0, 2] * dx + rot[o, 1, 2] * dy + rot[o, 2, 2] * dz,
    )


@compiled
def point_segment(px: float, py: float, pz: float, ax: float, ay: float, az: float, dx: float, dy: float,
                   dz: float) -> float:  # fmt: skip
    """Distance from point ``p`` to segment ``a + t d`` (t in [0, 1])."""
    wx, wy, wz = px - ax, py - ay, pz - az
    dd = dx * dx + dy * dy + dz * dz
    t = _clip01((wx * dx + wy * dy + wz * dz) / dd) if dd > _EPS else 0.0
    gx, gy, gz = wx - t * dx, wy - t * dy, wz - t * dz
    return math.sqrt(gx * gx + gy * gy + gz * gz)


@compiled
def segment_distances(p1: FloatArray, q1: FloatArray, p2: FloatArray, q2: FloatArray, out: FloatArray) -> None:
    """Distances ``out (K,)`` between segments ``p1[k]``–``q1[k]`` and ``p2[k]``–``q2[k]`` (``(K, 3)`` each)."""
    for k in range(out.shape[0]):
        out[k] = segment_segment(
            p1[k, 0], p1[k, 1], p1[k, 2], q1[k, 0] - p1[k, 0], q1[k, 1] - p1[k, 1], q1[k, 2] - p1[k, 2],
            p2[k, 0], p2[k, 1], p2[k, 2], q2[k, 0] - p2[k, 0], q2[k, 1] - p2[k, 1], q2[k, 2] - p2[k, 2],
        )  # fmt: skip


def segment_segment_distance(p1: FloatArray, q1: FloatArray, p2: FloatArray, q2: FloatArray) -> FloatArray:
    """Distance between segments ``p1``–``q1`` and ``p2``–``q2`` (``(..., 3)`` each, broadcast; m)."""
    arrays = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (p1, q1, p2, q2)))
    lead = arrays[0].shape[:-1]
    p1f, q1f, p2f, q2f = (np.ascontiguousarray(x.reshape(-1, 3)) for x in arrays)
    out = np.empty(p1f.shape[0])
    segment_distances(p1f, q1f, p2f, q2f, out)
    return out.reshape(lead)
