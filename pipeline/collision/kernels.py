"""Compiled kernels of the batched clearance model: link frames, capsule placement, pruning and pair values.

Every kernel is compiled by numba (``cache=True``: compiled once, then loaded from
``__pycache__``) and loops over the configurations itself, so one call evaluates a
whole batch ``q (N, n)`` (rad) without Python in the loop. Every array is float64 or
int64 and C-contiguous, so each entry point has one compiled signature. The distance
building blocks are in :mod:`pipeline.collision.primitives`.

The model (all lengths m, base frame unless stated):

- ``joint_rot (n, 3, 3)``, ``joint_pos (n, 3)``: the joint origins (parent frame);
  frame ``i`` of link ``i`` is ``R_i = R_{i−1} · joint_rot[i−1] · Rz(q_{i−1})``,
  ``p_i = p_{i−1} + R_{i−1} · joint_pos[i−1]``; frame 0 is the base. ``joint_col (n, 3)``:
  for an origin rotation that is a signed permutation (the iiwa's quarter turns), the row
  of column ``c``'s one non-zero entry, so ``R_{i−1} · joint_rot[i−1]`` is a reordering of
  ``R_{i−1}``'s columns with signs (exact: signs applied, nothing summed); −1 for
  any other rotation, which is multiplied out.
- ``body_frame (M,)`` (non-decreasing), ``body_ends (M, 2, 3)`` (segment ends in that
  frame) and ``body_size (M, 3)``: radius ``r``, half segment length ``ℓ`` and
  bounding-sphere radius ``ρ = ℓ + r`` about the segment midpoint.
- ``pairs (P, 2)``: rows ``< n_self`` hold two bodies, the others a body and an obstacle.
- obstacles: ``obst_kind (O,)`` (:data:`~pipeline.collision.codes.HALFSPACE` …
  :data:`~pipeline.collision.codes.MESH`), ``obst_rot (O, 3, 3)`` and ``obst_origin
  (O, 3)`` (its own frame: ``x = R · local + origin``), ``obst_size (O, 3)`` (a box's
  half sides — for a mesh the half sides of its vertices' box, which holds the hull —,
  a cylinder's radius and half length about its z axis, a sphere's radius, a
  half-space's outward normal), ``obst_ball (O, 4)``: a centre and a radius of a ball
  holding the obstacle; for a half-space ``obst_ball[o, 3]`` is its offset (inside:
  ``normal · x ≤ offset``).

Pair values never exceed the exact signed distance of separated solids and are
negative for penetrating ones: capsule–capsule, –sphere and –half-space are closed
forms; capsule–box (and a mesh's box) the exact segment–box distance less ``r``;
capsule–cylinder exact or, on a rim, a certified lower bound within
:data:`~pipeline.collision.codes.TANGENT_TOL_M` (see the primitives).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TypeVar, cast

import numba
import numpy as np

from pipeline.collision import codes, primitives
from pipeline.collision.codes import CYLINDER, HALFSPACE, MESH, SPHERE
from pipeline.collision.primitives import (
    box_sdf,
    compiled,
    cylinder_sdf,
    inlined,
    local_point,
    point_segment,
    segment_box,
    segment_cylinder,
    segment_segment,
)
from pipeline.types import FloatArray, IntArray

primitives.drop_stale_cache(Path(__file__), Path(primitives.__file__), Path(codes.__file__))

_F = TypeVar("_F")


def _parallel(function: _F) -> _F:
    """Compiled with its ``numba.prange`` loop spread over numba's threads."""
    return cast(_F, numba.njit(cache=True, nogil=True, fastmath=False, parallel=True)(function))


def _half_pi_parts() -> tuple[float, float]:
    """π/2 as a high part with 33 significant bits (``k · high`` is exact for ``|k| < 2^20``) and the rest;
    the rest adds π/2 − float(π/2), which is float(cos(float(π/2)))."""
    bits = int(np.array([math.pi / 2]).view(np.int64)[0]) & ~((1 << 20) - 1)
    high = float(np.array([bits], dtype=np.int64).view(np.float64)[0])
    return high, (math.pi / 2 - high) + math.cos(math.pi / 2)


_HALF_PI_HIGH, _HALF_PI_LOW = _half_pi_parts()
# Taylor coefficients on |r| ≤ π/4, highest first: the first omitted terms are below 1e-17.
_SIN = tuple((-1.0) ** k / math.factorial(2 * k + 1) for k in range(8, -1, -1))
_COS = tuple((-1.0) ** k / math.factorial(2 * k) for k in range(8, -1, -1))


@inlined
def _sin_cos(x: float) -> tuple[float, float]:
    """``(sin x, cos x)`` to about an ulp for ``|x| < 1e5``: x − k π/2 reduced to |r| ≤ π/4, two polynomials,
    and the quadrant chosen without branches (so that a loop of these vectorises)."""
    k = math.floor(x * (2.0 / math.pi) + 0.5)
    r = (x - k * _HALF_PI_HIGH) - k * _HALF_PI_LOW
    r2 = r * r
    s, c = 0.0, 0.0
    for a in _SIN:
        s = s * r2 + a
    for a in _COS:
        c = c * r2 + a
    s *= r
    quadrant = k - 4.0 * math.floor(0.25 * k)
    odd = (quadrant == 1.0) | (quadrant == 3.0)
    sine, cosine = (c, s) if odd else (s, c)
    sine = -sine if quadrant >= 2.0 else sine
    cosine = -cosine if (quadrant == 1.0) | (quadrant == 2.0) else cosine
    return sine, cosine


@inlined
def _trig(q: FloatArray, start: int, stop: int, sines: FloatArray, cosines: FloatArray) -> None:
    """Sines and cosines of ``q[start:stop]`` into ``sines``, ``cosines`` (flat, row-major), the library's
    where ``|q| ≥ 1e5`` (the reduction would lose digits there)."""
    flat, offset = q.reshape(q.size), start * q.shape[1]
    for t in range(offset, stop * q.shape[1]):
        sines[t - offset], cosines[t - offset] = _sin_cos(flat[t])
    for t in range(offset, stop * q.shape[1]):
        if not abs(flat[t]) < 1e5:
            sines[t - offset], cosines[t - offset] = math.sin(flat[t]), math.cos(flat[t])


@inlined
def _column(c: int, a0: float, a1: float, a2: float) -> float:
    """Entry ``c`` of ``(a0, a1, a2)``."""
    return a0 if c == 0 else (a1 if c == 1 else a2)


@inlined
def _configuration(
    q: FloatArray, row: int, sines: FloatArray, cosines: FloatArray, first: int, joint_rot: FloatArray,
    joint_pos: FloatArray, joint_col: IntArray, body_frame: IntArray, body_ends: FloatArray, group_frame: IntArray,
    group_sphere: FloatArray, ends: FloatArray, mid: FloatArray, centre: FloatArray,
) -> bool:  # fmt: skip
    """Place the bodies at ``q[row] (n,)``: segment ends ``(M, 2, 3)``, midpoints ``(3, M)`` and the group
    balls' centres ``(G, 3)`` (base frame, m); ``False`` for a non-finite ``q``. ``sines``, ``cosines``
    hold the joint angles' from index ``first``; bodies and groups are in increasing order of frame.

    Frame ``i`` is ``R_i = R_{i−1} · joint_rot[i−1] · Rz(q_{i−1})``, ``p_i = p_{i−1} + R_{i−1} ·
    joint_pos[i−1]`` (frame 0: the base), carried in scalars from one joint to the next."""
    n = joint_rot.shape[0]
    for i in range(n):
        if not math.isfinite(q[row, i]):
            return False
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    px, py, pz = 0.0, 0.0, 0.0
    b, g = 0, 0
    for f in range(n + 1):
        if f > 0:
            i, a, o = f - 1, joint_rot, joint_pos
            sq, cq = sines[first + f - 1], cosines[first + f - 1]
            px += r00 * o[i, 0] + r01 * o[i, 1] + r02 * o[i, 2]
            py += r10 * o[i, 0] + r11 * o[i, 1] + r12 * o[i, 2]
            pz += r20 * o[i, 0] + r21 * o[i, 1] + r22 * o[i, 2]
            c0, c1, c2 = joint_col[i, 0], joint_col[i, 1], joint_col[i, 2]
            if c0 >= 0:  # a signed permutation: columns reordered, signs applied
                s0, s1, s2 = a[i, c0, 0], a[i, c1, 1], a[i, c2, 2]
                m00, m01, m02 = (
                    s0 * _column(c0, r00, r01, r02),
                    s1 * _column(c1, r00, r01, r02),
                    s2 * _column(c2, r00, r01, r02),
                )
                m10, m11, m12 = (
                    s0 * _column(c0, r10, r11, r12),
                    s1 * _column(c1, r10, r11, r12),
                    s2 * _column(c2, r10, r11, r12),
                )
                m20, m21, m22 = (
                    s0 * _column(c0, r20, r21, r22),
                    s1 * _column(c1, r20, r21, r22),
                    s2 * _column(c2, r20, r21, r22),
                )
            else:
                m00 = r00 * a[i, 0, 0] + r01 * a[i, 1, 0] + r02 * a[i, 2, 0]
                m01 = r00 * a[i, 0, 1] + r01 * a[i, 1, 1] + r02 * a[i, 2, 1]
                m02 = r00 * a[i, 0, 2] + r01 * a[i, 1, 2] + r02 * a[i, 2, 2]
                m10 = r10 * a[i, 0, 0] + r11 * a[i, 1, 0] + r12 * a[i, 2, 0]
                m11 = r10 * a[i, 0, 1] + r11 * a[i, 1, 1] + r12 * a[i, 2, 1]
                m12 = r10 * a[i, 0, 2] + r11 * a[i, 1, 2] + r12 * a[i, 2, 2]
                m20 = r20 * a[i, 0, 0] + r21 * a[i, 1, 0] + r22 * a[i, 2, 0]
                m21 = r20 * a[i, 0, 1] + r21 * a[i, 1, 1] + r22 * a[i, 2, 1]
                m22 = r20 * a[i, 0, 2] + r21 * a[i, 1, 2] + r22 * a[i, 2, 2]
            r00, r01, r02 = m00 * cq + m01 * sq, m01 * cq - m00 * sq, m02
            r10, r11, r12 = m10 * cq + m11 * sq, m11 * cq - m10 * sq, m12
            r20, r21, r22 = m20 * cq + m21 * sq, m21 * cq - m20 * sq, m22
        while b < body_frame.shape[0] and body_frame[b] == f:
            for e in range(2):
                x, y, z = body_ends[b, e, 0], body_ends[b, e, 1], body_ends[b, e, 2]
                ends[b, e, 0] = px + r00 * x + r01 * y + r02 * z
                ends[b, e, 1] = py + r10 * x + r11 * y + r12 * z
                ends[b, e, 2] = pz + r20 * x + r21 * y + r22 * z
            for r in range(3):
                mid[r, b] = 0.5 * (ends[b, 0, r] + ends[b, 1, r])
            b += 1
        while g < group_frame.shape[0] and group_frame[g] == f:
            s = group_sphere[g, 0]
            centre[g, 0], centre[g, 1], centre[g, 2] = px + s * r02, py + s * r12, pz + s * r22
            g += 1
    return True


@inlined
def _near_value(
    k: int, pairs: IntArray, n_self: int, body_size: FloatArray, obst_kind: IntArray, obst_size: FloatArray,
    obst_ball: FloatArray, ends: FloatArray,
) -> float:  # fmt: skip
    """The value of a self, half-space or sphere pair ``k`` (closed forms)."""
    i, j = pairs[k, 0], pairs[k, 1]
    r = body_size[i, 0]
    ax, ay, az = ends[i, 0, 0], ends[i, 0, 1], ends[i, 0, 2]
    dx, dy, dz = ends[i, 1, 0] - ax, ends[i, 1, 1] - ay, ends[i, 1, 2] - az
    if k < n_self:
        bx, by, bz = ends[j, 0, 0], ends[j, 0, 1], ends[j, 0, 2]
        value: float = segment_segment(ax, ay, az, dx, dy, dz, bx, by, bz, ends[j, 1, 0] - bx, ends[j, 1, 1] - by,
                                       ends[j, 1, 2] - bz) - r - body_size[j, 0]  # fmt: skip
    elif obst_kind[j] == HALFSPACE:
        nx, ny, nz = obst_size[j, 0], obst_size[j, 1], obst_size[j, 2]
        h0 = nx * ax + ny * ay + nz * az
        value = min(h0, h0 + nx * dx + ny * dy + nz * dz) - obst_ball[j, 3] - r
    else:
        value = point_segment(obst_ball[j, 0], obst_ball[j, 1], obst_ball[j, 2], ax, ay, az, dx, dy, dz) - (
            obst_ball[j, 3] + r
        )
    return value


@inlined
def _centre_value(
    i: int, j: int, obst_kind: IntArray, obst_rot: FloatArray, obst_origin: FloatArray, obst_size: FloatArray,
    mid: FloatArray,
) -> float:  # fmt: skip
    """Signed distance of body ``i``'s midpoint to box, cylinder or mesh box ``j`` (1-Lipschitz: the
    segment lies within ``ℓ`` of it)."""
    lx, ly, lz = local_point(mid[0, i], mid[1, i], mid[2, i], obst_rot, obst_origin, j)
    if obst_kind[j] == CYLINDER:
        return cylinder_sdf(lx, ly, lz, obst_size[j, 0], obst_size[j, 1])
    return box_sdf(lx, ly, lz, obst_size[j, 0], obst_size[j, 1], obst_size[j, 2])


@inlined
def _solid_value(
    i: int, j: int, up: float, body_size: FloatArray, obst_kind: IntArray, obst_rot: FloatArray,
    obst_origin: FloatArray, obst_size: FloatArray, ends: FloatArray, ts: FloatArray,
) -> float:  # fmt: skip
    """The value of body ``i`` against box, cylinder or mesh box ``j``, given its upper bound ``up``."""
    la = local_point(ends[i, 0, 0], ends[i, 0, 1], ends[i, 0, 2], obst_rot, obst_origin, j)
    lb = local_point(ends[i, 1, 0], ends[i, 1, 1], ends[i, 1, 2], obst_rot, obst_origin, j)
    if obst_kind[j] == CYLINDER:
        segment = segment_cylinder(*la, *lb, obst_size[j, 0], obst_size[j, 1], ts)
    else:
        segment = segment_box(*la, *lb, obst_size[j, 0], obst_size[j, 1], obst_size[j, 2], ts)
    value: float = min(segment - body_size[i, 0], up)
    return value


@inlined
def _solid_upper(kind: int, centre: float, radius: float) -> float:
    """A box or cylinder pair's upper bound from its midpoint's signed distance; none (inf) for a mesh,
    whose box holds its hull."""
    return math.inf if kind == MESH else centre - radius


@inlined
def _beyond(gap2: float, limit: float) -> bool:
    """Whether a gap whose square is ``gap2`` exceeds ``limit`` (m), with room for rounding: only then may
    a pair be skipped."""
    return limit < 0.0 or gap2 > limit * limit * (1.0 + 1e-9) + 1e-18


CHUNK = 256  # configurations per task of :func:`clearance`; fixed, so results do not depend on the threads


@compiled
def clearance_rows(
    start: int, stop: int, q: FloatArray, joint_rot: FloatArray, joint_pos: FloatArray, joint_col: IntArray,
    body_frame: IntArray,
    body_ends: FloatArray, body_size: FloatArray, pairs: IntArray, n_self: int, self_order: IntArray,
    pair_index: IntArray,
    obst_order: IntArray, group_body: IntArray, group_frame: IntArray, group_sphere: FloatArray, obst_kind: IntArray,
    obst_rot: FloatArray, obst_origin: FloatArray, obst_size: FloatArray, obst_ball: FloatArray, distance: FloatArray,
    pair: IntArray,
) -> None:  # fmt: skip
    """The smallest pair value ``distance`` and its pair ``pair`` of configurations ``q[start:stop]``.

    A threshold ``T``, the least value or upper bound found so far, prunes: a pair is looked
    at only if its lower bound is at most ``T``. ``T`` starts at an upper bound of the pair
    that attained the previous configuration's minimum. Self pairs (in ``self_order``) are
    bounded by their bounding spheres; the environment, obstacle by obstacle (in
    ``obst_order``), first by a body group's ball (``group_body (G, K)``, −1 padded: a ball
    about ``group_sphere[g, 0]`` on the z axis of frame ``group_frame[g]``, of radius
    ``group_sphere[g, 1]``, holding the group's capsules at every q) against the obstacle's
    ball and, for a box, cylinder or mesh box, its signed distance at the group's centre,
    then by each body's sphere.
    ``pair_index (O, M)`` numbers the environment pairs (−1: not checked). Self, half-space
    and sphere pairs are then valued at once (closed forms); box, cylinder and mesh pairs
    get their midpoint's bounds, and those whose lower bound is at most ``T`` are valued in
    increasing order of it until it exceeds ``T``. A pair skipped has a value above ``T``,
    which ends at or above the result: it cannot be the minimum. NaN / −1 for a
    non-finite ``q``.
    """
    n, m, p, n_group = joint_rot.shape[0], body_frame.shape[0], pairs.shape[0], group_frame.shape[0]
    ends, mid, centre = np.empty((m, 2, 3)), np.empty((3, m)), np.empty((n_group, 3))
    ts, lower, upper, order = np.empty(8), np.empty(p), np.empty(p), np.empty(p, dtype=np.int64)
    sines, cosines = np.empty((stop - start) * n), np.empty((stop - start) * n)
    _trig(q, start, stop, sines, cosines)
    previous = -1
    for row in range(start, stop):
        if row % CHUNK == 0:
            previous = -1  # every chunk starts afresh: the result does not depend on how a batch is split
        distance[row], pair[row] = math.nan, -1
        if not _configuration(q, row, sines, cosines, (row - start) * n, joint_rot, joint_pos, joint_col,
                              body_frame, body_ends, group_frame, group_sphere, ends, mid, centre):  # fmt: skip
            continue
        best, arg, threshold = math.inf, -1, math.inf
        if previous >= n_self and obst_kind[pairs[previous, 1]] > SPHERE:
            i, j = pairs[previous, 0], pairs[previous, 1]
            c = _centre_value(i, j, obst_kind, obst_rot, obst_origin, obst_size, mid)
            threshold = _solid_upper(obst_kind[j], c, body_size[i, 0])
        elif previous >= 0:
            best = threshold = _near_value(previous, pairs, n_self, body_size, obst_kind, obst_size, obst_ball, ends)
            arg = previous
        for s in range(self_order.shape[0]):
            k = self_order[s]
            i, j = pairs[k, 0], pairs[k, 1]
            dx, dy, dz = mid[0, i] - mid[0, j], mid[1, i] - mid[1, j], mid[2, i] - mid[2, j]
            if _beyond(dx * dx + dy * dy + dz * dz, threshold + body_size[i, 2] + body_size[j, 2]):
                continue
            value = _near_value(k, pairs, n_self, body_size, obst_kind, obst_size, obst_ball, ends)
            if value < best:
                best, arg = value, k
            threshold = min(threshold, value)
        count = 0
        for t in range(obst_order.shape[0]):
            o = obst_order[t]
            kind = obst_kind[o]
            cx, cy, cz, outer = obst_ball[o, 0], obst_ball[o, 1], obst_ball[o, 2], obst_ball[o, 3]
            nx, ny, nz = obst_size[o, 0], obst_size[o, 1], obst_size[o, 2]
            for g in range(n_group):
                gx, gy, gz = centre[g, 0], centre[g, 1], centre[g, 2]
                if kind == HALFSPACE:
                    if nx * gx + ny * gy + nz * gz - outer - group_sphere[g, 1] > threshold:
                        continue
                else:
                    dx, dy, dz = gx - cx, gy - cy, gz - cz
                    if _beyond(dx * dx + dy * dy + dz * dz, threshold + group_sphere[g, 1] + outer):
                        continue
                    if kind > SPHERE:  # the solid's own signed distance at the centre (1-Lipschitz): far tighter
                        # than its ball for a long post or a flat box
                        lx, ly, lz = local_point(gx, gy, gz, obst_rot, obst_origin, o)
                        if kind == CYLINDER:
                            field = cylinder_sdf(lx, ly, lz, nx, ny)
                        else:
                            field = box_sdf(lx, ly, lz, nx, ny, nz)
                        if field - group_sphere[g, 1] > threshold:
                            continue
                for c in range(group_body.shape[1]):
                    b = group_body[g, c]
                    if b < 0:
                        break
                    k = pair_index[o, b]
                    if k < 0:
                        continue
                    if kind != HALFSPACE:
                        dx, dy, dz = mid[0, b] - cx, mid[1, b] - cy, mid[2, b] - cz
                        if _beyond(dx * dx + dy * dy + dz * dz, threshold + body_size[b, 2] + outer):
                            continue
                    if kind <= SPHERE:
                        value = _near_value(k, pairs, n_self, body_size, obst_kind, obst_size, obst_ball, ends)
                        if value < best:
                            best, arg = value, k
                        threshold = min(threshold, value)
                        continue
                    mid_value = _centre_value(b, o, obst_kind, obst_rot, obst_origin, obst_size, mid)
                    low = mid_value - body_size[b, 1] - body_size[b, 0]
                    if low > threshold:
                        continue
                    up = _solid_upper(kind, mid_value, body_size[b, 0])
                    threshold = min(threshold, up)
                    slot = count  # inserted in order of the lower bound (they are few)
                    while slot > 0 and lower[slot - 1] > low:
                        lower[slot], upper[slot], order[slot] = lower[slot - 1], upper[slot - 1], order[slot - 1]
                        slot -= 1
                    lower[slot], upper[slot], order[slot] = low, up, k
                    count += 1
        for c in range(count):
            if lower[c] > threshold:
                break
            k = order[c]
            value = _solid_value(pairs[k, 0], pairs[k, 1], upper[c], body_size, obst_kind, obst_rot, obst_origin,
                                 obst_size, ends, ts)  # fmt: skip
            threshold = min(threshold, value)
            if value < best:
                best, arg = value, k
        distance[row], pair[row] = best, arg
        previous = arg


@_parallel
def clearance(
    q: FloatArray, joint_rot: FloatArray, joint_pos: FloatArray, joint_col: IntArray, body_frame: IntArray,
    body_ends: FloatArray,
    body_size: FloatArray, pairs: IntArray, n_self: int, self_order: IntArray, pair_index: IntArray,
    obst_order: IntArray, group_body: IntArray, group_frame: IntArray, group_sphere: FloatArray, obst_kind: IntArray,
    obst_rot: FloatArray, obst_origin: FloatArray, obst_size: FloatArray, obst_ball: FloatArray, distance: FloatArray,
    pair: IntArray,
) -> None:  # fmt: skip
    """The smallest pair value ``distance (N,)`` and its pair ``pair (N,)`` of configurations ``q (N, n)``,
    :data:`CHUNK` configurations at a time on numba's threads (``numba.set_num_threads``); see
    :func:`clearance_rows`."""
    for c in numba.prange((q.shape[0] + CHUNK - 1) // CHUNK):
        end = min(q.shape[0], (c + 1) * CHUNK)
        clearance_rows(c * CHUNK, end, q, joint_rot, joint_pos, joint_col, body_frame, body_ends, body_size, pairs,
                       n_self, self_order, pair_index, obst_order, group_body, group_frame, group_sphere, obst_kind,
                       obst_rot, obst_origin, obst_size, obst_ball, distance, pair)  # fmt: skip


@compiled
def pair_values(
    q: FloatArray, joint_rot: FloatArray, joint_pos: FloatArray, joint_col: IntArray, body_frame: IntArray,
    body_ends: FloatArray,
    body_size: FloatArray, pairs: IntArray, n_self: int, obst_kind: IntArray, obst_rot: FloatArray,
    obst_origin: FloatArray, obst_size: FloatArray, obst_ball: FloatArray, values: FloatArray, placed: FloatArray,
) -> None:  # fmt: skip
    """Every pair's value ``values (N, P)`` (when it has rows) and the bodies' segment ends ``placed (N, M, 2,
    3)`` (base frame, m; when it has rows) of configurations ``q (N, n)``; NaN for a non-finite ``q``."""
    n, m = joint_rot.shape[0], body_frame.shape[0]
    ends, mid, ts = np.empty((m, 2, 3)), np.empty((3, m)), np.empty(8)
    sines, cosines, no_group, no_ball = np.empty(n), np.empty(n), np.empty(0, dtype=np.int64), np.empty((0, 2))
    for row in range(q.shape[0]):
        _trig(q, row, row + 1, sines, cosines)
        finite = _configuration(q, row, sines, cosines, 0, joint_rot, joint_pos, joint_col, body_frame, body_ends,
                                no_group, no_ball, ends, mid, no_ball)  # fmt: skip
        for k in range(values.shape[1] if values.shape[0] > 0 else 0):
            value = math.nan
            if finite and (k < n_self or obst_kind[pairs[k, 1]] <= SPHERE):
                value = _near_value(k, pairs, n_self, body_size, obst_kind, obst_size, obst_ball, ends)
            elif finite:
                i, j = pairs[k, 0], pairs[k, 1]
                c = _centre_value(i, j, obst_kind, obst_rot, obst_origin, obst_size, mid)
                up = _solid_upper(obst_kind[j], c, body_size[i, 0])
                value = _solid_value(i, j, up, body_size, obst_kind, obst_rot, obst_origin, obst_size, ends, ts)
            values[row, k] = value
        for b in range(m if placed.shape[0] > 0 else 0):  # element by element: a slice assignment compiles slowly
            for e in range(2):
                for a in range(3):
                    placed[row, b, e, a] = ends[b, e, a] if finite else math.nan
