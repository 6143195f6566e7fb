"""Seeded random path problems for the planner's tests."""

from __future__ import annotations

import math

import numpy as np

from pipeline.planning import Mode, PathProblem


def random_problem(
    seed: int,
    *,
    max_poses: int = 4,
    max_rotations: int = 2,
    max_parameters: int = 6,
    max_branches: int = 2,
    joints: int = 3,
) -> PathProblem:
    """A small problem with tied integer values, random validity, breaks and limits."""
    rng = np.random.default_rng(seed)
    shape = (
        int(rng.integers(1, max_poses + 1)),
        int(rng.integers(1, max_rotations + 1)),
        int(rng.integers(1, max_parameters + 1)),
        int(rng.integers(1, max_branches + 1)),
    )
    valid = rng.random(shape) < 0.8
    values = rng.integers(0, 4, size=shape).astype(float)
    values[~valid] = np.nan
    q = rng.uniform(-1.0, 1.0, size=shape + (joints,))
    q[~valid] = rng.choice([np.nan, 0.0, 50.0])  # whatever the caller leaves there
    spacing = 2 * math.pi / shape[2]
    return PathProblem(
        values=values,
        maximise=bool(rng.integers(2)),
        valid=valid,
        q=q,
        parameter_rad=-math.pi + spacing * np.arange(shape[2]),
        tool_rotation_rad=np.linspace(-0.3, 0.2, shape[1]),
        max_parameter_step_rad=float(rng.choice([0.0, spacing, 1.5 * spacing, 2 * spacing, math.inf])),
        max_tool_rotation_step_rad=float(rng.choice([0.0, 0.5, math.inf])),
        max_joint_step_rad=float(rng.choice([0.6, 1.0, 1.4, math.inf])),
        allow_branch_change=bool(rng.integers(2)),
        segment_break=rng.random(shape[0]) < 0.3,
        branch_change_cost_rad=float(rng.choice([0.0, 0.5, math.pi])),
    )


def modes_for(problem: PathProblem, seed: int) -> list[Mode]:
    """Every mode kind, with fixed indices drawn from ``seed``."""
    rng = np.random.default_rng(seed)
    rotations, parameters, _ = problem.state_shape
    b = int(rng.integers(parameters))
    a = int(rng.integers(rotations))
    return [
        Mode.varying(),
        Mode.varying(tool_rotation_index=a),
        Mode.constant(),
        Mode.fixed(b),
        Mode.fixed(b, tool_rotation_index=a),
    ]
