"""Condition number, manipulability and the scaled condition number against the SVD."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.indices import (
    GRAM_CONDITION_LIMIT,
    condition_number,
    conditioning,
    manipulability,
    natural_length,
    scaled_condition_number,
    singular_values,
)
from pipeline.robots import Tool
from tests.indices.pinocchio_reference import random_q, reference


def test_condition_number_and_manipulability_match_svd() -> None:
    q = random_q(2000, seed=70)
    jac, _, _, _ = reference(q, tool=Tool())
    sigma = np.linalg.svd(jac, compute_uv=False)
    ours = conditioning(jac)
    np.testing.assert_allclose(ours.singular_values, sigma, rtol=1e-9)
    np.testing.assert_allclose(ours.condition_number, sigma[:, 0] / sigma[:, -1], rtol=1e-9)
    # The compiled extreme eigenvalues and LAPACK's agree to a few ε κ² relative.
    kappa = ours.condition_number
    assert np.all(np.abs(condition_number(jac) - kappa) <= 4 * np.finfo(float).eps * kappa**2 * kappa)
    # √det(J Jᵀ) is accurate where J is well conditioned.
    well = ours.condition_number < 100
    det = np.sqrt(np.linalg.det(jac[well] @ np.swapaxes(jac[well], -1, -2)))
    np.testing.assert_allclose(manipulability(jac[well]), det, rtol=1e-9)
    # The sample exercises both the Gram path and the SVD fallback.
    assert 0 < np.sum(ours.condition_number > GRAM_CONDITION_LIMIT) < 2000
    # Any leading shape, the fallback included.
    shaped = conditioning(jac.reshape(4, 5, 100, 6, 7))
    np.testing.assert_array_equal(shaped.singular_values.reshape(2000, 6), ours.singular_values)
    np.testing.assert_array_equal(shaped.manipulability.ravel(), ours.manipulability)


@pytest.mark.parametrize(
    "q",
    [
        pytest.param([0.3, 0.5, -0.2, 1e-7, 0.4, 0.9, 0.1], id="elbow-stretched"),
        pytest.param([0.3, 1e-8, -0.2, -1.1, 0.4, 1e-8, 0.1], id="shoulder-and-wrist-aligned"),
        pytest.param([0.0, 1e-9, 0.0, 0.0, 0.0, 0.0, 0.0], id="upright"),
        pytest.param([0.2, 2e-6, 0.3, 1.3, -0.5, 3e-6, 0.0], id="near-shoulder-and-wrist"),
    ],
)
def test_conditioning_near_singularities(q: list[float]) -> None:
    jac, _, _, _ = reference(np.array([q]), tool=Tool())
    sigma = np.linalg.svd(jac[0], compute_uv=False)
    ours = singular_values(jac)[0]
    # Small singular values are only determined to ε σ_max absolute (LAPACK's bound).
    np.testing.assert_allclose(ours, sigma, rtol=1e-9, atol=1e-15 * sigma[0])
    assert condition_number(jac)[0] > 1e5
    kappa = sigma[0] / sigma[-1]
    assert condition_number(jac)[0] == pytest.approx(kappa, rel=1e-9 * max(1.0, kappa * 1e-6))


def test_scaled_condition_number_is_unit_free() -> None:
    q = random_q(500, seed=71)
    jac, _, _, _ = reference(q, tool=Tool())
    np.testing.assert_allclose(scaled_condition_number(jac, 1.0), condition_number(jac), rtol=1e-12)
    in_mm = jac * np.array([1e3] * 3 + [1.0] * 3)[:, None]  # linear rows in mm/rad
    np.testing.assert_allclose(scaled_condition_number(in_mm, 341.0), scaled_condition_number(jac, 0.341), rtol=1e-9)
    with pytest.raises(ValueError, match=r"characteristic length must be positive"):
        scaled_condition_number(jac, 0.0)


def test_natural_length_of_the_iiwa14() -> None:
    """Pinned: 0.341 m at the flange over 5,000 seeded configurations (±0.01 m between seeds)."""
    q = random_q(5000, seed=72)
    jac, _, _, _ = reference(q, tool=Tool())
    length = natural_length(jac)
    assert length == pytest.approx(0.341, abs=0.01)
    best = np.mean(1.0 / scaled_condition_number(jac, length))
    for other in (0.5 * length, 2.0 * length, 1.0):
        assert np.mean(1.0 / scaled_condition_number(jac, other)) < best
