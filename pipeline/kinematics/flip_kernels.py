"""The branch flips of joint vectors (numba), for :func:`pipeline.kinematics.branches.flip`.

A module of its own so that loading numba waits until a flip is first asked for. Each angle
is computed as numpy's formulation of it, ``π − mod(π − (q s + t), 2π)``: one product and
one sum, then the remainder with the sign of the divisor, which numba's ``%`` takes as Python
and :func:`numpy.mod` do (C's ``fmod``, exact, moved into ``[0, 2π)``, a zero remainder made
+0), so the angles equal it bit for bit (tested) without its four temporaries.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def flip_rows(  # pragma: no cover - compiled
    q: np.ndarray, branch: np.ndarray, sign: np.ndarray, shift: np.ndarray, out: np.ndarray
) -> None:
    """``out[s] = π − mod(π − (q[s] sign[b] + shift[b]), 2π)`` with ``b = branch[s]``: ``q, out (N, n)`` (rad),
    ``branch (N)`` (0–7), ``sign, shift (8, n)``."""
    count, n = q.shape
    two_pi = 2.0 * np.pi
    for s in range(count):
        b = branch[s]
        for i in range(n):
            flipped = q[s, i] * sign[b, i] + shift[b, i]
            out[s, i] = np.pi - (np.pi - flipped) % two_pi
