"""Kinematic conditioning of a Jacobian (seed ``002`` eq. 18, Kanso) and manipulability.

``c(J) = σ_max / σ_min`` over the singular values of ``J`` (``(..., m, n)``, m ≤ n:
the 6×7 TCP Jacobian of the iiwa); ``w(J) = √det(J Jᵀ) = Π σ_i`` (Yoshikawa).

Singular values come from the symmetric eigenvalues of the Gram matrix ``J Jᵀ``
(about twice as fast as a batched SVD), which are exact enough only while ``J`` is
well conditioned: an eigenvalue of ``J Jᵀ`` is accurate to a few ``ε λ_max``, so
``σ_min`` is accurate to about ``ε κ²`` relative (measured: at most ``1.25 ε κ²`` on
200,000 random iiwa 14 Jacobians). Wherever ``κ`` exceeds
:data:`GRAM_CONDITION_LIMIT` (1000, where ``1.25 ε κ² ≈ 3e-10``) the singular values are
recomputed with a true SVD, which stays accurate up to singular configurations.

The linear rows of a ``[linear; angular]`` Jacobian are in m/rad and the angular
rows in rad/rad, so ``c(J)`` depends on the unit of length. The scaled variant
divides the linear rows by a characteristic length L (m), making them
dimensionless. :func:`natural_length` returns the L that maximises the mean
inverse condition number ``1/κ`` over a sample of configurations — Gosselin and
Angeles' global conditioning index, a workspace average of ``1/κ ∈ (0, 1]`` that,
unlike the mean of ``κ``, is not dominated by the few samples near a singularity.
It is the one unit of length for which neither translation nor rotation dominates
the index on average; it is a property of the arm and its tool, so compute it once
from a seeded sample of the joint ranges and pass it on (0.34 m for the iiwa 14
at its flange, see the tests).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from pipeline.types import FloatArray

GRAM_CONDITION_LIMIT = 1000.0


@dataclass(frozen=True)
class Conditioning:
    """Singular values ``(..., m)`` (descending, units of J), ``condition_number`` and
    ``manipulability`` (``(...)``; ``inf`` / 0 at a singular configuration)."""

    singular_values: FloatArray
    condition_number: FloatArray
    manipulability: FloatArray


def singular_values(jacobian: FloatArray) -> FloatArray:
    """Singular values of ``jacobian[..., m, n]`` (m ≤ n), descending, shape ``(..., m)``.

    Accurate to ``3e-10`` relative or better while ``κ ≤ GRAM_CONDITION_LIMIT`` and to
    SVD accuracy (``≈ ε σ_max`` absolute) beyond.
    """
    jacobian = np.asarray(jacobian, dtype=float)
    if jacobian.ndim < 2 or jacobian.shape[-2] > jacobian.shape[-1]:
        raise ValueError(f"jacobian must have shape (..., m, n) with m <= n, got {jacobian.shape}")
    gram = jacobian @ np.swapaxes(jacobian, -1, -2)
    eigen = np.linalg.eigvalsh(gram)  # ascending
    sigma: FloatArray = np.sqrt(np.maximum(eigen[..., ::-1], 0.0))
    ill = eigen[..., 0] < eigen[..., -1] / GRAM_CONDITION_LIMIT**2
    if np.any(ill):
        sigma[ill] = np.linalg.svd(jacobian[ill], compute_uv=False)
    return sigma


def conditioning(jacobian: FloatArray) -> Conditioning:
    """Singular values, condition number σ_max/σ_min and manipulability Π σ_i of J."""
    sigma = singular_values(jacobian)
    with np.errstate(divide="ignore"):
        condition = sigma[..., 0] / sigma[..., -1]
    return Conditioning(
        singular_values=sigma,
        condition_number=condition,
        manipulability=np.prod(sigma, axis=-1),
    )


def condition_number(jacobian: FloatArray) -> FloatArray:
    """Eq. (18): ``σ_max / σ_min`` of ``jacobian[..., m, n]``, shape ``(...)`` (``inf`` when singular).

    Only the extreme eigenvalues of ``J Jᵀ`` are needed: they come from a compiled kernel
    (:mod:`pipeline.indices.gram_kernels`, as accurate as :func:`numpy.linalg.eigvalsh`:
    measured at most ``1.7 ε κ²`` relative from the SVD's value on 20,000 random iiwa 14
    Jacobians, against ``0.9 ε κ²`` for :func:`singular_values`), with the same SVD fallback
    beyond ``GRAM_CONDITION_LIMIT``. NaN for a Jacobian with a non-finite entry.
    """
    from pipeline.indices import gram_kernels  # loads numba on first use

    jacobian = np.asarray(jacobian, dtype=float)
    if jacobian.ndim < 2 or jacobian.shape[-2] > jacobian.shape[-1]:
        raise ValueError(f"jacobian must have shape (..., m, n) with m <= n, got {jacobian.shape}")
    lead = jacobian.shape[:-2]
    flat = np.ascontiguousarray(jacobian.reshape((-1,) + jacobian.shape[-2:]))
    least, largest = np.empty(flat.shape[0]), np.empty(flat.shape[0])
    six_by_seven = flat.shape[1:] == (6, 7)
    (gram_kernels.gram_extreme_eigenvalues_6x7 if six_by_seven else gram_kernels.gram_extreme_eigenvalues)(
        flat, least, largest
    )
    sigma_max, sigma_min = np.sqrt(np.maximum(largest, 0.0)), np.sqrt(np.maximum(least, 0.0))
    ill = least < largest / GRAM_CONDITION_LIMIT**2
    if np.any(ill):
        sigma = np.linalg.svd(flat[ill], compute_uv=False)
        sigma_max[ill], sigma_min[ill] = sigma[:, 0], sigma[:, -1]
    with np.errstate(divide="ignore"):
        out: FloatArray = (sigma_max / sigma_min).reshape(lead)
    return out


def manipulability(jacobian: FloatArray) -> FloatArray:
    """``√det(J Jᵀ)``, computed as ``Π σ_i``, shape ``(...)``."""
    return conditioning(jacobian).manipulability


def scale_linear_rows(jacobian: FloatArray, length_m: float) -> FloatArray:
    """``[J_v / L; J_ω]``: a 6-row ``[linear; angular]`` Jacobian made dimensionless."""
    jacobian = np.asarray(jacobian, dtype=float)
    if jacobian.shape[-2:-1] != (6,):
        raise ValueError(f"a [linear; angular] Jacobian has 6 rows, got shape {jacobian.shape}")
    if not length_m > 0.0:
        raise ValueError(f"the characteristic length must be positive, got {length_m} m")
    scale = np.array([1.0 / length_m] * 3 + [1.0] * 3)
    out: FloatArray = jacobian * scale[:, None]
    return out


def scaled_condition_number(jacobian: FloatArray, length_m: float) -> FloatArray:
    """Condition number of ``[J_v / L; J_ω]`` for a characteristic length ``length_m`` (m).

    Independent of the unit of length; pass the arm's :func:`natural_length`.
    """
    return condition_number(scale_linear_rows(jacobian, length_m))


def natural_length(jacobians: FloatArray, bounds_m: tuple[float, float] = (0.01, 10.0)) -> float:
    """The length L (m) maximising the mean inverse scaled condition number over ``jacobians``.

    ``jacobians[..., 6, n]`` is a sample of the arm's TCP Jacobians (e.g. at seeded
    uniform configurations within the joint limits); L is searched within
    ``bounds_m`` to about 1e-6 m.
    """
    jacobians = np.asarray(jacobians, dtype=float)
    jacobians = jacobians.reshape((-1,) + jacobians.shape[-2:])

    def negative_mean_inverse(length_m: float) -> float:
        return -float(np.mean(1.0 / scaled_condition_number(jacobians, length_m)))

    result = minimize_scalar(negative_mean_inverse, bounds=bounds_m, method="bounded", options={"xatol": 1e-6})
    return float(result.x)
