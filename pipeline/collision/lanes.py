"""Blocks of configurations in structure-of-arrays layout: the clearance model's lane stages.

A block holds up to :data:`LANES` configurations; every array of a block has the
configuration (its lane ``c``) as its last, contiguous index, and every stage here is a
loop over the lanes with the same arithmetic in each, so that the compiler runs it on
SIMD registers (several configurations per instruction). Choices that would branch per
configuration are made outside those loops (an origin rotation that is a signed
permutation, a pair's kind) or written as selects.

- :func:`block_frames`: sines and cosines of the joint angles, the link frames and the
  placed bodies ``lanes (M, ROWS, LANES)`` (base frame, m): rows ``A`` (segment start),
  ``B`` (end), ``D`` (``B − A``), ``MID`` (midpoint), ``LEN2`` (``|D|²``) and
  ``INV_LEN2`` (its reciprocal, infinite for a point); ``finite (LANES,)`` for the
  configurations whose angles are all finite.
- closed-form pair values per lane (capsule–capsule, –half-space, –sphere) and a
  solid's signed distance at a body's midpoint (box, cylinder, a mesh's box), from which
  the kernels bound the capsule–solid pairs.

Frame ``i`` of link ``i`` is ``R_i = R_{i−1} · joint_rot[i−1] · Rz(q_{i−1})``, ``p_i =
p_{i−1} + R_{i−1} · joint_pos[i−1]`` (frame 0: the base); ``joint_col`` marks the origin
rotations that are signed permutations (the iiwa's quarter turns), which reorder
``R_{i−1}``'s columns with their signs (exact) instead of being multiplied out (see
:mod:`pipeline.collision.kernels` for the whole model's layout). No fast-math: each lane
computes what a scalar loop computes, bit for bit.
"""

from __future__ import annotations

import math

import numpy as np

from pipeline.collision.primitives import inlined
from pipeline.types import FloatArray, IntArray

LANES = 64  # configurations per block (measured on the bench cell: 16 and 32 slower, 128 no faster, 256 slower)
A, B, D, MID, LEN2, INV_LEN2 = 0, 3, 6, 9, 12, 13  # rows of ``lanes``: three each for the points
ROWS = 14
_EPS = 1e-18  # a segment whose squared length is at most this is a point (as in the primitives)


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
def trig(q: FloatArray, start: int, count: int, sines: FloatArray, cosines: FloatArray) -> None:
    """Sines and cosines of ``q[start:start + count]`` into ``sines``, ``cosines`` (flat, row-major), the
    library's where ``|q| ≥ 1e5`` (the reduction would lose digits there) or ``q`` is not finite."""
    flat, offset = q.reshape(q.size), start * q.shape[1]
    for t in range(count * q.shape[1]):
        sines[t], cosines[t] = _sin_cos(flat[offset + t])
    for t in range(count * q.shape[1]):
        if not abs(flat[offset + t]) < 1e5:
            sines[t], cosines[t] = math.sin(flat[offset + t]), math.cos(flat[offset + t])


@inlined
def _place(
    b: int, frame: FloatArray, count: int, body_ends: FloatArray, lanes: FloatArray
) -> None:  # fmt: skip
    """Body ``b``'s rows of ``lanes`` from its frame ``frame (12, LANES)`` (rotation row-major, position)."""
    x0, y0, z0 = body_ends[b, 0, 0], body_ends[b, 0, 1], body_ends[b, 0, 2]
    x1, y1, z1 = body_ends[b, 1, 0], body_ends[b, 1, 1], body_ends[b, 1, 2]
    out = lanes[b]
    for c in range(count):
        r00, r01, r02 = frame[0, c], frame[1, c], frame[2, c]
        r10, r11, r12 = frame[3, c], frame[4, c], frame[5, c]
        r20, r21, r22 = frame[6, c], frame[7, c], frame[8, c]
        px, py, pz = frame[9, c], frame[10, c], frame[11, c]
        ax, ay, az = (
            px + r00 * x0 + r01 * y0 + r02 * z0,
            py + r10 * x0 + r11 * y0 + r12 * z0,
            pz + r20 * x0 + r21 * y0 + r22 * z0,
        )
        bx, by, bz = (
            px + r00 * x1 + r01 * y1 + r02 * z1,
            py + r10 * x1 + r11 * y1 + r12 * z1,
            pz + r20 * x1 + r21 * y1 + r22 * z1,
        )
        dx, dy, dz = bx - ax, by - ay, bz - az
        out[A, c], out[A + 1, c], out[A + 2, c] = ax, ay, az
        out[B, c], out[B + 1, c], out[B + 2, c] = bx, by, bz
        out[D, c], out[D + 1, c], out[D + 2, c] = dx, dy, dz
        out[MID, c], out[MID + 1, c], out[MID + 2, c] = 0.5 * (ax + bx), 0.5 * (ay + by), 0.5 * (az + bz)
        length2 = dx * dx + dy * dy + dz * dz
        out[LEN2, c], out[INV_LEN2, c] = length2, 1.0 / length2


@inlined
def block_frames(
    q: FloatArray, start: int, count: int, joint_rot: FloatArray, joint_pos: FloatArray, joint_col: IntArray,
    body_frame: IntArray, body_ends: FloatArray, sines: FloatArray, cosines: FloatArray, frames: FloatArray,
    lanes: FloatArray, finite: np.ndarray,
) -> None:  # fmt: skip
    """Place the bodies of configurations ``q[start:start + count]`` (rad) into ``lanes (M, ROWS, LANES)``;
    ``finite[c]`` whether lane ``c``'s angles are all finite. Scratch: ``sines``, ``cosines`` (n · LANES,),
    ``frames (2, 12, LANES)``. Bodies are in increasing order of frame."""
    n, m = joint_rot.shape[0], body_frame.shape[0]
    trig(q, start, count, sines, cosines)
    for c in range(count):
        ok = True
        for i in range(n):
            ok = ok and math.isfinite(q[start + c, i])
        finite[c] = ok
    now = frames[0]
    for c in range(count):
        for r in range(12):
            now[r, c] = 1.0 if r == 0 or r == 4 or r == 8 else 0.0
    b = 0
    while b < m and body_frame[b] == 0:
        _place(b, now, count, body_ends, lanes)
        b += 1
    for f in range(1, n + 1):
        i = f - 1
        old, now = frames[(f - 1) % 2], frames[f % 2]
        ox, oy, oz = joint_pos[i, 0], joint_pos[i, 1], joint_pos[i, 2]
        c0, c1, c2 = joint_col[i, 0], joint_col[i, 1], joint_col[i, 2]
        if c0 >= 0:  # a signed permutation: columns reordered, signs applied
            s0, s1, s2 = joint_rot[i, c0, 0], joint_rot[i, c1, 1], joint_rot[i, c2, 2]
            for c in range(count):
                sq, cq = sines[c * n + i], cosines[c * n + i]
                r00, r01, r02 = old[0, c], old[1, c], old[2, c]
                r10, r11, r12 = old[3, c], old[4, c], old[5, c]
                r20, r21, r22 = old[6, c], old[7, c], old[8, c]
                now[9, c] = old[9, c] + (r00 * ox + r01 * oy + r02 * oz)
                now[10, c] = old[10, c] + (r10 * ox + r11 * oy + r12 * oz)
                now[11, c] = old[11, c] + (r20 * ox + r21 * oy + r22 * oz)
                m00, m01, m02 = s0 * old[c0, c], s1 * old[c1, c], s2 * old[c2, c]
                m10, m11, m12 = s0 * old[3 + c0, c], s1 * old[3 + c1, c], s2 * old[3 + c2, c]
                m20, m21, m22 = s0 * old[6 + c0, c], s1 * old[6 + c1, c], s2 * old[6 + c2, c]
                now[0, c], now[1, c], now[2, c] = m00 * cq + m01 * sq, m01 * cq - m00 * sq, m02
                now[3, c], now[4, c], now[5, c] = m10 * cq + m11 * sq, m11 * cq - m10 * sq, m12
                now[6, c], now[7, c], now[8, c] = m20 * cq + m21 * sq, m21 * cq - m20 * sq, m22
        else:
            a = joint_rot[i]
            a00, a01, a02, a10, a11, a12 = a[0, 0], a[0, 1], a[0, 2], a[1, 0], a[1, 1], a[1, 2]
            a20, a21, a22 = a[2, 0], a[2, 1], a[2, 2]
            for c in range(count):
                sq, cq = sines[c * n + i], cosines[c * n + i]
                r00, r01, r02 = old[0, c], old[1, c], old[2, c]
                r10, r11, r12 = old[3, c], old[4, c], old[5, c]
                r20, r21, r22 = old[6, c], old[7, c], old[8, c]
                now[9, c] = old[9, c] + (r00 * ox + r01 * oy + r02 * oz)
                now[10, c] = old[10, c] + (r10 * ox + r11 * oy + r12 * oz)
                now[11, c] = old[11, c] + (r20 * ox + r21 * oy + r22 * oz)
                m00, m01, m02 = (
                    r00 * a00 + r01 * a10 + r02 * a20,
                    r00 * a01 + r01 * a11 + r02 * a21,
                    r00 * a02 + r01 * a12 + r02 * a22,
                )
                m10, m11, m12 = (
                    r10 * a00 + r11 * a10 + r12 * a20,
                    r10 * a01 + r11 * a11 + r12 * a21,
                    r10 * a02 + r11 * a12 + r12 * a22,
                )
                m20, m21, m22 = (
                    r20 * a00 + r21 * a10 + r22 * a20,
                    r20 * a01 + r21 * a11 + r22 * a21,
                    r20 * a02 + r21 * a12 + r22 * a22,
                )
                now[0, c], now[1, c], now[2, c] = m00 * cq + m01 * sq, m01 * cq - m00 * sq, m02
                now[3, c], now[4, c], now[5, c] = m10 * cq + m11 * sq, m11 * cq - m10 * sq, m12
                now[6, c], now[7, c], now[8, c] = m20 * cq + m21 * sq, m21 * cq - m20 * sq, m22
        while b < m and body_frame[b] == f:
            _place(b, now, count, body_ends, lanes)
            b += 1


@inlined
def _clip01(x: float) -> float:
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


@inlined
def capsules(lanes: FloatArray, i: int, j: int, c: int, radius_i: float, radius_j: float) -> float:
    """Capsule–capsule value of bodies ``i``, ``j`` in lane ``c``: their segments' distance less both radii
    (m). Either segment may be a point."""
    p, q = lanes[i], lanes[j]
    rx, ry, rz = p[A, c] - q[A, c], p[A + 1, c] - q[A + 1, c], p[A + 2, c] - q[A + 2, c]
    d1x, d1y, d1z, d2x, d2y, d2z = p[D, c], p[D + 1, c], p[D + 2, c], q[D, c], q[D + 1, c], q[D + 2, c]
    a, inv_a, e, inv_e = p[LEN2, c], p[INV_LEN2, c], q[LEN2, c], q[INV_LEN2, c]
    f = d2x * rx + d2y * ry + d2z * rz
    g = d1x * rx + d1y * ry + d1z * rz
    h = d1x * d2x + d1y * d2y + d1z * d2z
    denom = a * e - h * h
    s = _clip01((h * f - g * e) / denom) if denom > 1e-12 * a * e else 0.0
    t = (h * s + f) * inv_e
    s = _clip01(-g * inv_a) if t < 0.0 else (_clip01((h - g) * inv_a) if t > 1.0 else s)
    t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
    if_e_point = _clip01(-g * inv_a)  # the second segment is a point
    s, t = (if_e_point, 0.0) if e <= _EPS else (s, t)
    s, t = (0.0, (_clip01(f * inv_e) if e > _EPS else 0.0)) if a <= _EPS else (s, t)
    gx, gy, gz = rx + s * d1x - t * d2x, ry + s * d1y - t * d2y, rz + s * d1z - t * d2z
    return math.sqrt(gx * gx + gy * gy + gz * gz) - radius_i - radius_j


@inlined
def half_space(
    lanes: FloatArray, i: int, c: int, nx: float, ny: float, nz: float, offset: float, radius: float
) -> float:
    """Capsule–half-space value of body ``i`` (of radius ``radius``) in lane ``c``: the half-space
    ``n · x ≤ offset`` (m)."""
    p = lanes[i]
    h0 = nx * p[A, c] + ny * p[A + 1, c] + nz * p[A + 2, c]
    value: float = min(h0, h0 + nx * p[D, c] + ny * p[D + 1, c] + nz * p[D + 2, c]) - offset - radius
    return value


@inlined
def sphere(lanes: FloatArray, i: int, c: int, cx: float, cy: float, cz: float, radii: float) -> float:
    """Capsule–sphere value of body ``i`` in lane ``c``: the centre's distance to the segment less ``radii``
    (both radii, m)."""
    p = lanes[i]
    wx, wy, wz = cx - p[A, c], cy - p[A + 1, c], cz - p[A + 2, c]
    dx, dy, dz = p[D, c], p[D + 1, c], p[D + 2, c]
    t = _clip01((wx * dx + wy * dy + wz * dz) * p[INV_LEN2, c]) if p[LEN2, c] > _EPS else 0.0
    gx, gy, gz = wx - t * dx, wy - t * dy, wz - t * dz
    return math.sqrt(gx * gx + gy * gy + gz * gz) - radii


@inlined
def box_field(x: float, y: float, z: float, hx: float, hy: float, hz: float) -> float:
    """Signed distance of point ``(x, y, z)`` (box frame) to the box ``|x| ≤ hx, |y| ≤ hy, |z| ≤ hz`` (m),
    written with selects; the value of :func:`~pipeline.collision.primitives.box_sdf`."""
    gx, gy, gz = abs(x) - hx, abs(y) - hy, abs(z) - hz
    inside = max(gx, gy, gz)
    ox, oy, oz = max(gx, 0.0), max(gy, 0.0), max(gz, 0.0)
    outside = math.sqrt(ox * ox + oy * oy + oz * oz)
    return inside if inside <= 0.0 else outside


@inlined
def cylinder_field(x: float, y: float, z: float, radius: float, half_length: float) -> float:
    """Signed distance of point ``(x, y, z)`` (cylinder frame) to ``x² + y² ≤ radius², |z| ≤ half_length``
    (m), written with selects; the value of :func:`~pipeline.collision.primitives.cylinder_sdf`."""
    radial, axial = math.sqrt(x * x + y * y) - radius, abs(z) - half_length
    inside = max(radial, axial)
    radial, axial = max(radial, 0.0), max(axial, 0.0)
    outside = math.sqrt(radial * radial + axial * axial)
    return inside if inside <= 0.0 else outside
