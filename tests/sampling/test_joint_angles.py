"""Joint angles solved on demand equal the sampled ones bit for bit, and bound every valid state."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from pipeline.sampling import joint_angles
from pipeline.sampling.sampler import evaluate_states, sample_task, task_arrays
from pipeline.tasks.task import load_task

TASKS = Path(__file__).resolve().parents[2] / "tasks"


@pytest.mark.parametrize("kept", [True, False])
@pytest.mark.parametrize("name", ["holes", "contact", "milling"])
def test_recomputed_angles_equal_the_sampled_ones(name: str, kept: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    if not kept:
        monkeypatch.setattr(joint_angles, "KEPT_BYTES", 0)
    task = load_task(TASKS / f"{name}.yaml")
    task = dataclasses.replace(task, poses=task.poses[:4])
    grid = sample_task(task)
    arrays = task_arrays(task)
    poses, rotations, parameters = grid.valid.shape[:3]
    p, a, b = (g.ravel() for g in np.meshgrid(*map(np.arange, (poses, rotations, parameters)), indexing="ij"))
    # One call over all states: a batch shape unlike any the source uses.
    sampled = evaluate_states(task, arrays, p, grid.tool_rotation_rad[a], grid.parameter_rad[b]).q
    sampled = sampled.reshape(grid.valid.shape + (7,))
    assert np.array_equal(np.asarray(grid.q), sampled, equal_nan=True)
    assert np.array_equal(grid.q.block(1, 3), sampled[1:3], equal_nan=True)
    assert np.array_equal(grid.q.rotation_block(2, 4, rotations - 1), sampled[2:4, -1:], equal_nan=True)
    k = np.arange(p.size) % 8
    assert np.array_equal(grid.q.states(p, a, b, k), sampled.reshape(-1, 8, 7)[np.arange(p.size), k], equal_nan=True)
    assert np.abs(sampled[grid.valid]).max() <= grid.q.bound_rad
    assert grid.q.head(2).block(0, 9).shape[0] == 2
    # The angles the sampler kept are the ones solving gives.
    fresh = joint_angles.GridJointAngles(task, arrays, grid.parameter_rad, grid.tool_rotation_rad)
    assert np.array_equal(fresh.block(0, poses), sampled, equal_nan=True)


def test_a_small_grid_solves_each_pose_once(monkeypatch: pytest.MonkeyPatch) -> None:
    task = load_task(TASKS / "holes.yaml")
    task = dataclasses.replace(task, poses=task.poses[:4])
    grid = sample_task(task)
    sampled = grid.q
    monkeypatch.setattr(sampled, "_solve", lambda *_: pytest.fail("the sampler's angles are kept"))
    assert sampled.block(0, 4).shape[0] == 4 and sampled.rotation_block(1, 3, 0).shape[0] == 2
    states = (np.array([3, 0, 3, 1]), np.array([0, 1, 0, 0]), np.array([5, 0, 9, 2]), np.array([0, 7, 3, 1]))
    assert np.array_equal(sampled.states(*states), sampled.block(0, 4)[states], equal_nan=True)
    q = joint_angles.GridJointAngles(task, task_arrays(task), grid.parameter_rad, grid.tool_rotation_rad)
    solved: list[int] = []
    solve = q._solve

    def counting(poses: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        solved.extend(np.unique(poses).tolist())
        return solve(poses, a, b)

    monkeypatch.setattr(q, "_solve", counting)
    first = q.block(0, 2)
    again = np.concatenate([q.block(1, 3), q.block(0, 4)])
    assert sorted(solved) == [0, 1, 2, 3]
    assert np.array_equal(again[:1], first[1:], equal_nan=True)
    q.rotation_block(0, 4, 1)
    assert sorted(solved) == [0, 1, 2, 3]  # read from the kept poses
