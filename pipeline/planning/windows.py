"""Sliding-window extrema along one axis of an array, periodic or not, with their origins.

All functions extend the array by the radius ``r`` on each side (wrapped on a periodic
axis, padded with the neutral value otherwise) and work on slices of it, so each
costs ``O(log r)`` whole-array operations.

* :func:`window_max` and :func:`window_extrema` (maximum and minimum, NaN entries —
  absent states — ignored): ``max_{|d| ≤ r} x[i + d]`` by a sparse table — maxima over
  widths 1, 2, 4, … by halving overlaps, then the window of width ``2r + 1`` as the
  larger of two overlapping power-of-two widths. Exact (maxima select elements).
* :func:`window_argmin_linear`: ``min_{|d| ≤ r} x[i + d] + |d|·h`` and its payload, by
  doubling the radius: with ``D_ρ`` the result for radius ``ρ`` and ``t ≤ ρ + 1``,
  ``D_{ρ+t}[i] = min(D_ρ[i], min(D_ρ[i − t], D_ρ[i + t]) + t·h)`` — every offset of the
  larger window is reached at its exact cost by one of the three terms, and offsets
  the shifted terms overestimate lie inside the centre one. Summed costs follow the
  order of the doubling and can differ from ``|d|·h`` in the last bit.

On a periodic axis the radius is clamped to ``n // 2`` (the whole circle), on a
non-periodic one to ``n − 1``. Ties in the doubling keep the centre before the sides
and the lower side before the higher.
"""

from __future__ import annotations

import numpy as np

from pipeline.planning.problem import FloatArray, IntArray


def _clamp(radius: int, size: int, periodic: bool) -> int:
    return max(0, min(radius, size // 2 if periodic else size - 1))


def _take(x: np.ndarray, axis: int, start: int, stop: int) -> np.ndarray:
    return x[(slice(None),) * axis + (slice(start, stop),)]


def _extend(x: np.ndarray, radius: int, axis: int, periodic: bool, fill: float | int) -> np.ndarray:
    """``x`` with ``radius`` entries added on both sides along ``axis`` (wrapped or ``fill``)."""
    size = x.shape[axis]
    if periodic:
        parts = [_take(x, axis, size - radius, size), x, _take(x, axis, 0, radius)]
    else:
        pad_shape = list(x.shape)
        pad_shape[axis] = radius
        pad = np.full(pad_shape, fill, dtype=x.dtype)
        parts = [pad, x, pad]
    return np.concatenate(parts, axis=axis)


def _sparse(table: np.ndarray, axis: int, size: int, span: int, pick: np.ufunc) -> np.ndarray:
    """Extremum over every window of width ``span`` of the extended ``table`` (sparse table)."""
    width = 1
    while 2 * width <= span:
        length = table.shape[axis]
        table = pick(_take(table, axis, 0, length - width), _take(table, axis, width, length))
        width *= 2
    out: np.ndarray = pick(_take(table, axis, 0, size), _take(table, axis, span - width, span - width + size))
    return out


def window_max(x: FloatArray, radius: int, axis: int, periodic: bool) -> FloatArray:
    """Maximum over ``|d| ≤ radius`` along ``axis`` (−inf outside a non-periodic axis).

    The result may be ``x`` itself or a read-only broadcast view.
    """
    axis = axis % x.ndim
    size = x.shape[axis]
    radius = _clamp(radius, size, periodic)
    if radius == 0:
        return x
    if radius == (size // 2 if periodic else size - 1):
        return np.broadcast_to(x.max(axis=axis, keepdims=True), x.shape)
    return _sparse(_extend(x, radius, axis, periodic, -np.inf), axis, size, 2 * radius + 1, np.maximum)


def window_extrema(x: FloatArray, radius: int, axis: int, periodic: bool) -> tuple[FloatArray, FloatArray]:
    """Maximum and minimum over ``|d| ≤ radius`` along ``axis``, NaN entries ignored.

    Windows holding only NaN give NaN. The results may be ``x`` itself or read-only
    broadcast views.
    """
    axis = axis % x.ndim
    size = x.shape[axis]
    radius = _clamp(radius, size, periodic)
    if radius == 0:
        return x, x
    if radius == (size // 2 if periodic else size - 1):
        high = np.fmax.reduce(x, axis=axis, keepdims=True)
        low = np.fmin.reduce(x, axis=axis, keepdims=True)
        return np.broadcast_to(high, x.shape), np.broadcast_to(low, x.shape)
    table = _extend(x, radius, axis, periodic, np.nan)
    span = 2 * radius + 1
    return _sparse(table, axis, size, span, np.fmax), _sparse(table, axis, size, span, np.fmin)


def window_argmin_linear(
    x: FloatArray, payload: IntArray, radius: int, axis: int, periodic: bool, step_cost: float
) -> tuple[FloatArray, IntArray]:
    """``min_{|d| ≤ radius} x[i + d] + |d|·step_cost`` along ``axis`` and the payload it comes from.

    ``x`` must not hold NaN; +inf outside a non-periodic axis. The results may be the
    inputs themselves.
    """
    axis = axis % x.ndim
    size = x.shape[axis]
    radius = _clamp(radius, size, periodic)
    if radius == 0:
        return x, payload
    table = _extend(x, radius, axis, periodic, np.inf)
    origin = _extend(payload, radius, axis, periodic, 0)
    covered = 0
    while covered < radius:
        t = min(covered + 1, radius - covered)
        length = table.shape[axis] - 2 * t
        left, right = _take(table, axis, 0, length), _take(table, axis, 2 * t, 2 * t + length)
        centre = _take(table, axis, t, t + length)
        side = np.minimum(left, right)
        side_origin = np.where(right < left, _take(origin, axis, 2 * t, 2 * t + length), _take(origin, axis, 0, length))
        side += t * step_cost
        origin = np.where(side < centre, side_origin, _take(origin, axis, t, t + length))
        table = np.minimum(side, centre)
        covered += t
    return table, origin
