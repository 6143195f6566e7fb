"""Sliding-window extrema along one axis of an array, periodic or not.

Both extend the array by the radius ``r`` on each side (wrapped on a periodic axis,
padded with the neutral value otherwise).

* :func:`window_max`: ``max_{|d| ≤ r} x[i + d]`` (float64) in one compiled pass, blocks
  of prefix and suffix maxima (:mod:`pipeline.planning.window_kernels`). Exact (maxima
  select elements).
* :func:`window_min_linear`: ``min_{|d| ≤ r} x[i + d] + |d|·h``, by doubling the radius:
  with ``D_ρ`` the result for radius ``ρ`` and ``t ≤ ρ + 1``,
  ``D_{ρ+t}[i] = min(D_ρ[i], min(D_ρ[i − t], D_ρ[i + t]) + t·h)`` — every offset of the
  larger window is reached at its exact cost by one of the three terms, and offsets
  the shifted terms overestimate lie inside the centre one. Summed costs follow the
  order of the doubling and can differ from ``|d|·h`` in the last bit.

On a periodic axis the radius is clamped to ``n // 2`` (the whole circle), on a
non-periodic one to ``n − 1``.
"""

from __future__ import annotations

import numpy as np

from pipeline.types import FloatArray


def _clamp(radius: int, size: int, periodic: bool) -> int:
    largest = size // 2 if periodic else size - 1
    return radius if radius < largest else largest


def _extend(x: np.ndarray, radius: int, periodic: bool, fill: float | int) -> np.ndarray:
    """``x`` with ``radius`` entries added on both sides of its first axis (wrapped or ``fill``)."""
    if periodic:
        return np.concatenate([x[x.shape[0] - radius :], x, x[:radius]])
    pad = np.full((radius,) + x.shape[1:], fill, dtype=x.dtype)
    return np.concatenate([pad, x, pad])


def window_max(x: FloatArray, radius: int, axis: int, periodic: bool) -> FloatArray:
    """Maximum over ``|d| ≤ radius`` along ``axis`` (−inf outside a non-periodic axis).

    The result may be ``x`` itself or a read-only broadcast view.
    """
    size = x.shape[axis]
    radius = _clamp(radius, size, periodic)
    if radius == 0:
        return x
    if radius == (size // 2 if periodic else size - 1):
        return np.broadcast_to(x.max(axis=axis, keepdims=True), x.shape)
    from pipeline.planning import window_kernels  # loads numba on first use

    contiguous = np.ascontiguousarray(x, dtype=np.float64)
    outer = int(np.prod(x.shape[:axis], dtype=np.int64))
    view = contiguous.reshape(outer, size, -1)
    result = np.empty_like(view)
    window_kernels.window_max(view, radius, periodic, result)
    return result.reshape(x.shape)


def window_min_linear(x: FloatArray, radius: int, axis: int, periodic: bool, step_cost: float) -> FloatArray:
    """``min_{|d| ≤ radius} x[i + d] + |d|·step_cost`` along ``axis`` (+inf outside a non-periodic axis).

    ``x`` must not hold NaN. The result may be ``x`` itself.
    """
    size = x.shape[axis]
    radius = _clamp(radius, size, periodic)
    if radius == 0:
        return x
    table = _extend(x.swapaxes(axis, 0), radius, periodic, np.inf)
    return doubling(table, radius, step_cost).swapaxes(0, axis)


def doubling(table: FloatArray, radius: int, step_cost: float) -> FloatArray:
    """:func:`window_min_linear`'s doubling along the first axis of ``table`` extended by ``radius``
    (clamped) on each side: ``n + 2·radius`` entries in, ``n`` out, each from the ``2·radius + 1``
    entries centred on it by the same operations in the same order, whatever ``n`` is (so a
    window of ``2·radius + 1`` entries alone gives its centre's value bit for bit)."""
    covered = 0
    while covered < radius:
        t = min(covered + 1, radius - covered)
        side = np.minimum(table[: -2 * t], table[2 * t :])
        side += t * step_cost
        table = np.minimum(side, table[t:-t])
        covered += t
    return table


def clamped_radius(radius: int, size: int, periodic: bool) -> int:
    """The radius the window functions use along an axis of ``size`` (``size // 2`` periodic, ``size − 1`` not)."""
    return _clamp(radius, size, periodic)
