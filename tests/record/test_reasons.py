"""Baselines that have no value say why, naming the pose."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pipeline.planning.from_task import fixed_parameter_index
from pipeline.planning.task_plan import PlannedTask, plan_task
from pipeline.record.assemble import summary_of, typed_summary
from pipeline.record.reasons import baseline_reason
from pipeline.tasks.task import load_task, parse_task

from ..tasks.task_texts import PRESS_POSES, compact_header

TASKS = Path(__file__).resolve().parents[2] / "tasks"
PRESS = compact_header("press", 10, 20, 30) + "fixed_deg: FIXED\n" + PRESS_POSES


def planned_press(fixed_deg: float) -> PlannedTask:
    return plan_task(parse_task(PRESS.replace("FIXED", str(fixed_deg)), "press.yaml"), refine=False)


def test_a_standard_beta_outside_the_joint_limits_names_the_pose() -> None:
    planned = planned_press(0)
    column = fixed_parameter_index(planned.task, planned.grid)
    assert math.isclose(planned.grid.parameter_rad[column], 0.0, abs_tol=1e-12)
    blocked = [p for p in range(3) if not planned.grid.valid[p, :, column].any()]
    assert blocked, "β = 0 must leave the joint limits somewhere for this test"
    reason = f"β = 0° leaves the joint limits at {planned.task.poses[blocked[0]].name}"
    assert baseline_reason(planned, "standard") == reason
    summary = summary_of(planned)
    assert summary["baselines"]["reasons"] == {"standard": reason}
    assert typed_summary(planned).baselines.reasons == {"standard": reason}
    assert summary["baselines"]["standard"]["worst"] is None or np.isnan(summary["baselines"]["standard"]["worst"])


def test_a_feasible_standard_has_no_reason() -> None:
    planned = planned_press(90)
    assert planned.baselines.standard.feasible
    assert baseline_reason(planned, "standard") is None
    assert summary_of(planned)["baselines"]["reasons"] == {}


@pytest.mark.parametrize("name", ["milling"])
def test_a_blocked_step_names_both_poses(name: str) -> None:
    planned = plan_task(load_task(TASKS / f"{name}.yaml"), refine=False)
    reason = baseline_reason(planned, "standard")
    assert reason is not None
    assert reason.startswith("β = 0° held: no allowed step from pass-")
    why = planned.baselines.standard.explanation
    assert why is not None and why.transition
    poses = planned.task.poses
    assert f"from {poses[why.pose_index - 1].name} to {poses[why.pose_index].name} (" in reason
