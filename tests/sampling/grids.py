"""Seeded synthetic sampled grids (random index values, validity and clearance) for adapter tests."""

from __future__ import annotations

import math

import numpy as np

from pipeline.sampling.grid import SampledGrid


def random_grid(seed: int, shape: tuple[int, int, int, int] = (3, 2, 4, 2)) -> SampledGrid:
    """A grid of ``shape`` (P, A, B, K): λ_sat in [0, 3) with some +inf (unbounded) and NaN, about
    80 % valid states, 10 % gravity-infeasible ones, tool rotations -0.4 and 0.1 rad (A = 2)."""
    rng = np.random.default_rng(seed)
    lam = rng.uniform(0.0, 3.0, shape)
    lam[rng.random(shape) < 0.1] = np.inf  # unbounded: the wrench loads no joint
    lam[rng.random(shape) < 0.05] = np.nan
    return SampledGrid(
        parameter_rad=-math.pi + 2 * math.pi * np.arange(shape[2]) / shape[2],
        tool_rotation_rad=np.linspace(-0.4, 0.1, shape[1]),
        q=rng.uniform(-1.0, 1.0, (*shape, 7)),
        valid=rng.random(shape) < 0.8,
        reachable=np.ones(shape[:3], dtype=bool),
        singular=np.zeros(shape, dtype=bool),
        lambda_sat=lam,
        saturating_joint=np.zeros(shape, dtype=np.int64),
        gravity_infeasible=rng.random(shape) < 0.1,
        stiffness_n_per_m=rng.uniform(1e3, 1e5, shape),
        condition_number=rng.uniform(1.0, 50.0, shape),
        deflection_m=rng.uniform(0.0, 1e-3, shape),
        clearance_m=rng.uniform(-0.01, 0.1, shape),
    )
