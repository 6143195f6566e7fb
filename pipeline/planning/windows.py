"""Sliding-window extrema along one axis, periodic or not, by window doubling.

``window_max(x, r)[i] = max_{|d| ≤ r} x[i + d]``; ``window_argmin`` adds a linear cost
``|d|·step_cost`` and carries an integer payload (the predecessor's index) with each
value. Both take ``O(log r)`` whole-array operations: a window of radius ``r`` and its
copies shifted by ``±t`` (``t ≤ r + 1``) cover the window of radius ``r + t``, and with
a linear cost every offset of the larger window is reached at its exact cost by one
of the three (offsets the shifted copies overestimate lie inside the centre one).

On a periodic axis the radius is clamped to ``n // 2`` (the whole circle), on a
non-periodic one to ``n − 1``; outside a non-periodic axis the window holds nothing.
Maxima and minima are exact (they select elements); summed costs follow the order of
the doubling, which can differ from ``|d|·step_cost`` in the last bit.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from pipeline.planning.problem import FloatArray, IntArray

NO_PAYLOAD = np.iinfo(np.int64).max


def _clamp(radius: int, size: int, periodic: bool) -> int:
    return max(0, min(radius, size // 2 if periodic else size - 1))


def _shift(x: NDArray, t: int, axis: int, periodic: bool, fill: float | int) -> NDArray:
    """``y[..., i, ...] = x[..., i + t, ...]`` along ``axis``; ``fill`` outside a non-periodic axis."""
    if periodic:
        return np.roll(x, -t, axis=axis)
    size = x.shape[axis]
    out = np.full_like(x, fill)
    if abs(t) < size:
        lead = (slice(None),) * axis
        if t >= 0:
            out[lead + (slice(0, size - t),)] = x[lead + (slice(t, size),)]
        else:
            out[lead + (slice(-t, size),)] = x[lead + (slice(0, size + t),)]
    return out


def _extreme(x: FloatArray, radius: int, axis: int, periodic: bool, maximum: bool) -> FloatArray:
    axis = axis % x.ndim
    size = x.shape[axis]
    radius = _clamp(radius, size, periodic)
    if radius == 0:
        return x
    reduce = np.maximum if maximum else np.minimum
    if radius >= (size // 2 if periodic else size - 1):
        whole = x.max(axis=axis, keepdims=True) if maximum else x.min(axis=axis, keepdims=True)
        return np.broadcast_to(whole, x.shape)
    fill = -np.inf if maximum else np.inf
    covered = 0
    out = x
    while covered < radius:
        t = min(covered + 1, radius - covered)
        out = reduce(reduce(out, _shift(out, t, axis, periodic, fill)), _shift(out, -t, axis, periodic, fill))
        covered += t
    return out


def window_max(x: FloatArray, radius: int, axis: int, periodic: bool) -> FloatArray:
    """Maximum of ``x`` over the window ``|d| ≤ radius`` along ``axis`` (−inf where empty).

    The result may be ``x`` itself or a read-only broadcast view.
    """
    return _extreme(x, radius, axis, periodic, maximum=True)


def window_min(x: FloatArray, radius: int, axis: int, periodic: bool) -> FloatArray:
    """Minimum of ``x`` over the window ``|d| ≤ radius`` along ``axis`` (+inf where empty).

    The result may be ``x`` itself or a read-only broadcast view.
    """
    return _extreme(x, radius, axis, periodic, maximum=False)


def window_argmin(
    values: FloatArray,
    payload: IntArray,
    radius: int,
    axis: int,
    periodic: bool,
    step_cost: float,
) -> tuple[FloatArray, IntArray]:
    """``min_{|d| ≤ radius} values[i + d] + |d|·step_cost`` and the payload it comes from.

    Ties keep the smaller payload. Empty windows give ``(inf, NO_PAYLOAD)``.
    """
    axis = axis % values.ndim
    radius = _clamp(radius, values.shape[axis], periodic)
    covered = 0
    best, source = values, payload
    while covered < radius:
        t = min(covered + 1, radius - covered)
        cost = t * step_cost
        new_best, new_source = best, source
        for shift in (t, -t):
            candidate = _shift(best, shift, axis, periodic, np.inf) + cost
            candidate_source = _shift(source, shift, axis, periodic, NO_PAYLOAD)
            better = (candidate < new_best) | ((candidate == new_best) & (candidate_source < new_source))
            new_best = np.where(better, candidate, new_best)
            new_source = np.where(better, candidate_source, new_source)
        best, source = new_best, new_source
        covered += t
    return best, source
