"""The synthetic planner problem is built as its array formulation builds it, bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.bench.dp import _JOINT_RANGE_RAD, _JOINTS, _POSES_PER_CHUNK, synthetic_problem
from pipeline.bench.synthetic_angles import SyntheticAngles


def array_problem(poses: int, rotations: int, parameters: int, branches: int, seed: int) -> tuple[np.ndarray, ...]:
    """Values, valid states and joint angles ``(P, A, B, K, n)`` of the former, array-by-array construction."""
    rng = np.random.default_rng(seed)
    beta = -math.pi + 2.0 * math.pi * np.arange(parameters) / parameters
    rotation = np.radians(5.0) * (np.arange(rotations) - (rotations - 1) / 2.0)
    shape = (poses, rotations, parameters, branches)
    offset = rng.uniform(-1.5, 1.5, (branches, _JOINTS))
    amplitude = rng.uniform(0.05, 1.2, (branches, _JOINTS))
    amplitude[:, 3] *= 0.05
    phase = rng.uniform(-math.pi, math.pi, (branches, _JOINTS))
    drift = rng.uniform(-0.01, 0.01, _JOINTS)
    coupling = rng.uniform(-0.2, 0.2, _JOINTS)
    coupling[6] = 1.0
    value_phase = rng.uniform(-math.pi, math.pi, branches)
    angle = beta[:, None, None] + phase
    sine, cosine = np.sin(angle), np.cos(angle)
    q = np.empty((*shape, _JOINTS))
    values, valid = np.empty(shape), np.empty(shape, dtype=bool)
    b, a = beta[None, None, :, None], rotation[None, :, None, None]
    for start in range(0, poses, _POSES_PER_CHUNK):
        stop = min(poses, start + _POSES_PER_CHUNK)
        turn = drift * np.arange(start, stop, dtype=float)[:, None, None, None, None]
        tool = coupling * rotation[None, :, None, None, None]
        block = np.empty(np.broadcast_shapes(turn.shape, sine.shape, tool.shape))
        np.multiply(sine, np.cos(turn), out=block)
        block += cosine * np.sin(turn)
        block *= amplitude
        block += offset
        block += tool
        q[start:stop] = block
        p = np.arange(start, stop, dtype=float)[:, None, None, None]
        smooth = 2.0 + 0.8 * np.sin(b + value_phase + 0.002 * p) + 0.3 * np.cos(2.0 * b - value_phase + 0.5 * a)
        values[start:stop] = smooth + 0.05 * rng.standard_normal(smooth.shape)
        inside = (np.abs(block) <= _JOINT_RANGE_RAD).all(axis=-1)
        valid[start:stop] = inside & (rng.random(inside.shape) > 0.02)
    return values, valid, q


@pytest.mark.parametrize("sizes", [(37, 1, 360, 8), (18, 3, 36, 8), (5, 2, 24, 4), (1, 1, 12, 8)])
def test_the_problem_equals_the_array_construction_bit_for_bit(sizes: tuple[int, int, int, int]) -> None:
    problem = synthetic_problem(*sizes, seed=5)
    values, valid, q = array_problem(*sizes, seed=5)
    assert problem.values.tobytes() == values.tobytes()
    assert problem.valid.tobytes() == valid.tobytes()
    assert 0 < valid.sum() < valid.size
    angles = problem.q
    assert isinstance(angles, SyntheticAngles)
    assert angles.block(0, sizes[0]).tobytes() == q.tobytes()
    assert angles.block(3, 11).tobytes() == q[3:11].tobytes()
    assert angles.rotation_block(2, 9, sizes[1] - 1).tobytes() == q[2:9, -1:].tobytes()
    rng = np.random.default_rng(6)
    states = [rng.integers(0, size, 50) for size in sizes]
    assert angles.states(*states).tobytes() == q[tuple(states)].tobytes()
    inside = angles.block_inside(0, sizes[0], _JOINT_RANGE_RAD)
    assert inside.tobytes() == (np.abs(q) <= _JOINT_RANGE_RAD).all(axis=-1).tobytes()
