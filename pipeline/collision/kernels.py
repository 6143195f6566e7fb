"""Compiled kernels of the batched clearance model: link frames, capsule placement, bounds and pair values.

Every kernel is compiled by numba (``cache=True``: compiled once, then loaded from
``__pycache__``) and loops over the configurations itself, so one call evaluates a
whole batch ``q (N, n)`` (rad) without Python in the loop. Every array is float64 or
int64 and C-contiguous, so each entry point has one compiled signature.

One module on purpose, longer than most for it: numba's cache notices a change only in
the file of the compiled entry point, so every function the entry points call lives here.

The model (all lengths m, base frame unless stated):

- ``joint_rot (n, 3, 3)``, ``joint_pos (n, 3)``: the joint origins (parent frame);
  frame ``i`` of link ``i`` is ``R_i = R_{i−1} · joint_rot[i−1] · Rz(q_{i−1})``,
  ``p_i = p_{i−1} + R_{i−1} · joint_pos[i−1]``; frame 0 is the base.
- ``body_frame (M,)``, ``body_ends (M, 2, 3)`` (segment ends in that frame) and
  ``body_size (M, 3)``: radius ``r``, half segment length ``ℓ`` and bounding-sphere
  radius ``ρ = ℓ + r`` about the segment midpoint ``c``.
- ``pairs (P, 2)``: rows ``< n_self`` hold two bodies, the others a body and an obstacle.
- obstacles: ``obst_kind (O,)`` (:data:`HALFSPACE` … :data:`MESH`), ``obst_rot (O, 3, 3)``
  and ``obst_origin (O, 3)`` (its own frame: ``x = R · local + origin``), ``obst_size
  (O, 3)`` (a box's half sides — for a mesh the half sides of its vertices' box, which
  holds the hull —, a cylinder's radius and half length about its z axis, a sphere's
  radius, a half-space's outward normal), ``obst_ball (O, 5)``: a centre, an outer radius
  (the ball holds the obstacle) and an inner one (the ball lies in it), and for a
  half-space ``obst_ball[o, 3]`` its offset (inside: ``normal · x ≤ offset``).
- ``pair_radii (P, 2)``: what a pair's lower and upper bound subtract from its gap — the
  two bounding-sphere radii and the two radii (self pairs), the body's ``ρ`` plus the
  obstacle's outer radius and its ``r`` plus the inner one (environment pairs), ``(r, r)``
  for a half-space, whose gap is the exact height of the nearer segment end.

Pair values never exceed the exact signed distance of separated solids and are
negative for penetrating ones: capsule–capsule, –sphere and –half-space are closed
forms; capsule–box (and a mesh's box) the exact segment–box distance less ``r`` (the
squared distance is a quadratic in the segment parameter between the points where the
segment crosses a face plane); capsule–cylinder the same between the crossings of the
side and the end planes, except where both the side and an end are active: there a
certified lower bound of the convex distance function (tangent lines, bisected until
within :data:`TANGENT_TOL_M`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba
import numpy as np

from pipeline.collision.codes import CYLINDER, HALFSPACE, MESH, SPHERE, TANGENT_TOL_M
from pipeline.types import FloatArray, IntArray

_EPS = 1e-18
_BISECTIONS = 80

_F = TypeVar("_F", bound=Callable[..., Any])


def _compiled(function: _F) -> _F:
    return cast(_F, numba.njit(cache=True, nogil=True, fastmath=False)(function))


def _inlined(function: _F) -> _F:
    """Compiled into each caller (numba's own inlining): a call passing arrays costs more than a small body."""
    return cast(_F, numba.njit(cache=True, nogil=True, fastmath=False, inline="always")(function))


# The per-pair work is written out in the kernels' loops, and the building blocks they call
# per pair take scalars: a call passing arrays costs many times the arithmetic here.


@_inlined
def _frames(
    q: FloatArray, row: int, joint_rot: FloatArray, joint_pos: FloatArray, rot: FloatArray, pos: FloatArray
) -> None:
    """World frames ``rot (n + 1, 3, 3)``, ``pos (n + 1, 3)`` of the base and the links at ``q[row] (n,)``."""
    for r in range(3):
        for c in range(3):
            rot[0, r, c] = 1.0 if r == c else 0.0
        pos[0, r] = 0.0
    for i in range(joint_rot.shape[0]):
        cq, sq = math.cos(q[row, i]), math.sin(q[row, i])
        for r in range(3):
            p, f0, f1, f2 = 0.0, 0.0, 0.0, 0.0
            for k in range(3):
                w = rot[i, r, k]
                p += w * joint_pos[i, k]
                f0 += w * joint_rot[i, k, 0]
                f1 += w * joint_rot[i, k, 1]
                f2 += w * joint_rot[i, k, 2]
            pos[i + 1, r] = pos[i, r] + p
            rot[i + 1, r, 0] = f0 * cq + f1 * sq
            rot[i + 1, r, 1] = f1 * cq - f0 * sq
            rot[i + 1, r, 2] = f2


@_inlined
def _configuration(
    q: FloatArray, row: int, joint_rot: FloatArray, joint_pos: FloatArray, body_frame: IntArray,
    body_ends: FloatArray, rot: FloatArray, pos: FloatArray, ends: FloatArray, mid: FloatArray,
) -> bool:  # fmt: skip
    """Place the bodies at ``q[row]``: ends ``(M, 2, 3)``, midpoints ``(3, M)``; ``False`` for a non-finite ``q``."""
    for i in range(q.shape[1]):
        if not math.isfinite(q[row, i]):
            return False
    _frames(q, row, joint_rot, joint_pos, rot, pos)
    for m in range(body_frame.shape[0]):
        f = body_frame[m]
        for e in range(2):
            x, y, z = body_ends[m, e, 0], body_ends[m, e, 1], body_ends[m, e, 2]
            for r in range(3):
                ends[m, e, r] = pos[f, r] + rot[f, r, 0] * x + rot[f, r, 1] * y + rot[f, r, 2] * z
        for r in range(3):
            mid[r, m] = 0.5 * (ends[m, 0, r] + ends[m, 1, r])
    return True


@_compiled
def _clip01(x: float) -> float:
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


@_compiled
def _segment_segment(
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


@_compiled
def _box_sdf(x: float, y: float, z: float, hx: float, hy: float, hz: float) -> float:
    """Signed distance of point ``(x, y, z)`` (box frame) to the box ``|x| ≤ hx, |y| ≤ hy, |z| ≤ hz``."""
    gx, gy, gz = abs(x) - hx, abs(y) - hy, abs(z) - hz
    inside = max(gx, gy, gz)
    if inside <= 0.0:
        return inside
    ox, oy, oz = max(gx, 0.0), max(gy, 0.0), max(gz, 0.0)
    return math.sqrt(ox * ox + oy * oy + oz * oz)


@_compiled
def _cylinder_sdf(x: float, y: float, z: float, radius: float, half_length: float) -> float:
    """Signed distance of point ``(x, y, z)`` (cylinder frame) to ``x² + y² ≤ radius², |z| ≤ half_length``."""
    radial, axial = math.sqrt(x * x + y * y) - radius, abs(z) - half_length
    if radial <= 0.0 and axial <= 0.0:
        return max(radial, axial)
    radial, axial = max(radial, 0.0), max(axial, 0.0)
    return math.sqrt(radial * radial + axial * axial)


@_inlined
def _add_breaks(a: float, d: float, level: float, ts: FloatArray, count: int) -> int:
    """Append to ``ts`` the parameters in (0, 1) where ``a + t d = ±level``; the new count."""
    if d != 0.0:
        for target in (level, -level):
            t = (target - a) / d
            if 0.0 < t < 1.0:
                ts[count] = t
                count += 1
    return count


@_inlined
def _sort(ts: FloatArray, count: int) -> None:
    """Sort ``ts[:count]`` in place (a handful of values: insertion)."""
    for i in range(1, count):
        v, j = ts[i], i - 1
        while j >= 0 and ts[j] > v:
            ts[j + 1] = ts[j]
            j -= 1
        ts[j + 1] = v


@_compiled
def _segment_box(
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


@_compiled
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


@_compiled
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


@_compiled
def _segment_cylinder(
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


@_inlined
def _local_point(
    x: float, y: float, z: float, rot: FloatArray, origin: FloatArray, o: int
) -> tuple[float, float, float]:
    """``rot[o]ᵀ (x − origin[o])``: a base-frame point in obstacle ``o``'s frame."""
    dx, dy, dz = x - origin[o, 0], y - origin[o, 1], z - origin[o, 2]
    return (
        rot[o, 0, 0] * dx + rot[o, 1, 0] * dy + rot[o, 2, 0] * dz,
        rot[o, 0, 1] * dx + rot[o, 1, 1] * dy + rot[o, 2, 1] * dz,
        rot[o, 0, 2] * dx + rot[o, 1, 2] * dy + rot[o, 2, 2] * dz,
    )


@_compiled
def _point_segment(px: float, py: float, pz: float, ax: float, ay: float, az: float, dx: float, dy: float,
                   dz: float) -> float:  # fmt: skip
    """Distance from point ``p`` to segment ``a + t d`` (t in [0, 1])."""
    wx, wy, wz = px - ax, py - ay, pz - az
    dd = dx * dx + dy * dy + dz * dz
    t = _clip01((wx * dx + wy * dy + wz * dz) / dd) if dd > _EPS else 0.0
    gx, gy, gz = wx - t * dx, wy - t * dy, wz - t * dz
    return math.sqrt(gx * gx + gy * gy + gz * gz)


@_compiled
def clearance(
    q: FloatArray, joint_rot: FloatArray, joint_pos: FloatArray, body_frame: IntArray, body_ends: FloatArray,
    body_size: FloatArray, pairs: IntArray, n_self: int, obst_kind: IntArray, obst_rot: FloatArray,
    obst_origin: FloatArray, obst_size: FloatArray, obst_ball: FloatArray, pair_radii: FloatArray,
    distance: FloatArray, pair: IntArray, values: FloatArray, placed: FloatArray,
) -> None:  # fmt: skip
    """The smallest pair value ``distance (N,)`` and its pair ``pair (N,)`` of configurations ``q (N, n)``.

    Every pair first gets bounding-sphere bounds (a half-space its exact value); ``U``, the
    least upper bound, bounds the minimum. The pairs whose lower bound is at most ``U`` are
    refined in increasing order of it, against a threshold that falls to the least value
    or upper bound found so far. A box or cylinder pair is first bounded by its midpoint's
    signed distance (the field is 1-Lipschitz; the segment lies within ``ℓ`` of its
    midpoint), then valued exactly. A pair whose lower bound exceeds the threshold is
    skipped: the threshold ends at or above the result, so it cannot be the minimum.
    NaN / −1 for a non-finite ``q``.

    ``values (N, P)``, when it has rows, gets the value of every pair, all refined (no
    pruning); ``placed (N, M, 2, 3)``, when it has rows, the bodies' segment ends (base
    frame, m). Pass ``(0, P)`` and ``(0, M, 2, 3)`` otherwise.
    """
    n, m, p, n_obst = joint_rot.shape[0], body_frame.shape[0], pairs.shape[0], obst_kind.shape[0]
    every, place = values.shape[0] > 0, placed.shape[0] > 0
    rot, pos = np.empty((n + 1, 3, 3)), np.empty((n + 1, 3))
    ends, mid = np.empty((m, 2, 3)), np.empty((3, m))
    obst_gap = np.empty((n_obst, m))
    lower, order, ts = np.empty(p), np.empty(p, dtype=np.int64), np.empty(8)
    for row in range(q.shape[0]):
        distance[row], pair[row] = math.nan, -1
        if not _configuration(q, row, joint_rot, joint_pos, body_frame, body_ends, rot, pos, ends, mid):
            for k in range(values.shape[1] if every else 0):
                values[row, k] = math.nan
            for b in range(m if place else 0):  # element by element: a slice assignment compiles slowly
                for e in range(2):
                    for a in range(3):
                        placed[row, b, e, a] = math.nan
            continue
        for b in range(m if place else 0):
            for e in range(2):
                for a in range(3):
                    placed[row, b, e, a] = ends[b, e, a]
        # Gaps from every body's bounding sphere to every obstacle's ball, dense and contiguous
        # (vectorised); to a half-space its exact height. Then one uniform pass over the pairs.
        for o in range(n_obst):
            cx, cy, cz = obst_ball[o, 0], obst_ball[o, 1], obst_ball[o, 2]
            if obst_kind[o] == HALFSPACE:
                nx, ny, nz = obst_size[o, 0], obst_size[o, 1], obst_size[o, 2]
                for b in range(m):
                    h0 = nx * ends[b, 0, 0] + ny * ends[b, 0, 1] + nz * ends[b, 0, 2]
                    h1 = nx * ends[b, 1, 0] + ny * ends[b, 1, 1] + nz * ends[b, 1, 2]
                    obst_gap[o, b] = min(h0, h1) - obst_ball[o, 3]  # radii (r, r): the exact value
            else:
                for b in range(m):
                    dx, dy, dz = mid[0, b] - cx, mid[1, b] - cy, mid[2, b] - cz
                    obst_gap[o, b] = math.sqrt(dx * dx + dy * dy + dz * dz)
        upper = math.inf
        for k in range(n_self):
            i, j = pairs[k, 0], pairs[k, 1]
            dx, dy, dz = mid[0, i] - mid[0, j], mid[1, i] - mid[1, j], mid[2, i] - mid[2, j]
            gap = math.sqrt(dx * dx + dy * dy + dz * dz)
            lower[k] = gap - pair_radii[k, 0]
            up = gap - pair_radii[k, 1]
            upper = up if up < upper else upper
        for k in range(n_self, p):
            gap = obst_gap[pairs[k, 1], pairs[k, 0]]
            lower[k] = gap - pair_radii[k, 0]
            up = gap - pair_radii[k, 1]
            upper = up if up < upper else upper
        count = 0
        for k in range(p):
            if every:
                order[count] = k
                count += 1
            elif lower[k] <= upper:  # a candidate, inserted in order of its lower bound (they are few)
                c = count
                while c > 0 and lower[order[c - 1]] > lower[k]:
                    order[c] = order[c - 1]
                    c -= 1
                order[c] = k
                count += 1
        best, arg, threshold = math.inf, -1, math.inf if every else upper
        for c in range(count):
            k = order[c]
            if lower[k] > threshold:
                break
            i, j = pairs[k, 0], pairs[k, 1]
            r = body_size[i, 0]
            ax, ay, az = ends[i, 0, 0], ends[i, 0, 1], ends[i, 0, 2]
            dx, dy, dz = ends[i, 1, 0] - ax, ends[i, 1, 1] - ay, ends[i, 1, 2] - az
            value, up = math.inf, math.inf
            kind = obst_kind[j] if k >= n_self else -1
            if kind < 0:
                bx, by, bz = ends[j, 0, 0], ends[j, 0, 1], ends[j, 0, 2]
                value = _segment_segment(ax, ay, az, dx, dy, dz, bx, by, bz, ends[j, 1, 0] - bx, ends[j, 1, 1] - by,
                                         ends[j, 1, 2] - bz) - r - body_size[j, 0]  # fmt: skip
                up = value
            elif kind == HALFSPACE:
                value = up = lower[k]
            elif kind == SPHERE:
                value = _point_segment(obst_ball[j, 0], obst_ball[j, 1], obst_ball[j, 2], ax, ay, az, dx, dy, dz)
                value = up = value - obst_ball[j, 3] - r
            else:
                lx, ly, lz = _local_point(mid[0, i], mid[1, i], mid[2, i], obst_rot, obst_origin, j)
                if kind == CYLINDER:
                    centre = _cylinder_sdf(lx, ly, lz, obst_size[j, 0], obst_size[j, 1])
                else:
                    centre = _box_sdf(lx, ly, lz, obst_size[j, 0], obst_size[j, 1], obst_size[j, 2])
                if centre - body_size[i, 1] - r <= threshold:
                    if kind != MESH:  # a mesh's box holds its hull: no upper bound from it
                        up = centre - r
                    la = _local_point(ends[i, 0, 0], ends[i, 0, 1], ends[i, 0, 2], obst_rot, obst_origin, j)
                    lb = _local_point(ends[i, 1, 0], ends[i, 1, 1], ends[i, 1, 2], obst_rot, obst_origin, j)
                    if kind == CYLINDER:
                        segment = _segment_cylinder(*la, *lb, obst_size[j, 0], obst_size[j, 1], ts)
                    else:
                        segment = _segment_box(*la, *lb, obst_size[j, 0], obst_size[j, 1], obst_size[j, 2], ts)
                    value = min(segment - r, up)
            if every:
                values[row, k] = value
            else:
                threshold = min(threshold, up, value)
            if value < best:
                best, arg = value, k
        if arg < 0 and count > 0:  # only by rounding (a bound an ulp above the threshold): take the least bound
            arg = order[0]
            best = lower[arg]
        distance[row], pair[row] = best, arg


@_compiled
def segment_distances(p1: FloatArray, q1: FloatArray, p2: FloatArray, q2: FloatArray, out: FloatArray) -> None:
    """Distances ``out (K,)`` between segments ``p1[k]``–``q1[k]`` and ``p2[k]``–``q2[k]`` (``(K, 3)`` each)."""
    for k in range(out.shape[0]):
        out[k] = _segment_segment(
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
