"""Sliding-window extrema along one axis of an array, periodic or not.

``window_max(x, r)[i] = max_{|d| ≤ r} x[i + d]`` (and ``window_extrema``, maximum and
minimum ignoring NaN entries, i.e. absent states) use a sparse table: on the array
extended by ``r`` on each side (wrapped on a periodic axis, padded otherwise), maxima
over widths 1, 2, 4, … are
built by halving overlaps, and the window of width ``2r + 1`` is the maximum of two
overlapping power-of-two widths — ``O(log r)`` whole-array operations, each exact
(maxima select elements).

``window_min_linear(x, r, h)[i] = min_{|d| ≤ r} x[i + d] + |d|·h`` doubles the radius
instead: with ``D_ρ`` the result for radius ``ρ`` and ``t ≤ ρ + 1``,
``D_{ρ+t}[i] = min(D_ρ[i], min(D_ρ[i − t], D_ρ[i + t]) + t·h)`` — every offset of the
larger window is reached at its exact cost by one of the three terms, and offsets the
shifted terms overestimate lie inside the centre one. Summed costs follow the order of
the doubling, which can differ from ``|d|·h`` in the last bit.

On a periodic axis the radius is clamped to ``n // 2`` (the whole circle), on a
non-periodic one to ``n − 1``.
"""

from __future__ import annotations

import numpy as np

from pipeline.planning.problem import FloatArray


def _clamp(radius: int, size: int, periodic: bool) -> int:
    return max(0, min(radius, size // 2 if periodic else size - 1))


def _take(x: FloatArray, axis: int, start: int, stop: int) -> FloatArray:
    return x[(slice(None),) * axis + (slice(start, stop),)]


def _extend(x: FloatArray, radius: int, axis: int, periodic: bool, fill: float) -> FloatArray:
    """``x`` with ``radius`` entries added on both sides along ``axis`` (wrapped or ``fill``)."""
    size = x.shape[axis]
    if periodic:
        parts = [_take(x, axis, size - radius, size), x, _take(x, axis, 0, radius)]
    else:
        pad_shape = list(x.shape)
        pad_shape[axis] = radius
        pad = np.full(pad_shape, fill)
        parts = [pad, x, pad]
    return np.concatenate(parts, axis=axis)


def _sparse(table: FloatArray, axis: int, size: int, span: int, pick: np.ufunc) -> FloatArray:
    """Extremum over every window of width ``span`` of the extended ``table`` (sparse table)."""
    width = 1
    while 2 * width <= span:
        length = table.shape[axis]
        table = pick(_take(table, axis, 0, length - width), _take(table, axis, width, length))
        width *= 2
    out: FloatArray = pick(_take(table, axis, 0, size), _take(table, axis, span - width, span - width + size))
    return out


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


def window_max(x: FloatArray, radius: int, axis: int, periodic: bool) -> FloatArray:
    """Maximum over ``|d| ≤ radius`` along ``axis`` of an array without NaN.

    The result may be ``x`` itself or a read-only broadcast view.
    """
    axis = axis % x.ndim
    size = x.shape[axis]
    radius = _clamp(radius, size, periodic)
    if radius == 0:
        return x
    if radius == (size // 2 if periodic else size - 1):
        return np.broadcast_to(x.max(axis=axis, keepdims=True), x.shape)
    table = _extend(x, radius, axis, periodic, -np.inf)
    return _sparse(table, axis, size, 2 * radius + 1, np.maximum)


def window_min_linear(x: FloatArray, radius: int, axis: int, periodic: bool, step_cost: float) -> FloatArray:
    """``min_{|d| ≤ radius} x[i + d] + |d|·step_cost`` along ``axis`` (inf outside a non-periodic axis).

    ``x`` must not hold NaN. The result may be ``x`` itself.
    """
    axis = axis % x.ndim
    size = x.shape[axis]
    radius = _clamp(radius, size, periodic)
    if radius == 0:
        return x
    table = _extend(x, radius, axis, periodic, np.inf)
    covered = 0
    while covered < radius:
        t = min(covered + 1, radius - covered)
        length = table.shape[axis]
        centre = _take(table, axis, t, length - t)
        sides = np.minimum(_take(table, axis, 0, length - 2 * t), _take(table, axis, 2 * t, length))
        table = np.minimum(centre, sides + t * step_cost)
        covered += t
    return table
