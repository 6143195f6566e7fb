"""The collision model's forward kinematics (configurations last) against the project's chain_frames."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.collision.frames import link_frames, place_points
from pipeline.kinematics.forward import chain_frames
from pipeline.robots import ROBOTS


@pytest.mark.parametrize("robot", ["iiwa14", "iiwa7"])
def test_link_frames_equal_chain_frames(robot: str) -> None:
    arm = ROBOTS[robot]
    q = np.random.default_rng(3).uniform(-1.0, 1.0, (257, 7)) * np.asarray(arm.q_max_rad)
    ref = chain_frames(arm, q)
    frames = link_frames(arm, np.ascontiguousarray(q.T))
    np.testing.assert_allclose(frames.columns[1:].transpose(3, 0, 2, 1), ref.rotations, atol=1e-12)
    np.testing.assert_allclose(frames.origins[1:].transpose(2, 0, 1), ref.positions, atol=1e-12)
    np.testing.assert_allclose(frames.columns[0].transpose(2, 1, 0), np.broadcast_to(np.eye(3), (257, 3, 3)))
    local = np.array([[0.1, -0.2, 0.3], [0.0, 0.0, 0.0], [0.5, 0.0, -0.1]])
    frame = np.array([0, 3, 7])
    world = place_points(frames, frame, local)
    rot = np.concatenate([np.broadcast_to(np.eye(3), (257, 1, 3, 3)), ref.rotations], axis=1)
    pos = np.concatenate([np.zeros((257, 1, 3)), ref.positions], axis=1)
    expected = np.einsum("nmij,mj->nmi", rot[:, frame], local) + pos[:, frame]
    np.testing.assert_allclose(world.transpose(2, 0, 1), expected, atol=1e-12)
