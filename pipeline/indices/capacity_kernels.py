"""The per-joint force capacity λ_i and λ_sat (numba), for :func:`pipeline.indices.force_capacity_from_torques`.

A module of its own so that loading numba waits until a force capacity is first asked for.
The arithmetic is that of the definition in :mod:`pipeline.indices.force_capacity`, in the
same order (one subtraction and one division per joint), so the values equal numpy's
evaluation of it bit for bit; one pass over each row replaces the seven temporaries
numpy needs.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def capacity_rows(  # pragma: no cover - compiled
    tau_w: np.ndarray,
    tau_g: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    zero_limit: np.ndarray,
    lam: np.ndarray,
    lam_sat: np.ndarray,
    joint: np.ndarray,
    outside_any: np.ndarray,
    unloaded: np.ndarray,
) -> None:
    """Rows ``(N, n)`` of ``τ_w`` and ``τ_g`` (N·m) against the limits ``low``/``high`` ``(n)``.

    ``zero_limit (n)``: ``|τ_w,i|`` at or below it counts as zero. Writes ``lam (N, n)``
    (λ_i), ``lam_sat (N)`` and its ``joint (N)`` (the first least λ_i, or the first NaN, as
    :func:`numpy.argmin`; −1 when λ_sat is +∞), ``outside_any (N)`` (gravity alone outside
    a limit) and ``unloaded (N)`` (every τ_w,i zero).
    """
    rows, n = tau_w.shape
    for r in range(rows):
        best = 0
        outside = False
        all_zero = True
        for i in range(n):
            w = tau_w[r, i]
            g = tau_g[r, i]
            if abs(w) <= zero_limit[i]:
                value = np.inf
            else:
                all_zero = False
                value = ((high[i] if w > 0.0 else low[i]) - g) / w
                if value <= 0.0:  # −0.0 too, as numpy's maximum(λ, 0) gives +0.0; NaN stays
                    value = 0.0
            if g > high[i] or g < low[i]:
                value = 0.0
                outside = True
            lam[r, i] = value
            current = lam[r, best]
            if i > 0 and not math.isnan(current) and (value < current or math.isnan(value)):
                best = i
        lam_sat[r] = lam[r, best]
        joint[r] = -1 if math.isinf(lam_sat[r]) else best
        outside_any[r] = outside
        unloaded[r] = all_zero


@numba.njit(cache=True, nogil=True)
def outside_limits(  # pragma: no cover - compiled
    tau: np.ndarray, low: np.ndarray, high: np.ndarray, outside: np.ndarray
) -> None:
    """``outside (N)``: a torque of the row ``tau (N, n)`` (N·m) above ``high`` or below ``low`` ``(n)``, as
    :func:`capacity_rows` flags gravity alone (a NaN torque is inside)."""
    rows, n = tau.shape
    for r in range(rows):
        found = False
        for i in range(n):
            if tau[r, i] > high[i] or tau[r, i] < low[i]:
                found = True
                break
        outside[r] = found
