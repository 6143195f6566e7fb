"""The per-configuration passes of :func:`pipeline.kinematics.branches.branch_gravity_torques` (numba), in a
module of its own so that loading numba waits until they are first needed.

The lever sums of every branch come from one BLAS product; these two loops build its left
operand and turn its result into torques, entry by entry in the numpy formulation's order,
so the torques equal it bit for bit (tested) without its temporaries.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def lever_rows(rotations: np.ndarray, positions: np.ndarray, rows: np.ndarray) -> None:  # pragma: no cover
    """``rows (N, 2, 4n)``: for r = x, y the r-th rows of every link rotation ``rotations (N, n, 3, 3)``
    (link i's three entries at ``3i``) and the r-th coordinates of every origin ``positions (N, n, 3)`` (m)
    at ``3n + i``."""
    count, n = positions.shape[0], positions.shape[1]
    for s in range(count):
        for r in range(2):
            for i in range(n):
                for k in range(3):
                    rows[s, r, 3 * i + k] = rotations[s, i, r, k]
                rows[s, r, 3 * n + i] = positions[s, i, r]


@numba.njit(cache=True, nogil=True)
def lever_torques(  # pragma: no cover - compiled
    rotations: np.ndarray, lever: np.ndarray, factor: np.ndarray, out: np.ndarray
) -> None:
    """``out[s, f, j] = factor[f, j] · (z_jx L_y − z_jy L_x)`` with ``z_j`` the axis of joint j
    (``rotations (N, n, 3, 3)``, column 2), ``L = lever (N, 2, F, n)`` (x, y of the lever sums, kg·m)
    and ``factor (F, n)`` (g times the joint's sign in flip f, m/s²)."""
    count, flips, n = lever.shape[0], lever.shape[2], lever.shape[3]
    for s in range(count):
        for f in range(flips):
            for j in range(n):
                torque = rotations[s, j, 0, 2] * lever[s, 1, f, j] - rotations[s, j, 1, 2] * lever[s, 0, f, j]
                out[s, f, j] = factor[f, j] * torque
