"""The former one-Jacobian-at-a-time Gram eigenvalue kernel, the reference the lane kernels of
:mod:`pipeline.indices.gram_kernels` must equal bit for bit."""

from __future__ import annotations

import math

import numba
import numpy as np

# QL sweeps per eigenvalue before giving up (two or three suffice in practice; LAPACK allows 30).
_MAX_SWEEPS = 60


@numba.njit(inline="always")
def _gram(jac: np.ndarray, s: int, a: np.ndarray, m: int, n: int) -> bool:
    """``a = J Jᵀ`` of ``jac[s]`` (``m × n``; both triangles); False when ``J`` has a non-finite entry."""
    for i in range(m):
        for k in range(n):
            if not math.isfinite(jac[s, i, k]):
                return False
    for i in range(m):
        for j in range(i + 1):
            acc = 0.0
            for k in range(n):
                acc += jac[s, i, k] * jac[s, j, k]
            a[i, j] = acc
            a[j, i] = acc
    return True


@numba.njit(inline="always")
def _tridiagonalise(a: np.ndarray, d: np.ndarray, e: np.ndarray, v: np.ndarray, w: np.ndarray, m: int) -> None:
    """Householder reduction of the symmetric ``a (m, m)`` (overwritten) to its diagonal ``d (m)``
    and off-diagonal ``e (m)`` (``e[i]`` couples rows ``i`` and ``i + 1``; ``e[m − 1] = 0``)."""
    for k in range(m - 2):
        # Reflect a[k+1:, k] onto its first coordinate: H = I − β v vᵀ.
        norm2 = 0.0
        for i in range(k + 1, m):
            norm2 += a[i, k] * a[i, k]
        d[k] = a[k, k]
        if norm2 == 0.0:
            e[k] = 0.0
            continue
        x0 = a[k + 1, k]
        alpha = -math.sqrt(norm2) if x0 >= 0.0 else math.sqrt(norm2)
        e[k] = alpha
        for i in range(k + 1, m):
            v[i] = a[i, k]
        v[k + 1] = x0 - alpha
        vv = norm2 - x0 * x0 + v[k + 1] * v[k + 1]
        beta = 2.0 / vv
        # A₂₂ ← H A₂₂ H = A₂₂ − v wᵀ − w vᵀ with p = β A₂₂ v and w = p − (β vᵀp / 2) v.
        vp = 0.0
        for i in range(k + 1, m):
            acc = 0.0
            for j in range(k + 1, m):
                acc += a[i, j] * v[j]
            w[i] = beta * acc
            vp += v[i] * w[i]
        half = 0.5 * beta * vp
        for i in range(k + 1, m):
            w[i] -= half * v[i]
        for i in range(k + 1, m):
            for j in range(k + 1, i + 1):
                value = a[i, j] - v[i] * w[j] - w[i] * v[j]
                a[i, j] = value
                a[j, i] = value
    if m >= 2:
        d[m - 2] = a[m - 2, m - 2]
        e[m - 2] = a[m - 1, m - 2]
    d[m - 1] = a[m - 1, m - 1]
    e[m - 1] = 0.0


@numba.njit(inline="always")
def _tridiagonal_eigenvalues(d: np.ndarray, e: np.ndarray, m: int) -> bool:
    """Every eigenvalue of the symmetric tridiagonal ``(d, e)`` (order ``m``) into ``d`` (unordered) by
    implicit QL with Wilkinson's shift; ``e`` is destroyed. False if an eigenvalue did not converge."""
    for low in range(m):
        sweeps = 0
        while True:
            # The first negligible off-diagonal entry at or after `low` splits the matrix there.
            end = low
            while end < m - 1:
                scale = abs(d[end]) + abs(d[end + 1])
                if abs(e[end]) + scale == scale:
                    break
                end += 1
            if end == low:
                break
            sweeps += 1
            if sweeps > _MAX_SWEEPS:
                return False
            # Shift: the eigenvalue of the leading 2×2 block closer to d[low].
            g = (d[low + 1] - d[low]) / (2.0 * e[low])
            r = math.sqrt(g * g + 1.0)
            g = d[end] - d[low] + e[low] / (g + (r if g >= 0.0 else -r))
            s, c, p = 1.0, 1.0, 0.0
            deflated = False
            for i in range(end - 1, low - 1, -1):
                f = s * e[i]
                b = c * e[i]
                r = math.sqrt(f * f + g * g)
                e[i + 1] = r
                if r == 0.0:
                    d[i + 1] -= p
                    e[end] = 0.0
                    deflated = True
                    break
                s = f / r
                c = g / r
                g = d[i + 1] - p
                r = (d[i] - g) * s + 2.0 * c * b
                p = s * r
                d[i + 1] = g + p
                g = c * r - b
            if deflated:
                continue
            d[low] -= p
            e[low] = g
            e[end] = 0.0
    return True


@numba.njit(inline="always")
def _extreme_eigenvalues(jac: np.ndarray, least: np.ndarray, largest: np.ndarray, m: int, n: int) -> None:
    """The kernels' loop over ``jac (N, m, n)``; inlined, so that constant ``m`` and ``n`` unroll it."""
    a = np.empty((m, m))
    d = np.empty(m)
    e = np.empty(m)
    v = np.empty(m)
    w = np.empty(m)
    for s in range(jac.shape[0]):
        if not _gram(jac, s, a, m, n):
            least[s] = np.nan
            largest[s] = np.nan
            continue
        _tridiagonalise(a, d, e, v, w, m)
        if not _tridiagonal_eigenvalues(d, e, m):
            least[s] = np.nan
            largest[s] = np.nan
            continue
        lo, hi = d[0], d[0]
        for i in range(1, m):
            lo = min(lo, d[i])
            hi = max(hi, d[i])
        least[s] = lo
        largest[s] = hi


@numba.njit
def scalar_extreme_eigenvalues(jac: np.ndarray, least: np.ndarray, largest: np.ndarray) -> None:
    """The least and largest eigenvalue of ``J Jᵀ`` for every ``J`` in ``jac (N, m, n)`` into
    ``least (N)`` and ``largest (N)`` (units of J squared; NaN for a non-finite J or no convergence)."""
    _extreme_eigenvalues(jac, least, largest, jac.shape[1], jac.shape[2])
