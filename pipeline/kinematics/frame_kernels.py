"""Link frames and TCP Jacobian columns of a serial arm (numba), for :mod:`pipeline.kinematics.forward`.

A module of its own so that loading numba waits until frames are first asked for.
Both kernels do the arithmetic of the numpy formulation in :mod:`pipeline.kinematics.forward`
entry by entry and in the same order (products with the fixed joint-origin entries that
are exactly 0 skipped, sums started from 0.0), so their results equal it bit for bit;
one pass per configuration replaces the numpy temporaries. Sines and cosines are taken
as inputs (numpy's), so that they too are the same.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, inline="always")
def _row_product(rot: np.ndarray, r: int, column: np.ndarray) -> float:
    """``0.0 + Σ_k rot[r, k] column[k]`` over the non-zero ``column[k]``, in k order."""
    total = 0.0
    for k in range(3):
        if column[k] != 0.0:
            total = total + rot[r, k] * column[k]
    return total


@numba.njit(cache=True, nogil=True)
def link_frames(  # pragma: no cover - compiled
    origin_rot: np.ndarray,
    origin_pos: np.ndarray,
    cos_q: np.ndarray,
    sin_q: np.ndarray,
    rotations: np.ndarray,
    positions: np.ndarray,
) -> None:
    """World frames of links 1..n: ``origin_rot (n, 3, 3)``, ``origin_pos (n, 3)`` (m), ``cos_q, sin_q (N, n)``
    → ``rotations (N, n, 3, 3)``, ``positions (N, n, 3)`` (m)."""
    count, n = cos_q.shape
    rot = np.empty((3, 3))
    pos = np.empty(3)
    fixed = np.empty((3, 3))
    for s in range(count):
        for r in range(3):
            pos[r] = 0.0
            for k in range(3):
                rot[r, k] = 1.0 if r == k else 0.0
        for i in range(n):
            for r in range(3):
                positions[s, i, r] = pos[r] + _row_product(rot, r, origin_pos[i])
                for c in range(3):
                    fixed[r, c] = _row_product(rot, r, origin_rot[i, :, c])
            c_i, s_i = cos_q[s, i], sin_q[s, i]
            for r in range(3):
                rotations[s, i, r, 0] = fixed[r, 0] * c_i + fixed[r, 1] * s_i
                rotations[s, i, r, 1] = fixed[r, 1] * c_i - fixed[r, 0] * s_i
                rotations[s, i, r, 2] = fixed[r, 2]
            for r in range(3):
                pos[r] = positions[s, i, r]
                for k in range(3):
                    rot[r, k] = rotations[s, i, r, k]


@numba.njit(cache=True, nogil=True)
def jacobian_columns(  # pragma: no cover - compiled
    rotations: np.ndarray, positions: np.ndarray, p_tcp: np.ndarray, jac: np.ndarray
) -> None:
    """Columns ``[z_i × (p_tcp − o_i); z_i]`` from ``rotations (N, n, 3, 3)``, ``positions (N, n, 3)`` and
    ``p_tcp (N, 3)`` (m, base frame) into ``jac (N, 6, n)``."""
    count, n = positions.shape[0], positions.shape[1]
    for s in range(count):
        for i in range(n):
            a0, a1, a2 = rotations[s, i, 0, 2], rotations[s, i, 1, 2], rotations[s, i, 2, 2]
            l0 = p_tcp[s, 0] - positions[s, i, 0]
            l1 = p_tcp[s, 1] - positions[s, i, 1]
            l2 = p_tcp[s, 2] - positions[s, i, 2]
            jac[s, 0, i] = a1 * l2 - a2 * l1
            jac[s, 1, i] = a2 * l0 - a0 * l2
            jac[s, 2, i] = a0 * l1 - a1 * l0
            jac[s, 3, i] = a0
            jac[s, 4, i] = a1
            jac[s, 5, i] = a2
