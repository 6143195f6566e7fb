"""The wrist rotation of :func:`pipeline.kinematics.ik_srs.ik_e1` (numba), in a module of its own so that
loading numba waits until it is first needed.

``M = Ry(q4) Rz(−q3) Ry(−q2) Rz(−q1) R_F`` turned row by row, each turn ``(i, j)`` replacing rows
i and j by ``c·row_i − s·row_j`` and ``s·row_i + c·row_j`` — the arithmetic of the numpy
formulation, entry by entry in the same order, so the result equals it bit for bit.
Cosines and sines are inputs (numpy's), so that they too are the same.
"""

from __future__ import annotations

import numba
import numpy as np

# The (i, j) plane of each turn: Rz, Ry, Rz, Ry.
_PLANES = ((0, 1), (2, 0), (0, 1), (2, 0))


@numba.njit(cache=True, nogil=True)
def turned_rows(  # pragma: no cover - compiled
    rotation: np.ndarray, cos_t: np.ndarray, sin_t: np.ndarray, out: np.ndarray
) -> None:
    """``rotation (L, 3, 3)`` turned by the four angles of each of its ``B`` solutions: ``cos_t, sin_t (4, L, B)``
    → ``out (3, 3, L, B)``, entry (r, k) of every solution's matrix."""
    count, solutions = cos_t.shape[1], cos_t.shape[2]
    m = np.empty((3, 3))
    for row in range(count):
        for b in range(solutions):
            for r in range(3):
                for k in range(3):
                    m[r, k] = rotation[row, r, k]
            for t in range(4):
                i, j = _PLANES[t]
                c, s = cos_t[t, row, b], sin_t[t, row, b]
                for k in range(3):
                    a, other = m[i, k], m[j, k]
                    m[i, k] = c * a - s * other
                    m[j, k] = s * a + c * other
            for r in range(3):
                for k in range(3):
                    out[r, k, row, b] = m[r, k]
