"""The tasks of the end-to-end benchmarks: the fine holes grid and the long contact raster."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pipeline.bench.path_tasks import KINDS, path_task
from pipeline.bench.runs import fine_holes_task, long_contact_task
from pipeline.sampling.reach import Annulus, wrist_distances
from pipeline.sampling.sampler import grid_rotations
from pipeline.tasks.task import load_task


def test_the_fine_holes_task_samples_1_degree_by_5_degrees(tmp_path: Path) -> None:
    task = load_task(fine_holes_task(tmp_path, quick=False))
    assert len(task.poses) == 13
    assert task.redundancy.parameter_values().size == 360
    np.testing.assert_allclose(np.degrees(grid_rotations(task)), np.arange(-180, 180, 5.0), atol=1e-9)


def test_the_long_contact_task_is_10000_poses_1_mm_apart(tmp_path: Path) -> None:
    task = load_task(long_contact_task(tmp_path, quick=False))
    positions = np.array([pose.position_m for pose in task.poses])
    assert positions.shape == (10_000, 3)
    np.testing.assert_allclose(np.linalg.norm(np.diff(positions, axis=0), axis=1), 0.001, rtol=1e-6)
    assert task.redundancy.parameterisation.value == "e1"
    assert task.redundancy.step_rad == pytest.approx(math.radians(2.0))


@pytest.mark.parametrize("kind", sorted(KINDS))
@pytest.mark.parametrize("poses", [1, 2, 399, 400, 401, 1000])
def test_a_raster_has_exactly_the_poses_asked_for_at_its_spacing(tmp_path: Path, kind: str, poses: int) -> None:
    task = load_task(path_task(tmp_path, kind, poses))
    positions = np.array([pose.position_m for pose in task.poses])
    assert len(task.poses) == poses
    assert len({pose.name for pose in task.poses}) == poses
    if poses > 1:
        steps = np.linalg.norm(np.diff(positions, axis=0), axis=1)
        spacing = KINDS[kind].spacing_m
        # arcs: the step grows with the radius, by 1 mm per pass of 400 poses (1.24 mm on the 25th)
        upper = spacing * (1 + 0.01 * (poses // 400 + 1)) if kind == "arc" else spacing * (1 + 1e-6)
        assert np.all(steps >= spacing * (1 - 1e-5)) and np.all(steps <= upper)
    # Every pose inside the wrist annulus at some tool rotation (a raster beyond reach would stop the run).
    ring = Annulus.of(task.robot)  # type: ignore[arg-type]
    for pose in task.poses:
        distances = wrist_distances(task, pose, grid_rotations(task))
        assert np.any((distances >= ring.inner_m) & (distances <= ring.outer_m)), pose.name
