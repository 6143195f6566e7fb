"""The per-state arithmetic of :func:`pipeline.kinematics.ik_srs.ik_e1` (numba), in a module of its own so that
loading numba waits until it is first needed.

The E1 inverse kinematics runs in three compiled passes over the states, each one loop
without temporaries, with the arc tangents taken between them by :func:`numpy.arctan2`
on whole arrays. numpy's ``arctan2`` (a SIMD routine on AVX-512 machines) and the libm
``atan2`` a compiled loop calls differ in the last bit for a few per cent of arguments;
keeping numpy's keeps the joint angles those of the numpy formulation bit for bit.
Every other operation is done entry by entry in the numpy formulation's order (no fused
multiply-adds), and ``cos``/``sin``/``hypot``/``sqrt`` are the same libm functions numpy
calls for float64 (tested), so the results equal it bit for bit.

1. :func:`arm_arguments` — per state and (bit1, bit0): the arguments of ``φ``, ``γ`` and
   of q1's second arc tangent, and whether the E1 is feasible.
2. :func:`wrist_arguments` — q1, q2 from those angles, the wrist rotation
   ``M = Ry(q4) Rz(−q3) Ry(−q2) Rz(−q1) R_F`` turned row by row (each turn ``(i, j)``
   replaces rows i and j by ``c·row_i − s·row_j`` and ``s·row_i + c·row_j``), and the
   arguments of its ZYZ angles.
3. :func:`assemble_e1` — the 8 branches by the wrist flip, the joint-limit test and NaN
   outside it, and the wrist-singularity flag.
"""

from __future__ import annotations

import math

import numba
import numpy as np

# The (i, j) plane of each turn: Rz, Ry, Rz, Ry.
_PLANES = ((0, 1), (2, 0), (0, 1), (2, 0))
_TWO_PI = 2.0 * math.pi


@numba.njit(cache=True, nogil=True, inline="always")
def _wrap(angle: float) -> float:
    """``(angle + π) mod 2π − π``, the remainder with Python's (and numpy's) sign rule."""
    return (angle + math.pi) % _TWO_PI - math.pi


@numba.njit(cache=True, nogil=True, inline="always")
def _flip(angle: float) -> float:
    """``angle + π`` represented in (−π, π] for ``angle`` in [−π, π]."""
    return angle - math.pi if angle > 0.0 else angle + math.pi


@numba.njit(cache=True, nogil=True)
def arm_arguments(  # pragma: no cover - compiled
    rows: np.ndarray,
    e1: np.ndarray,
    sin4: np.ndarray,
    cos4: np.ndarray,
    rho: np.ndarray,
    sw_z: np.ndarray,
    lengths: np.ndarray,
    reach_tol: float,
    phi_args: np.ndarray,
    gamma_args: np.ndarray,
    q1_args: np.ndarray,
    feasible: np.ndarray,
) -> None:
    """Pass 1 for states ``s`` of pose ``rows[s]`` at ``e1[s]`` (rad).

    Per pose: ``sin4, cos4`` (|sin q4|, cos q4), ``rho`` (m, the wrist point's distance to axis 1),
    ``sw_z`` (m, (W − S)_z); ``lengths = (d_se, d_ew)`` (m). Out: ``phi_args, gamma_args (2, N, 2)``
    and ``q1_args (2, N, 2, 2)`` as (y, x) pairs over (state, bit1[, bit0]), ``feasible (N, 2)``.
    """
    d_se, d_ew = lengths[0], lengths[1]
    for s in range(rows.shape[0]):
        p = rows[s]
        c_e1, s_e1 = math.cos(e1[s]), math.sin(e1[s])
        v_z = d_se + d_ew * cos4[p]
        for b1 in range(2):
            sin_q4 = sin4[p] * (1.0 if b1 == 0 else -1.0)
            v_x = -d_ew * sin_q4 * c_e1
            v_y = -d_ew * sin_q4 * s_e1
            phi_args[0, s, b1] = -v_x
            phi_args[1, s, b1] = v_z
            feasible[s, b1] = abs(v_y) <= rho[p] + reach_tol
            square = (rho[p] - v_y) * (rho[p] + v_y)
            x_abs = math.sqrt(square if (square >= 0.0 or square != square) else 0.0)
            gamma_args[0, s, b1] = x_abs
            gamma_args[1, s, b1] = sw_z[p]
            q1_args[0, s, b1, 0] = v_y
            q1_args[1, s, b1, 0] = x_abs
            q1_args[0, s, b1, 1] = v_y
            q1_args[1, s, b1, 1] = -x_abs


@numba.njit(cache=True, nogil=True)
def wrist_arguments(  # pragma: no cover - compiled
    rows: np.ndarray,
    e1: np.ndarray,
    rotation: np.ndarray,
    elbow: np.ndarray,
    sw_angle: np.ndarray,
    rho: np.ndarray,
    degenerate: float,
    phi: np.ndarray,
    gamma: np.ndarray,
    q1_angle: np.ndarray,
    arm_q: np.ndarray,
    wrist_m: np.ndarray,
    sin6: np.ndarray,
    zyz_args: np.ndarray,
) -> None:
    """Pass 2: the first four joints and the wrist rotation's ZYZ arguments.

    Per pose: ``rotation (P, 3, 3)`` (flange, base frame), ``elbow`` (|q4|, rad), ``sw_angle``
    (rad, ``atan2((W − S)_y, (W − S)_x)``), ``rho`` (m); per state ``phi, gamma (N, 2)`` and
    ``q1_angle (N, 2, 2)`` (rad, from pass 1). Out: ``arm_q (N, 2, 2, 4)`` (q1…q4 per bit1,
    bit0), ``wrist_m (N, 2, 2, 3, 3)`` (M), ``sin6 (N, 2, 2)`` (``hypot(M₀₂, M₁₂)`` = |sin q6|) and
    ``zyz_args (3, 2, N, 2, 2)``: (y, x) of the
    angles a, b, c of ``M = Rz(a) Ry(b) Rz(c)`` (b and c for M's third column off the z axis;
    where it is within ``degenerate`` of it the caller splits a evenly and redoes b and c).
    """
    m = np.empty((3, 3))
    cos_t, sin_t = np.empty(4), np.empty(4)
    for s in range(rows.shape[0]):
        p = rows[s]
        # The turn by −q3 = −E1 is shared by the four solutions, the one by q4 by the two of a bit1.
        cos_t[2], sin_t[2] = math.cos(-e1[s]), math.sin(-e1[s])
        for b1 in range(2):
            q4 = elbow[p] * (1.0 if b1 == 0 else -1.0)
            cos_t[3], sin_t[3] = math.cos(q4), math.sin(q4)
            for b0 in range(2):
                sign0 = 1.0 if b0 == 0 else -1.0
                q2 = _wrap(phi[s, b1] + sign0 * gamma[s, b1])
                q1 = 0.0 if rho[p] <= degenerate else _wrap(sw_angle[p] - q1_angle[s, b1, b0])
                arm_q[s, b1, b0, 0] = q1
                arm_q[s, b1, b0, 1] = q2
                arm_q[s, b1, b0, 2] = e1[s]
                arm_q[s, b1, b0, 3] = q4
                cos_t[0], sin_t[0] = math.cos(-q1), math.sin(-q1)
                cos_t[1], sin_t[1] = math.cos(-q2), math.sin(-q2)
                for r in range(3):
                    for k in range(3):
                        m[r, k] = rotation[p, r, k]
                for t in range(4):
                    i, j = _PLANES[t]
                    c, sn = cos_t[t], sin_t[t]
                    for k in range(3):
                        a, other = m[i, k], m[j, k]
                        m[i, k] = c * a - sn * other
                        m[j, k] = sn * a + c * other
                for r in range(3):
                    for k in range(3):
                        wrist_m[s, b1, b0, r, k] = m[r, k]
                m02, m12 = m[0, 2], m[1, 2]
                norm = math.hypot(m02, m12)
                sin6[s, b1, b0] = norm
                safe = norm if norm > 0.0 else 1.0
                ca, sa = m02 / safe, m12 / safe
                zyz_args[0, 0, s, b1, b0] = m12
                zyz_args[0, 1, s, b1, b0] = m02
                zyz_args[1, 0, s, b1, b0] = ca * m02 + sa * m12
                zyz_args[1, 1, s, b1, b0] = m[2, 2]
                zyz_args[2, 0, s, b1, b0] = ca * m[1, 0] - sa * m[0, 0]
                zyz_args[2, 1, s, b1, b0] = ca * m[1, 1] - sa * m[0, 1]


@numba.njit(cache=True, nogil=True, inline="always")
def _keep_inside(  # pragma: no cover - compiled
    q: np.ndarray, valid: np.ndarray, s: int, b: int, exists: bool, q_max: np.ndarray
) -> None:
    """``valid[s, b]``: the solution exists and every joint of ``q[s, b]`` is within ``±q_max`` (rad);
    NaN angles where it is not."""
    inside = exists
    for j in range(q.shape[2]):
        inside = inside and abs(q[s, b, j]) <= q_max[j]
    valid[s, b] = inside
    if not inside:
        for j in range(q.shape[2]):
            q[s, b, j] = np.nan


@numba.njit(cache=True, nogil=True)
def assemble_e1(  # pragma: no cover - compiled
    rows: np.ndarray,
    reachable: np.ndarray,
    feasible: np.ndarray,
    arm_q: np.ndarray,
    wrist_q: np.ndarray,
    sin6: np.ndarray,
    q_max: np.ndarray,
    singular_sin: float,
    q: np.ndarray,
    valid: np.ndarray,
    wrist_singular: np.ndarray,
) -> None:
    """Pass 3: the 8 branches ``b = bit0 + 2·bit1 + 4·bit2`` of every state.

    ``reachable (P,)`` per pose; ``feasible (N, 2)``; ``arm_q (N, 2, 2, 4)``; ``wrist_q (3, N, 2, 2)``
    (q5, q6, q7 of bit2 = 0; bit2 = 1 is their wrist flip); ``sin6 (N, 2, 2)`` (|sin q6|);
    ``q_max (7,)`` (rad). Out: ``q (N, 8, 7)`` (rad, NaN where not valid), ``valid (N, 8)`` (a
    solution exists and every joint is in its range) and ``wrist_singular (N, 8)``.
    """
    for s in range(rows.shape[0]):
        reach = reachable[rows[s]]
        for b2 in range(2):
            for b1 in range(2):
                exists = reach and feasible[s, b1]
                for b0 in range(2):
                    b = b0 + 2 * b1 + 4 * b2
                    q5, q6, q7 = wrist_q[0, s, b1, b0], wrist_q[1, s, b1, b0], wrist_q[2, s, b1, b0]
                    if b2 == 1:
                        q5, q6, q7 = _flip(q5), -q6, _flip(q7)
                    for j in range(4):
                        q[s, b, j] = arm_q[s, b1, b0, j]
                    q[s, b, 4] = q5
                    q[s, b, 5] = q6
                    q[s, b, 6] = q7
                    _keep_inside(q, valid, s, b, exists, q_max)
                    wrist_singular[s, b] = exists and sin6[s, b1, b0] < singular_sin


@numba.njit(cache=True, nogil=True, inline="always")
def _zyz_arguments(m: np.ndarray, out: np.ndarray, side: int, s: int) -> float:
    """The (y, x) arguments of the ZYZ angles of ``m (3, 3)`` into ``out[side, :, :, s]``; returns
    ``hypot(m₀₂, m₁₂)`` (|sin| of the middle angle)."""
    m02, m12 = m[0, 2], m[1, 2]
    norm = math.hypot(m02, m12)
    safe = norm if norm > 0.0 else 1.0
    ca, sa = m02 / safe, m12 / safe
    out[side, 0, 0, s] = m12
    out[side, 0, 1, s] = m02
    out[side, 1, 0, s] = ca * m02 + sa * m12
    out[side, 1, 1, s] = m[2, 2]
    out[side, 2, 0, s] = ca * m[1, 0] - sa * m[0, 0]
    out[side, 2, 1, s] = ca * m[1, 1] - sa * m[0, 1]
    return norm


@numba.njit(cache=True, nogil=True)
def swivel_arguments(  # pragma: no cover - compiled
    rows: np.ndarray,
    beta: np.ndarray,
    shoulder: np.ndarray,
    wrist: np.ndarray,
    matrices: np.ndarray,
    sines: np.ndarray,
    zyz_args: np.ndarray,
) -> None:
    """Pass 1 of :func:`pipeline.kinematics.ik_srs.ik_swivel`: for states ``s`` of pose ``rows[s]`` at swivel
    angle ``beta[s]`` (rad), the shoulder and wrist rotations ``K₀ + K₁ cos β + K₂ sin β`` from the
    self-motion coefficients ``shoulder, wrist (P, 3, 3, 3)`` (term, row, column).

    Out: ``matrices (2, N, 3, 3)`` (shoulder, wrist), ``sines (2, N)`` (|sin q2|, |sin q6|) and
    ``zyz_args (2, 3, 2, N)``: (y, x) of the ZYZ angles (q1, q2, q3) and (q5, q6, q7).
    """
    m = np.empty((3, 3))
    for s in range(rows.shape[0]):
        p = rows[s]
        c, sn = math.cos(beta[s]), math.sin(beta[s])
        for side in range(2):
            k = shoulder if side == 0 else wrist
            for i in range(3):
                for j in range(3):
                    m[i, j] = k[p, 0, i, j] + k[p, 1, i, j] * c + k[p, 2, i, j] * sn
                    matrices[side, s, i, j] = m[i, j]
            sines[side, s] = _zyz_arguments(m, zyz_args, side, s)


@numba.njit(cache=True, nogil=True)
def assemble_swivel(  # pragma: no cover - compiled
    rows: np.ndarray,
    reachable: np.ndarray,
    elbow: np.ndarray,
    angles: np.ndarray,
    sin6: np.ndarray,
    q_max: np.ndarray,
    singular_sin: float,
    q: np.ndarray,
    valid: np.ndarray,
    wrist_singular: np.ndarray,
) -> None:
    """Pass 2: the 8 branches ``b = bit0 + 2·bit1 + 4·bit2`` of every state by the shoulder (bit0), elbow
    (bit1) and wrist (bit2) flips of branch 0.

    ``reachable``, ``elbow`` (|q4|, rad) per pose; ``angles (2, 3, N)`` (rad: q1, q2, q3 and q5, q6, q7 of
    branch 0); ``sin6 (N,)``; ``q_max (7,)`` (rad). Out: ``q (N, 8, 7)`` (rad, NaN where not valid),
    ``valid (N, 8)`` (reachable and every joint in its range) and ``wrist_singular (N,)``.
    """
    base = np.empty(7)
    flipped = np.empty(7)
    for s in range(rows.shape[0]):
        p = rows[s]
        reach = reachable[p]
        base[0], base[1], base[2] = angles[0, 0, s], angles[0, 1, s], angles[0, 2, s]
        base[3] = elbow[p]
        base[4], base[5], base[6] = angles[1, 0, s], angles[1, 1, s], angles[1, 2, s]
        for j in (0, 2, 4, 6):
            flipped[j] = _flip(base[j])
        for j in (1, 3, 5):
            flipped[j] = -base[j]
        for b in range(8):
            b0, b1, b2 = b & 1, (b >> 1) & 1, (b >> 2) & 1
            # Which joints the set bits flip: shoulder (1, 2, 3), elbow (3, 4, 5), wrist (5, 6, 7).
            turned = (b0, b0, b0 ^ b1, b1, b1 ^ b2, b2, b2)
            for j in range(7):
                q[s, b, j] = flipped[j] if turned[j] else base[j]
            _keep_inside(q, valid, s, b, reach, q_max)
        wrist_singular[s] = reach and sin6[s] < singular_sin
