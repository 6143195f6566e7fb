"""Synthetic joint angles on demand: every view agrees with the whole array and the formula."""

from __future__ import annotations

import numpy as np

from pipeline.bench.dp import synthetic_problem
from pipeline.bench.synthetic_angles import SyntheticAngles


def test_blocks_states_and_head_agree_with_the_whole_array() -> None:
    problem = synthetic_problem(9, 3, 36, 8, seed=5)
    angles = problem.q
    assert isinstance(angles, SyntheticAngles) and angles.shape == (9, 3, 36, 8, 7)
    whole = np.asarray(angles)
    p, a, b, k = 4, 2, 17, 5
    expected = (
        angles.offset[k]
        + angles.amplitude[k] * np.sin(angles.parameter_rad[b] + angles.phase[k] + angles.drift * p)
        + angles.coupling * angles.tool_rotation_rad[a]
    )
    np.testing.assert_allclose(whole[p, a, b, k], expected, rtol=0, atol=1e-15)  # rad
    np.testing.assert_array_equal(problem.q_block(2, 7), whole[2:7])
    np.testing.assert_array_equal(problem.q_block(2, 7, rotation=1), whole[2:7, 1:2])
    poses, rot, par, br = np.array([0, 8, 3]), np.array([0, 2, 1]), np.array([35, 0, 9]), np.array([7, 0, 4])
    np.testing.assert_array_equal(problem.q_states(poses, rot, par, br), whole[poses, rot, par, br])
    np.testing.assert_array_equal(np.asarray(problem.head(4).q), whole[:4])
    assert angles.nbytes == whole.nbytes
    assert np.abs(whole[problem.valid]).max() <= angles.bound_rad
