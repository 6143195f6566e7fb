"""Sliding-window extrema against direct evaluation of every offset."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.planning.windows import window_max, window_min_linear


def _offsets(size: int, radius: int, periodic: bool) -> range:
    radius = min(radius, size // 2 if periodic else size - 1)
    return range(-radius, radius + 1)


def _direct(x: np.ndarray, radius: int, axis: int, periodic: bool, cost: float, pick) -> tuple[np.ndarray, np.ndarray]:
    """Best of x[i + d] + |d|·cost over the window, and the index i + d it comes from (first met in d order)."""
    size = x.shape[axis]
    moved = np.moveaxis(x, axis, 0)
    best = np.full(moved.shape, np.nan)
    origin = np.full(moved.shape, -1)
    for i in range(size):
        for d in _offsets(size, radius, periodic):
            j = (i + d) % size if periodic else i + d
            if not 0 <= j < size:
                continue
            candidate = moved[j] + abs(d) * cost
            better = np.isnan(best[i]) | pick(candidate, best[i])
            best[i] = np.where(better & ~np.isnan(candidate), candidate, best[i])
            origin[i] = np.where(better & ~np.isnan(candidate), j, origin[i])
    return np.moveaxis(best, 0, axis), np.moveaxis(origin, 0, axis)


@pytest.mark.parametrize("seed", range(30))
def test_window_max(seed: int) -> None:
    rng = np.random.default_rng(seed)
    shape = tuple(int(s) for s in rng.integers(1, 9, size=3))
    axis = int(rng.integers(3))
    radius = int(rng.integers(0, 7))
    periodic = bool(rng.integers(2))
    x = rng.integers(-3, 4, size=shape).astype(float)  # ties on purpose
    expected_max, _ = _direct(x, radius, axis, periodic, 0.0, np.greater)
    assert np.array_equal(window_max(x, radius, axis, periodic), expected_max)  # exact: selects elements


@pytest.mark.parametrize("seed", range(30))
def test_window_min_linear(seed: int) -> None:
    rng = np.random.default_rng(seed)
    shape = tuple(int(s) for s in rng.integers(1, 9, size=3))
    axis = int(rng.integers(3))
    radius = int(rng.integers(0, 7))
    periodic = bool(rng.integers(2))
    cost = float(rng.choice([0.0, 0.25, 1.0]))  # multiples of 1/4: the sums are exact
    x = rng.integers(0, 6, size=shape).astype(float)
    x[rng.random(shape) < 0.2] = np.inf
    expected, _ = _direct(x, radius, axis, periodic, cost, np.less)
    assert np.array_equal(window_min_linear(x, radius, axis, periodic, cost), expected)
