"""The compiled extreme eigenvalues of ``J Jᵀ`` against LAPACK, and the condition number built on them."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.indices import GRAM_CONDITION_LIMIT, condition_number, conditioning
from pipeline.indices.gram_kernels import gram_extreme_eigenvalues, gram_extreme_eigenvalues_6x7
from pipeline.kinematics.forward import tcp_jacobians
from pipeline.robots import Tool, get_robot
from tests.indices.pinocchio_reference import random_q, reference
from tests.indices.scalar_gram import scalar_extreme_eigenvalues

EPS = np.finfo(float).eps


def extremes(jac: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    least, largest = np.empty(jac.shape[0]), np.empty(jac.shape[0])
    gram_extreme_eigenvalues(np.ascontiguousarray(jac), least, largest)
    return least, largest


@pytest.mark.parametrize("shape", [(6, 7), (6, 6), (3, 7), (2, 3), (2, 2), (1, 3)])
def test_extreme_eigenvalues_match_eigvalsh(shape: tuple[int, int]) -> None:
    rng = np.random.default_rng(80 + shape[0] * 10 + shape[1])
    jac = rng.normal(size=(5_000, *shape)) * rng.uniform(0.1, 10.0, size=(5_000, 1, 1))
    least, largest = extremes(jac)
    eigen = np.linalg.eigvalsh(jac @ np.swapaxes(jac, -1, -2))
    # Both are backward stable: a few ε λ_max absolute.
    assert np.all(np.abs(least - eigen[:, 0]) <= 32 * EPS * eigen[:, -1])
    assert np.all(np.abs(largest - eigen[:, -1]) <= 32 * EPS * eigen[:, -1])


def test_the_unrolled_6x7_kernel_equals_the_generic_one_bit_for_bit() -> None:
    rng = np.random.default_rng(89)
    jac = rng.normal(size=(20_000, 6, 7)) * rng.uniform(1e-3, 10.0, size=(20_000, 1, 1))
    jac[:50, 5] = jac[:50, 4]  # rank-deficient
    jac[50:60] = 0.0
    jac[60, 2, 3], jac[61, 0, 0] = np.nan, np.inf
    least, largest = extremes(jac)
    unrolled = np.empty(jac.shape[0]), np.empty(jac.shape[0])
    gram_extreme_eigenvalues_6x7(jac, *unrolled)
    assert unrolled[0].tobytes() == least.tobytes() and unrolled[1].tobytes() == largest.tobytes()
    assert np.isnan(unrolled[0][60:62]).all() and np.isfinite(unrolled[0][62:]).all()


def _hard_jacobians(seed: int, count: int, shape: tuple[int, int]) -> np.ndarray:
    """Random Jacobians of mixed scales with rank-deficient, zero, tridiagonal, tiny and non-finite ones mixed in."""
    rng = np.random.default_rng(seed)
    jac = rng.normal(size=(count, *shape)) * rng.uniform(1e-3, 10.0, size=(count, 1, 1))
    jac[:40, -1] = jac[:40, 0]  # rank-deficient
    jac[40:50] = 0.0
    jac[50:60, :, 1:] = 0.0  # one column: a Gram matrix of rank one, reflections of zero vectors
    jac[60:70] *= 1e-160  # squares underflow
    jac[70, 0, -1], jac[71, -1, 0], jac[72, 0, 0] = np.nan, np.inf, -np.inf
    return jac[rng.permutation(count)]


@pytest.mark.parametrize("shape", [(6, 7), (6, 6), (3, 7), (2, 3), (1, 3)])
@pytest.mark.parametrize("count", [20_003, 5, 1])
def test_the_lane_kernels_equal_the_one_at_a_time_kernel_bit_for_bit(shape: tuple[int, int], count: int) -> None:
    jac = _hard_jacobians(87, max(count, 80), shape)[:count]
    want = np.empty(count), np.empty(count)
    scalar_extreme_eigenvalues(jac, *want)
    ours = extremes(jac)
    assert ours[0].tobytes() == want[0].tobytes() and ours[1].tobytes() == want[1].tobytes()
    if shape == (6, 7):
        unrolled = np.empty(count), np.empty(count)
        gram_extreme_eigenvalues_6x7(jac, *unrolled)
        assert unrolled[0].tobytes() == want[0].tobytes() and unrolled[1].tobytes() == want[1].tobytes()


def test_the_lane_kernels_equal_the_one_at_a_time_kernel_on_iiwa_jacobians() -> None:
    # Near-singular configurations (κ up to 1e8) take the most QL sweeps.
    arm = get_robot("iiwa14")
    rng = np.random.default_rng(88)
    q = random_q(4_000, seed=88)
    q[:1_000, 3] = rng.uniform(-1e-4, 1e-4, 1_000)  # elbow stretched
    q[1_000:2_000, 5] = rng.uniform(-1e-6, 1e-6, 1_000)  # wrist axes aligned
    jac = np.ascontiguousarray(tcp_jacobians(arm, Tool(), q))
    want, ours = (np.empty(q.shape[0]), np.empty(q.shape[0])), (np.empty(q.shape[0]), np.empty(q.shape[0]))
    scalar_extreme_eigenvalues(jac, *want)
    gram_extreme_eigenvalues_6x7(jac, *ours)
    assert ours[0].tobytes() == want[0].tobytes() and ours[1].tobytes() == want[1].tobytes()
    assert np.nanmax(want[1] / want[0]) > 1e12


def test_structured_matrices() -> None:
    diagonal = np.zeros((1, 6, 7))
    diagonal[0, np.arange(6), np.arange(6)] = [3.0, -1.0, 0.5, 2.0, 1e-3, 4.0]
    least, largest = extremes(diagonal)
    assert least[0] == pytest.approx(1e-6, rel=1e-12)
    assert largest[0] == pytest.approx(16.0, rel=1e-15)
    # Rank-deficient (two equal rows) and all-zero: λ_min = 0 to round-off, κ infinite or huge.
    rng = np.random.default_rng(81)
    deficient = rng.normal(size=(1, 6, 7))
    deficient[0, 3] = deficient[0, 1]
    least, largest = extremes(np.concatenate([deficient, np.zeros((1, 6, 7))]))
    assert abs(least[0]) <= 16 * EPS * largest[0]
    assert least[1] == 0.0 and largest[1] == 0.0
    assert condition_number(deficient)[0] > 1e14
    # An already tridiagonal and a 1×1 Gram matrix.
    single = np.array([[[2.0, 0.0, 0.0]]])
    assert extremes(single) == (pytest.approx([4.0]), pytest.approx([4.0]))


def test_non_finite_jacobians_give_nan_and_leave_the_others() -> None:
    rng = np.random.default_rng(82)
    jac = rng.normal(size=(4, 6, 7))
    jac[1, 2, 3] = np.nan
    jac[2, 0, 0] = np.inf
    least, largest = extremes(jac)
    assert np.isnan(least[1:3]).all() and np.isnan(largest[1:3]).all()
    clean = extremes(jac[[0, 3]])
    np.testing.assert_array_equal(least[[0, 3]], clean[0])
    np.testing.assert_array_equal(largest[[0, 3]], clean[1])
    kappa = condition_number(jac)
    assert np.isnan(kappa[1:3]).all() and np.isfinite(kappa[[0, 3]]).all()


def test_condition_number_of_iiwa_jacobians_matches_the_lapack_path() -> None:
    arm = get_robot("iiwa14")
    q = random_q(3_000, seed=83)
    # Joint limits and near-singular configurations: A2, A4, A6 close to 0 (stretched / aligned).
    at_limits = np.clip(random_q(200, seed=84) * 10.0, -np.asarray(arm.q_max_rad), np.asarray(arm.q_max_rad))
    near = random_q(300, seed=85)
    near[:100, 3] = np.random.default_rng(86).uniform(-1e-4, 1e-4, 100)
    near[100:200, 1] = np.random.default_rng(87).uniform(-1e-5, 1e-5, 100)
    near[200:, 5] = np.random.default_rng(88).uniform(-1e-3, 1e-3, 100)
    jac, _, _, _ = reference(np.concatenate([q, at_limits, near]), tool=Tool())
    ours = condition_number(jac)
    numpy_path = conditioning(jac).condition_number
    sigma = np.linalg.svd(jac, compute_uv=False)
    kappa = sigma[:, 0] / sigma[:, -1]
    gram = kappa <= GRAM_CONDITION_LIMIT
    assert 0 < np.sum(~gram) < kappa.size
    # The Gram path: within a few ε κ² of the SVD, as LAPACK's eigenvalues are; to 1e-12 where κ ≤ 50.
    assert np.all(np.abs(ours[gram] - kappa[gram]) <= 4 * EPS * kappa[gram] ** 3)
    well = kappa <= 50
    np.testing.assert_allclose(ours[well], numpy_path[well], rtol=1e-12)
    # Beyond the limit both take the SVD.
    np.testing.assert_allclose(ours[~gram], numpy_path[~gram], rtol=1e-12)
    np.testing.assert_array_equal(condition_number(jac.reshape(5, -1, 6, 7)), ours.reshape(5, -1))
