"""The compiled sliding-window extrema of the joint-step screening against every offset directly."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.planning import screen_kernels


def _direct(x: np.ndarray, present: np.ndarray, radius: int, periodic: bool) -> tuple[np.ndarray, np.ndarray]:
    """Max and min over ``|d| ≤ radius`` along axis 1 of the present entries (−inf / +inf: none)."""
    size = x.shape[1]
    high = np.full(x.shape, -np.inf)
    low = np.full(x.shape, np.inf)
    offsets = range(size) if periodic and 2 * radius + 1 >= size else range(-radius, radius + 1)
    for i in range(size):
        for d in offsets:
            j = (i + d) % size if periodic else i + d
            if 0 <= j < size:
                high[:, i] = np.where(present[:, j], np.maximum(high[:, i], x[:, j]), high[:, i])
                low[:, i] = np.where(present[:, j], np.minimum(low[:, i], x[:, j]), low[:, i])
    return high, low


@pytest.mark.parametrize("seed", range(12))
def test_parameter_extrema_are_the_periodic_window_extrema_of_the_present_sources(seed: int) -> None:
    rng = np.random.default_rng(seed)
    rows, parameters, branches, joints = int(rng.integers(1, 4)), int(rng.integers(1, 12)), 2, 3
    radius = int(rng.integers(0, 7))
    q = rng.integers(-3, 4, size=(rows, parameters, branches * joints)).astype(float)  # ties on purpose
    ok = rng.random((rows, parameters, branches)) < 0.7
    high, low = np.empty_like(q), np.empty_like(q)
    screen_kernels.parameter_extrema(q, ok, joints, radius, high, low)
    expected_high, expected_low = _direct(q, np.repeat(ok, joints, axis=2), radius, True)
    np.testing.assert_array_equal(high, expected_high)
    np.testing.assert_array_equal(low, expected_low)
