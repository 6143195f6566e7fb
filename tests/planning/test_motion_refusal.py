"""A plan whose joint motion between poses collides is refused: a state is forbidden and the task planned again."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.collision.cell import cell_model
from pipeline.exceptions import InfeasiblePlanError
from pipeline.planning import motion_refusal
from pipeline.planning.task_plan import PlannedTask, plan_task, raise_if_collision_blocked
from pipeline.tasks.task import Task, parse_task

from ..tasks.task_texts import TWO_POSES

TASK = TWO_POSES + "environment:\n  - {name: ball, sphere: {radius_m: 0.03}, position_m: [BALL]}\n"


def _ball_in_the_elbow_motion() -> tuple[Task, PlannedTask]:
    """The task with a ball where the elbow passes halfway through the motion of the plan made without it."""
    probe = parse_task(TASK.replace("BALL", "5, 5, 5"), "t.yaml")
    free = plan_task(probe, refine=False)
    assert free.realised is not None and free.motion is not None and not free.motion.refused
    model = cell_model(probe)
    assert model is not None
    q = free.realised.q
    a, b = model.batch.segments(((q[0] + q[1]) / 2)[None])
    elbow = model.batch.bodies.names.index("link_4")
    ball = (a[0, elbow] + b[0, elbow]) / 2
    return parse_task(TASK.replace("BALL", ", ".join(f"{v:.6f}" for v in ball)), "t.yaml"), free


def test_a_colliding_motion_is_refused_and_planned_around() -> None:
    task, free = _ball_in_the_elbow_motion()
    model = cell_model(task)
    assert model is not None and free.realised is not None
    # The plan made without the ball: both states clear of it, the motion between them through it.
    ends = model.exact.clearance(free.realised.q)[0]
    assert (ends > 0).all()
    planned = plan_task(task, refine=False)
    outcome = planned.motion
    assert outcome is not None and outcome.refused, "the first plan's motion collided and was refused"
    assert outcome.refused[0].step.clearance_m < 0 and "ball" in outcome.refused[0].step.pair
    assert planned.plan.feasible and planned.realised is not None and not outcome.blocked
    assert outcome.check is not None and min(s.clearance_m for s in outcome.check.steps) >= 0
    for refused in outcome.refused:
        assert not planned.problem.valid[refused.forbidden]
    assert not np.allclose(planned.realised.q, free.realised.q)
    raise_if_collision_blocked(planned)  # a collision-free plan is not an error


def test_a_motion_still_colliding_when_the_budget_is_spent_is_infeasible(monkeypatch: pytest.MonkeyPatch) -> None:
    task, _ = _ball_in_the_elbow_motion()
    monkeypatch.setattr(motion_refusal, "MAX_REPLANS", 1)
    planned = plan_task(task, refine=False)
    assert planned.motion is not None and planned.motion.blocked and len(planned.motion.refused) == 1
    with pytest.raises(InfeasiblePlanError, match=r"p2: the joint motion from p1 comes link_\d vs ball .* mm inside"):
        raise_if_collision_blocked(planned)
