"""The extreme eigenvalues of Gram matrices ``J Jᵀ`` (numba), for :func:`pipeline.indices.condition_number`.

A module of its own so that loading numba waits until a condition number is first asked for.

Per Jacobian ``J (m, n)``: the Gram matrix ``G = J Jᵀ`` (lower triangle, each entry one dot
product), a Householder reduction of ``G`` to a symmetric tridiagonal matrix (an orthogonal
similarity: same eigenvalues), then the implicit QL iteration with Wilkinson's shift on
the tridiagonal matrix for all its eigenvalues, of which the least and the largest are
kept. Both steps are backward stable: each eigenvalue is exact for a matrix within a
few ``ε ‖G‖`` of ``G``, the accuracy of LAPACK's ``syevd`` behind :func:`numpy.linalg.eigvalsh`
(the two agree to a few ``ε λ_max`` absolute, tested). For the 6×7 Jacobian of the iiwa
this takes about a tenth of the time of a batched ``eigvalsh``, which calls LAPACK once per
6×6 matrix.

**Lanes.** The QL iteration is a chain of square roots and divisions, each waiting for the
last. So the kernels work on :data:`LANES` Jacobians at once, entry by entry across them:
the chains of different Jacobians are independent and the processor overlaps them. Each
Jacobian still goes through exactly the operations of the one-at-a-time algorithm, in the
same order (a lane whose iteration has converged, or that waits for the others, computes
but keeps nothing), so the values are the same bit for bit (tested against the
one-at-a-time kernel, ``tests/indices/scalar_gram.py``).

A Jacobian with a non-finite entry gets NaN for both eigenvalues. Entries are assumed
to be of moderate size (the squares of the tridiagonal entries must not overflow:
``|J| ≲ 1e75``), as Jacobians in m/rad and rad/rad are.
"""

from __future__ import annotations

import math

import numba
import numpy as np

# QL sweeps per eigenvalue before giving up (two or three suffice in practice; LAPACK allows 30).
_MAX_SWEEPS = 60
# Jacobians evaluated side by side (measured on 230,000 iiwa Jacobians: 8 lanes take about
# two thirds of the time of one at a time).
LANES = 8
# error_model="numpy" below: lanes whose results are not kept may divide by zero; IEEE values there.


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _load(jac: np.ndarray, start: int, x: np.ndarray, bad: np.ndarray, m: int, n: int) -> None:
    """``x[:, :, l] = jac[start + l]`` for each lane (the last Jacobian repeated past the end);
    ``bad[l]``: that Jacobian has a non-finite entry."""
    total = jac.shape[0]
    for lane in range(LANES):
        s = min(start + lane, total - 1)
        finite = True
        for i in range(m):
            for k in range(n):
                value = jac[s, i, k]
                x[i, k, lane] = value
                finite = finite and math.isfinite(value)
        bad[lane] = not finite


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _gram(x: np.ndarray, a: np.ndarray, acc: np.ndarray, m: int, n: int) -> None:
    """``a = J Jᵀ`` (both triangles) of every lane's ``J = x[:, :, l]``, each entry ``0 + Σ_k`` in k order."""
    for i in range(m):
        for j in range(i + 1):
            for lane in range(LANES):
                acc[lane] = 0.0
            for k in range(n):
                for lane in range(LANES):
                    acc[lane] += x[i, k, lane] * x[j, k, lane]
            for lane in range(LANES):
                a[i, j, lane] = acc[lane]
                a[j, i, lane] = acc[lane]


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _tridiagonalise(
    a: np.ndarray,
    d: np.ndarray,
    e: np.ndarray,
    v: np.ndarray,
    w: np.ndarray,
    acc: np.ndarray,
    beta: np.ndarray,
    vp: np.ndarray,
    skip: np.ndarray,
    m: int,
) -> None:
    """Householder reduction of each lane's symmetric ``a[:, :, l]`` (overwritten) to its diagonal
    ``d[:, l]`` and off-diagonal ``e[:, l]`` (``e[i]`` couples rows ``i`` and ``i + 1``; ``e[m − 1] = 0``)."""
    for k in range(m - 2):
        # Reflect a[k+1:, k] onto its first coordinate: H = I − β v vᵀ (nothing to do where it is zero).
        for lane in range(LANES):
            acc[lane] = 0.0
        for i in range(k + 1, m):
            for lane in range(LANES):
                acc[lane] += a[i, k, lane] * a[i, k, lane]
        for lane in range(LANES):
            norm2 = acc[lane]
            d[k, lane] = a[k, k, lane]
            skip[lane] = norm2 == 0.0
            x0 = a[k + 1, k, lane]
            alpha = -math.sqrt(norm2) if x0 >= 0.0 else math.sqrt(norm2)
            e[k, lane] = 0.0 if skip[lane] else alpha
            for i in range(k + 1, m):
                v[i, lane] = a[i, k, lane]
            v[k + 1, lane] = x0 - alpha
            vv = norm2 - x0 * x0 + v[k + 1, lane] * v[k + 1, lane]
            beta[lane] = 2.0 / vv
            vp[lane] = 0.0
        # A₂₂ ← H A₂₂ H = A₂₂ − v wᵀ − w vᵀ with p = β A₂₂ v and w = p − (β vᵀp / 2) v.
        for i in range(k + 1, m):
            for lane in range(LANES):
                acc[lane] = 0.0
            for j in range(k + 1, m):
                for lane in range(LANES):
                    acc[lane] += a[i, j, lane] * v[j, lane]
            for lane in range(LANES):
                w[i, lane] = beta[lane] * acc[lane]
                vp[lane] += v[i, lane] * w[i, lane]
        for lane in range(LANES):
            half = 0.5 * beta[lane] * vp[lane]
            for i in range(k + 1, m):
                w[i, lane] -= half * v[i, lane]
        for i in range(k + 1, m):
            for j in range(k + 1, i + 1):
                for lane in range(LANES):
                    value = a[i, j, lane] - v[i, lane] * w[j, lane] - w[i, lane] * v[j, lane]
                    if not skip[lane]:
                        a[i, j, lane] = value
                        a[j, i, lane] = value
    for lane in range(LANES):
        if m >= 2:
            d[m - 2, lane] = a[m - 2, m - 2, lane]
            e[m - 2, lane] = a[m - 1, m - 2, lane]
        d[m - 1, lane] = a[m - 1, m - 1, lane]
        e[m - 1, lane] = 0.0


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _tridiagonal_eigenvalues(
    d: np.ndarray,
    e: np.ndarray,
    bad: np.ndarray,
    moving: np.ndarray,
    end: np.ndarray,
    sweeps: np.ndarray,
    g: np.ndarray,
    s: np.ndarray,
    c: np.ndarray,
    p: np.ndarray,
    m: int,
) -> None:
    """Every eigenvalue of each lane's symmetric tridiagonal ``(d[:, l], e[:, l])`` into ``d[:, l]``
    (unordered) by implicit QL with Wilkinson's shift; ``e`` is destroyed. ``bad[l]`` is set for a
    lane whose eigenvalue did not converge and lanes already bad are left alone.

    All lanes work on the same eigenvalue ``low`` and sweep together; a lane whose ``low`` has
    split off, or whose sweep has not reached row ``i`` yet, computes row ``i`` but keeps nothing.
    """
    for low in range(m):
        for lane in range(LANES):
            sweeps[lane] = 0
        while True:
            any_moving = False
            for lane in range(LANES):
                # The first negligible off-diagonal entry at or after `low` splits the matrix there.
                split, d_split = m - 1, d[m - 1, lane]
                for j in range(m - 2, low - 1, -1):
                    scale = abs(d[j, lane]) + abs(d[j + 1, lane])
                    negligible = abs(e[j, lane]) + scale == scale
                    split = j if negligible else split
                    d_split = d[j, lane] if negligible else d_split
                end[lane] = split
                on = (not bad[lane]) and split != low
                count = sweeps[lane] + (1 if on else 0)
                sweeps[lane] = count
                failed = on and count > _MAX_SWEEPS
                bad[lane] = bad[lane] or failed
                on = on and not failed
                moving[lane] = on
                any_moving = any_moving or on
                # Shift: the eigenvalue of the leading 2×2 block closer to d[low].
                shift = (d[low + 1, lane] - d[low, lane]) / (2.0 * e[low, lane]) if low < m - 1 else 0.0
                root = math.sqrt(shift * shift + 1.0)
                g[lane] = d_split - d[low, lane] + e[low, lane] / (shift + (root if shift >= 0.0 else -root))
                s[lane], c[lane], p[lane] = 1.0, 1.0, 0.0
            if not any_moving:
                break
            for i in range(m - 2, low - 1, -1):
                for lane in range(LANES):
                    on = moving[lane] and i < end[lane]
                    f = s[lane] * e[i, lane]
                    b = c[lane] * e[i, lane]
                    r = math.sqrt(f * f + g[lane] * g[lane])
                    e[i + 1, lane] = r if on else e[i + 1, lane]
                    if on and r == 0.0:  # rare: the matrix splits here; the sweep ends for this lane
                        d[i + 1, lane] -= p[lane]
                        e[end[lane], lane] = 0.0
                        moving[lane] = False
                        end[lane] = -1
                        continue
                    s_next = f / r
                    c_next = g[lane] / r
                    g_next = d[i + 1, lane] - p[lane]
                    r = (d[i, lane] - g_next) * s_next + 2.0 * c_next * b
                    p_next = s_next * r
                    d[i + 1, lane] = g_next + p_next if on else d[i + 1, lane]
                    g[lane] = c_next * r - b if on else g[lane]
                    s[lane] = s_next if on else s[lane]
                    c[lane] = c_next if on else c[lane]
                    p[lane] = p_next if on else p[lane]
            for lane in range(LANES):
                if moving[lane]:
                    d[low, lane] -= p[lane]
                    e[low, lane] = g[lane]
                    e[end[lane], lane] = 0.0


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _extreme_eigenvalues(jac: np.ndarray, least: np.ndarray, largest: np.ndarray, m: int, n: int) -> None:
    """The kernels' loop over ``jac (N, m, n)``, :data:`LANES` at a time; inlined, so that constant ``m``
    and ``n`` unroll it."""
    x = np.empty((m, n, LANES))
    a = np.empty((m, m, LANES))
    d, e, v, w = np.empty((m, LANES)), np.empty((m, LANES)), np.empty((m, LANES)), np.empty((m, LANES))
    acc, beta, vp = np.empty(LANES), np.empty(LANES), np.empty(LANES)
    g, s, c, p = np.empty(LANES), np.empty(LANES), np.empty(LANES), np.empty(LANES)
    bad, skip, moving = np.empty(LANES, np.bool_), np.empty(LANES, np.bool_), np.empty(LANES, np.bool_)
    end, sweeps = np.empty(LANES, np.int64), np.empty(LANES, np.int64)
    total = jac.shape[0]
    for start in range(0, total, LANES):
        _load(jac, start, x, bad, m, n)
        _gram(x, a, acc, m, n)
        _tridiagonalise(a, d, e, v, w, acc, beta, vp, skip, m)
        _tridiagonal_eigenvalues(d, e, bad, moving, end, sweeps, g, s, c, p, m)
        for lane in range(min(LANES, total - start)):
            if bad[lane]:
                least[start + lane] = np.nan
                largest[start + lane] = np.nan
                continue
            lo, hi = d[0, lane], d[0, lane]
            for i in range(1, m):
                lo = min(lo, d[i, lane])
                hi = max(hi, d[i, lane])
            least[start + lane] = lo
            largest[start + lane] = hi


@numba.njit(cache=True, nogil=True, error_model="numpy")
def gram_extreme_eigenvalues(jac: np.ndarray, least: np.ndarray, largest: np.ndarray) -> None:  # pragma: no cover
    """The least and largest eigenvalue of ``J Jᵀ`` for every ``J`` in ``jac (N, m, n)`` into
    ``least (N)`` and ``largest (N)`` (units of J squared; NaN for a non-finite J or no convergence)."""
    _extreme_eigenvalues(jac, least, largest, jac.shape[1], jac.shape[2])


@numba.njit(cache=True, nogil=True, error_model="numpy")
def gram_extreme_eigenvalues_6x7(jac: np.ndarray, least: np.ndarray, largest: np.ndarray) -> None:  # pragma: no cover
    """:func:`gram_extreme_eigenvalues` for ``jac (N, 6, 7)`` (the iiwa's TCP Jacobians), its loops unrolled
    by the compiler: the same operations in the same order, so the same values bit for bit."""
    _extreme_eigenvalues(jac, least, largest, 6, 7)
