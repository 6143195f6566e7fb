"""The E1 sampling benchmark: its task and a quick run."""

from __future__ import annotations

import numpy as np

from pipeline.bench import registry
from pipeline.bench.sampling import _contact_line


def test_the_contact_line_has_1000_poses_0_2_mm_apart() -> None:
    task = _contact_line(1000)
    positions = np.array([pose.position_m for pose in task.poses])
    assert positions.shape == (1000, 3)
    np.testing.assert_allclose(np.linalg.norm(np.diff(positions, axis=0), axis=1), 0.0002, rtol=1e-6)  # m
    assert task.redundancy.parameterisation.value == "e1"


def test_the_quick_e1_sampling_benchmark_reports_its_baseline() -> None:
    result = registry()["sampling_e1"](True)
    assert result.extra["grid_shape"] == [20, 1, 180, 8]
    assert result.per_second > 0 and result.baseline_per_second > 0
    assert 0 < result.extra["valid_fraction"] < 1
