"""Compiled kernels of the batched clearance model: the smallest pair value per configuration, and every pair's.

Every kernel is compiled by numba (``cache=True``: compiled once, then loaded from
``__pycache__``) and loops over the configurations itself, so one call evaluates a
whole batch ``q (N, n)`` (rad) without Python in the loop. Every array is float64 or
int64 and C-contiguous, so each entry point has one compiled signature. The
configurations go through in blocks of :data:`~pipeline.collision.lanes.LANES`, laid out
for SIMD (:mod:`pipeline.collision.lanes`); the distance building blocks of the
capsule–solid pairs are in :mod:`pipeline.collision.primitives`.

The model (all lengths m, base frame unless stated):

- ``joint_rot (n, 3, 3)``, ``joint_pos (n, 3)``: the joint origins (parent frame), and
  ``joint_col (n, 3)``: for an origin rotation that is a signed permutation (the iiwa's
  quarter turns), the row of column ``c``'s one non-zero entry; −1 for any other
  rotation (see :mod:`pipeline.collision.lanes`).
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

:func:`clearance_rows` takes each block in two passes. The lane pass values the
closed-form pairs in every lane of the block (the self pairs nearest in the chain first,
then half-spaces, then spheres), skipping a capsule or sphere pair only when its bounding
spheres are beyond the least value so far in every lane (on SIMD registers, valuing a
pair in all lanes is cheaper than deciding lane by lane which to skip). It bounds every
capsule–solid pair whose bounding spheres are within the threshold in some lane by its
midpoint's signed distance ``f`` to the solid: its value lies in ``[f − ℓ − r, f − r]``
(the solid's distance is 1-Lipschitz and the segment is within ``ℓ`` of its midpoint; no
upper bound for a mesh's box). The configuration pass then values, in increasing order of
the lower bound, only the capsule–solid pairs whose lower bound is at most the threshold
``T`` (the least value or upper bound so far, falling as pairs are valued) until it
exceeds ``T``. A pair skipped has a value above ``T``, which ends at or above the result
(every skipping test has room for rounding), so the minimum is the minimum over every
pair's value, bit for bit.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TypeVar, cast

import numba
import numpy as np

from pipeline.collision import codes, lanes, primitives
from pipeline.collision.codes import CYLINDER, HALFSPACE, MESH, SPHERE
from pipeline.collision.lanes import (
    LANES,
    MID,
    ROWS,
    block_frames,
    box_field,
    capsules,
    cylinder_field,
    half_space,
    sphere,
)
from pipeline.collision.primitives import inlined, local_point, segment_box, segment_cylinder
from pipeline.types import FloatArray, IntArray

primitives.drop_stale_cache(Path(__file__), Path(primitives.__file__), Path(lanes.__file__), Path(codes.__file__))

_F = TypeVar("_F")
# How far below a capsule–solid pair's computed lower bound its computed value may fall by rounding (m): the
# bound is skipped only when above the threshold by more.
_ROUNDING_M = 1e-12


def _kernel(function: _F) -> _F:
    """Compiled, cached, without the GIL, IEEE arithmetic (no fast-math); a division by zero gives ±inf or NaN
    (numpy's rule) instead of a check that keeps a loop off SIMD registers."""
    return cast(_F, numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")(function))


def _parallel(function: _F) -> _F:
    """As :func:`_kernel`, with its ``numba.prange`` loop spread over numba's threads."""
    return cast(_F, numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy", parallel=True)(function))


@inlined
def _beyond(gap2: float, limit: float) -> bool:
    """Whether a gap whose square is ``gap2`` exceeds ``limit`` (m), with room for rounding: only then may
    a pair be skipped."""
    return limit < 0.0 or gap2 > limit * limit * (1.0 + 1e-9) + 1e-18


@inlined
def _bodies_near(block: FloatArray, i: int, j: int, reach: float, count: int, threshold: FloatArray) -> bool:
    """Whether in some lane ``c`` the midpoints of bodies ``i`` and ``j`` are within ``threshold[c] + reach``
    (``reach``: the sum of their bounding spheres' radii); else the pair's value exceeds the threshold in
    every lane of the block."""
    p, o = block[i], block[j]
    near = 0
    for c in range(count):
        dx, dy, dz = p[MID, c] - o[MID, c], p[MID + 1, c] - o[MID + 1, c], p[MID + 2, c] - o[MID + 2, c]
        near += 0 if _beyond(dx * dx + dy * dy + dz * dz, threshold[c] + reach) else 1
    return near > 0


@inlined
def _point_near(
    block: FloatArray, i: int, x: float, y: float, z: float, reach: float, count: int, threshold: FloatArray
) -> bool:
    """Whether in some lane ``c`` body ``i``'s midpoint is within ``threshold[c] + reach`` of ``(x, y, z)``
    (the centre of a ball holding an obstacle; ``reach``: the body's and the ball's radii)."""
    p = block[i]
    near = 0
    for c in range(count):
        dx, dy, dz = p[MID, c] - x, p[MID + 1, c] - y, p[MID + 2, c] - z
        near += 0 if _beyond(dx * dx + dy * dy + dz * dz, threshold[c] + reach) else 1
    return near > 0


@inlined
def _closed_forms(
    order: IntArray, prune: bool, pairs: IntArray, n_self: int, body_size: FloatArray, obst_kind: IntArray,
    obst_size: FloatArray, obst_ball: FloatArray, block: FloatArray, count: int, best: FloatArray, arg: IntArray,
) -> None:  # fmt: skip
    """The least value ``best`` and its pair ``arg`` (per lane) over the capsule–capsule, –half-space and
    –sphere pairs ``order`` (taken in that order: the first of equal values). With ``prune``, a capsule or
    sphere pair whose bounding spheres are beyond ``best`` in every lane of the block is skipped (its value
    exceeds ``best``)."""
    for c in range(count):
        best[c], arg[c] = math.inf, -1
    for t in range(order.shape[0]):
        k = order[t]
        i, j = pairs[k, 0], pairs[k, 1]
        r = body_size[i, 0]
        if k < n_self:
            rj = body_size[j, 0]
            if prune and not _bodies_near(block, i, j, body_size[i, 2] + body_size[j, 2], count, best):
                continue
            for c in range(count):
                value = capsules(block, i, j, c, r, rj)
                better = value < best[c]
                best[c], arg[c] = (value, k) if better else (best[c], arg[c])
        elif obst_kind[j] == HALFSPACE:
            nx, ny, nz, offset = obst_size[j, 0], obst_size[j, 1], obst_size[j, 2], obst_ball[j, 3]
            for c in range(count):
                value = half_space(block, i, c, nx, ny, nz, offset, r)
                better = value < best[c]
                best[c], arg[c] = (value, k) if better else (best[c], arg[c])
        elif obst_kind[j] == SPHERE:
            cx, cy, cz, radii = obst_ball[j, 0], obst_ball[j, 1], obst_ball[j, 2], obst_ball[j, 3] + r
            if prune and not _point_near(block, i, cx, cy, cz, body_size[i, 2] + obst_ball[j, 3], count, best):
                continue
            for c in range(count):
                value = sphere(block, i, c, cx, cy, cz, radii)
                better = value < best[c]
                best[c], arg[c] = (value, k) if better else (best[c], arg[c])


@inlined
def _solid_bounds(
    i: int, o: int, body_size: FloatArray, obst_kind: IntArray, obst_rot: FloatArray, obst_origin: FloatArray,
    obst_size: FloatArray, block: FloatArray, count: int, low: FloatArray, up: FloatArray,
) -> None:  # fmt: skip
    """Bounds ``low``, ``up`` (per lane, m) of body ``i`` against box, cylinder or mesh box ``o`` from its
    midpoint's signed distance ``f``: ``f − ℓ − r`` and ``f − r`` (infinite for a mesh, whose box holds its hull)."""
    r, half = body_size[i, 0], body_size[i, 1]
    x0, y0, z0 = obst_origin[o, 0], obst_origin[o, 1], obst_origin[o, 2]
    r00, r01, r02 = obst_rot[o, 0, 0], obst_rot[o, 0, 1], obst_rot[o, 0, 2]
    r10, r11, r12 = obst_rot[o, 1, 0], obst_rot[o, 1, 1], obst_rot[o, 1, 2]
    r20, r21, r22 = obst_rot[o, 2, 0], obst_rot[o, 2, 1], obst_rot[o, 2, 2]
    s0, s1, s2 = obst_size[o, 0], obst_size[o, 1], obst_size[o, 2]
    mid = block[i]
    kind = obst_kind[o]
    if kind == CYLINDER:
        for c in range(count):
            x, y, z = mid[lanes.MID, c] - x0, mid[lanes.MID + 1, c] - y0, mid[lanes.MID + 2, c] - z0
            field = cylinder_field(r00 * x + r10 * y + r20 * z, r01 * x + r11 * y + r21 * z,
                                   r02 * x + r12 * y + r22 * z, s0, s1)  # fmt: skip
            low[c], up[c] = field - half - r, field - r
    else:
        for c in range(count):
            x, y, z = mid[lanes.MID, c] - x0, mid[lanes.MID + 1, c] - y0, mid[lanes.MID + 2, c] - z0
            field = box_field(r00 * x + r10 * y + r20 * z, r01 * x + r11 * y + r21 * z,
                              r02 * x + r12 * y + r22 * z, s0, s1, s2)  # fmt: skip
            low[c], up[c] = field - half - r, field - r
        if kind == MESH:
            for c in range(count):
                up[c] = math.inf


@inlined
def _solid_value(
    i: int, o: int, c: int, up: float, body_size: FloatArray, obst_kind: IntArray, obst_rot: FloatArray,
    obst_origin: FloatArray, obst_size: FloatArray, block: FloatArray, ts: FloatArray,
) -> float:  # fmt: skip
    """The value of body ``i`` against box, cylinder or mesh box ``o`` in lane ``c``, given its upper bound ``up``."""
    p = block[i]
    la = local_point(p[lanes.A, c], p[lanes.A + 1, c], p[lanes.A + 2, c], obst_rot, obst_origin, o)
    lb = local_point(p[lanes.B, c], p[lanes.B + 1, c], p[lanes.B + 2, c], obst_rot, obst_origin, o)
    if obst_kind[o] == CYLINDER:
        segment = segment_cylinder(*la, *lb, obst_size[o, 0], obst_size[o, 1], ts)
    else:
        segment = segment_box(*la, *lb, obst_size[o, 0], obst_size[o, 1], obst_size[o, 2], ts)
    value: float = min(segment - body_size[i, 0], up)
    return value


@inlined
def _solid_pairs(pairs: IntArray, n_self: int, obst_kind: IntArray) -> IntArray:
    """The capsule–solid pairs (box, cylinder, mesh), in increasing order."""
    out = np.empty(pairs.shape[0], dtype=np.int64)
    count = 0
    for k in range(n_self, pairs.shape[0]):
        if obst_kind[pairs[k, 1]] > SPHERE:
            out[count] = k
            count += 1
    return out[:count]


CHUNK = 256  # configurations per task of :func:`clearance` on numba's threads


@_kernel
def clearance_rows(
    start: int, stop: int, q: FloatArray, joint_rot: FloatArray, joint_pos: FloatArray, joint_col: IntArray,
    body_frame: IntArray, body_ends: FloatArray, body_size: FloatArray, pairs: IntArray, n_self: int,
    obst_kind: IntArray, obst_rot: FloatArray, obst_origin: FloatArray, obst_size: FloatArray, obst_ball: FloatArray,
    closed_order: IntArray, distance: FloatArray, pair: IntArray,
) -> None:  # fmt: skip
    """The smallest pair value ``distance`` and its pair ``pair`` of configurations ``q[start:stop]`` (two
    passes per block, see the module); NaN / −1 for a non-finite ``q``. ``closed_order`` lists the
    closed-form pairs in the order they are valued (the ones most often nearest first, so that the
    threshold falls early). Each configuration's result is its own: it does not depend on the block,
    chunk or thread it was computed in."""
    n, m = joint_rot.shape[0], body_frame.shape[0]
    solids = _solid_pairs(pairs, n_self, obst_kind)
    block, frames = np.empty((m, ROWS, LANES)), np.empty((2, 12, LANES))
    sines, cosines, finite = np.empty(n * LANES), np.empty(n * LANES), np.empty(LANES, dtype=np.bool_)
    best, arg, threshold, least = np.empty(LANES), np.empty(LANES, dtype=np.int64), np.empty(LANES), np.empty(LANES)
    low, up = np.empty((solids.shape[0], LANES)), np.empty((solids.shape[0], LANES))
    ts, lower, upper = np.empty(8), np.empty(solids.shape[0]), np.empty(solids.shape[0])
    order = np.empty(solids.shape[0], dtype=np.int64)
    for first in range(start, stop, LANES):
        count = min(LANES, stop - first)
        block_frames(q, first, count, joint_rot, joint_pos, joint_col, body_frame, body_ends, sines, cosines, frames,
                     block, finite)  # fmt: skip
        _closed_forms(closed_order, True, pairs, n_self, body_size, obst_kind, obst_size, obst_ball, block, count,
                      best, arg)  # fmt: skip
        for c in range(count):
            threshold[c], least[c] = best[c], math.inf
        for s in range(solids.shape[0]):
            k = solids[s]
            i, o = pairs[k, 0], pairs[k, 1]
            # A ball holding the solid: a mesh's box may reach beyond the ball of its hull, so its box's own.
            bx, by, bz, reach = obst_ball[o, 0], obst_ball[o, 1], obst_ball[o, 2], obst_ball[o, 3]
            if obst_kind[o] == MESH:
                bx, by, bz = obst_origin[o, 0], obst_origin[o, 1], obst_origin[o, 2]
                reach = math.sqrt(obst_size[o, 0] ** 2 + obst_size[o, 1] ** 2 + obst_size[o, 2] ** 2)
            if not _point_near(block, i, bx, by, bz, body_size[i, 2] + reach, count, threshold):
                for c in range(count):
                    low[s, c] = math.inf  # beyond the threshold in every lane: not a candidate
                continue
            _solid_bounds(i, o, body_size, obst_kind, obst_rot, obst_origin, obst_size, block, count, low[s], up[s])
            for c in range(count):
                threshold[c], least[c] = min(threshold[c], up[s, c]), min(least[c], low[s, c])
        for c in range(count):
            row = first + c
            if not finite[c]:
                distance[row], pair[row] = math.nan, -1
                continue
            value_c, arg_c, limit = best[c], arg[c], threshold[c]
            if least[c] - _ROUNDING_M <= limit:
                candidates = 0
                for s in range(solids.shape[0]):
                    bound = low[s, c]
                    if bound - _ROUNDING_M > limit:
                        continue
                    slot = candidates  # inserted in order of the lower bound (they are few)
                    while slot > 0 and lower[slot - 1] > bound:
                        lower[slot], upper[slot], order[slot] = lower[slot - 1], upper[slot - 1], order[slot - 1]
                        slot -= 1
                    lower[slot], upper[slot], order[slot] = bound, up[s, c], solids[s]
                    candidates += 1
                for t in range(candidates):
                    if lower[t] - _ROUNDING_M > limit:
                        break
                    k = order[t]
                    value = _solid_value(pairs[k, 0], pairs[k, 1], c, upper[t], body_size, obst_kind, obst_rot,
                                         obst_origin, obst_size, block, ts)  # fmt: skip
                    limit = min(limit, value)
                    if value < value_c:
                        value_c, arg_c = value, k
            distance[row], pair[row] = value_c, arg_c


@_parallel
def clearance(
    q: FloatArray, joint_rot: FloatArray, joint_pos: FloatArray, joint_col: IntArray, body_frame: IntArray,
    body_ends: FloatArray, body_size: FloatArray, pairs: IntArray, n_self: int, obst_kind: IntArray,
    obst_rot: FloatArray, obst_origin: FloatArray, obst_size: FloatArray, obst_ball: FloatArray,
    closed_order: IntArray, distance: FloatArray, pair: IntArray,
) -> None:  # fmt: skip
    """The smallest pair value ``distance (N,)`` and its pair ``pair (N,)`` of configurations ``q (N, n)``,
    :data:`CHUNK` configurations at a time on numba's threads (``numba.set_num_threads``); see
    :func:`clearance_rows`."""
    for c in numba.prange((q.shape[0] + CHUNK - 1) // CHUNK):
        end = min(q.shape[0], (c + 1) * CHUNK)
        clearance_rows(c * CHUNK, end, q, joint_rot, joint_pos, joint_col, body_frame, body_ends, body_size, pairs,
                       n_self, obst_kind, obst_rot, obst_origin, obst_size, obst_ball, closed_order, distance,
                       pair)  # fmt: skip


@_kernel
def pair_values(
    q: FloatArray, joint_rot: FloatArray, joint_pos: FloatArray, joint_col: IntArray, body_frame: IntArray,
    body_ends: FloatArray, body_size: FloatArray, pairs: IntArray, n_self: int, obst_kind: IntArray,
    obst_rot: FloatArray, obst_origin: FloatArray, obst_size: FloatArray, obst_ball: FloatArray, values: FloatArray,
    placed: FloatArray,
) -> None:  # fmt: skip
    """Every pair's value ``values (N, P)`` (when it has rows) and the bodies' segment ends ``placed (N, M, 2,
    3)`` (base frame, m; when it has rows) of configurations ``q (N, n)``; NaN for a non-finite ``q``. The
    values are the ones :func:`clearance_rows` takes its minimum of."""
    n, m, p = joint_rot.shape[0], body_frame.shape[0], pairs.shape[0]
    block, frames = np.empty((m, ROWS, LANES)), np.empty((2, 12, LANES))
    sines, cosines, finite = np.empty(n * LANES), np.empty(n * LANES), np.empty(LANES, dtype=np.bool_)
    best, arg, ts = np.empty(LANES), np.empty(LANES, dtype=np.int64), np.empty(8)
    low, up, alone = np.empty(LANES), np.empty(LANES), np.zeros(1, dtype=np.int64)
    for first in range(0, q.shape[0], LANES):
        count = min(LANES, q.shape[0] - first)
        block_frames(q, first, count, joint_rot, joint_pos, joint_col, body_frame, body_ends, sines, cosines, frames,
                     block, finite)  # fmt: skip
        for k in range(p if values.shape[0] > 0 else 0):
            one = pairs[k : k + 1]  # the pair alone, numbered 0
            i, j = pairs[k, 0], pairs[k, 1]
            if k < n_self or obst_kind[j] <= SPHERE:
                _closed_forms(alone, False, one, 1 if k < n_self else 0, body_size, obst_kind, obst_size, obst_ball,
                              block, count, best, arg)  # fmt: skip
                for c in range(count):
                    values[first + c, k] = best[c] if finite[c] else math.nan
            else:
                _solid_bounds(i, j, body_size, obst_kind, obst_rot, obst_origin, obst_size, block, count, low, up)
                for c in range(count):
                    value = math.nan
                    if finite[c]:
                        value = _solid_value(i, j, c, up[c], body_size, obst_kind, obst_rot, obst_origin, obst_size,
                                             block, ts)  # fmt: skip
                    values[first + c, k] = value
        for c in range(count if placed.shape[0] > 0 else 0):
            for b in range(m):
                for e in range(2):
                    for a in range(3):
                        placed[first + c, b, e, a] = block[b, lanes.A + 3 * e + a, c] if finite[c] else math.nan
