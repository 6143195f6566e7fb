"""The planner's benchmarks in their quick form: their answer is the reference planner's,
their figures are consistent and their ``plan bench --json`` entry is well formed."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from pipeline.bench import registry
from pipeline.bench.dp import synthetic_problem
from pipeline.planning.edgewise import solve_edgewise

# The quick sizes (P, A, B, K) and joint-step limits (rad) of pipeline.bench.dp.
QUICK = {"dp_1d": ((300, 1, 360, 8), 0.1, 30), "dp_2d": ((4, 12, 72, 8), 0.2, 3)}
FIGURES = (
    "per_second",
    "baseline_per_second",
    "ratio",
    "peak_mib",
    "seconds",
    "cpu_seconds",
    "bottleneck_seconds",
    "tie_break_seconds",
    "baseline_seconds_extrapolated",
    "build_seconds",
    "input_mib",
    "angles_mib_not_stored",
    "seconds_with_build",
    "edge_checked_fraction",
    "at_least_seconds",
    "at_least_cpu_seconds",
)


@pytest.mark.parametrize("name", ["dp_1d", "dp_2d"])
def test_quick_benchmark_agrees_with_its_baseline(name: str) -> None:
    result = registry()[name](True)
    entry = result.as_json()
    json.dumps(entry, allow_nan=False)  # strict JSON
    assert set(entry) == {"unit", "description", "baseline_poses", "worst_value", "agree", "at_least_agree", *FIGURES}
    assert entry["unit"] == "poses" and isinstance(entry["description"], str)
    assert all(isinstance(entry[key], float) and math.isfinite(entry[key]) for key in FIGURES)
    assert entry["agree"] is True
    assert entry["at_least_agree"] is True
    sizes, joint_step, baseline_poses = QUICK[name]
    assert entry["baseline_poses"] == baseline_poses
    assert entry["ratio"] == pytest.approx(entry["per_second"] / entry["baseline_per_second"], rel=1e-12)
    assert entry["per_second"] * entry["seconds"] == pytest.approx(sizes[0], rel=1e-9)
    assert 0.0 < entry["edge_checked_fraction"] < 1.0  # the joint-step limit binds in part
    # The reported worst value against the reference planner on the same seeded problem:
    # equal on the whole of the small one, bounded by the baseline's slice on the long one.
    problem = synthetic_problem(*sizes, seed=5, max_joint_step_rad=joint_step)
    if sizes[0] <= 4:
        assert entry["worst_value"] == solve_edgewise(problem).worst_value
    else:
        head = solve_edgewise(problem.head(baseline_poses))
        assert head.feasible
        assert (
            entry["worst_value"] <= head.worst_value if problem.maximise else entry["worst_value"] >= head.worst_value
        )


def test_synthetic_problem_is_seeded() -> None:
    first = synthetic_problem(3, 2, 36, 2, seed=1)
    second = synthetic_problem(3, 2, 36, 2, seed=1)
    assert np.array_equal(np.asarray(first.q), np.asarray(second.q)) and (first.valid == second.valid).all()
    assert 0.5 < first.valid.mean() < 1.0
    assert not np.array_equal(np.asarray(synthetic_problem(3, 2, 36, 2, seed=2).q), np.asarray(first.q))
