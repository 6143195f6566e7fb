"""Refusing plans whose joint motion between poses collides, by forbidding a state and planning again.

A plan is a sequence of states; the controller moves between consecutive ones by joint
interpolation (:mod:`pipeline.collision.motion`, checked every ≤ 1° of joint motion).
The path planner limits the joint step between states but does not see the cell along
the motion, so :func:`refuse_colliding_motions` checks the realised plan afterwards.
For the first motion that comes closer than ``limits.min_clearance_m`` it forbids the
grid state of the plan at the end of that motion nearer its worst point (the start
state when the worst check lies in the first half of the motion, else the end state),
and plans again — at most :data:`MAX_REPLANS` times. Forbidding a state rather than the
one edge keeps the path planner unchanged; it is stricter (the state may have had a
collision-free motion to another neighbour), and it terminates, for every round removes
a state. When the budget is spent, or no plan is left, the result says so and
:func:`raise_if_motion_blocked` explains it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

from pipeline.collision.motion import MotionCheck, MotionStep, check_motion
from pipeline.exceptions import InfeasiblePlanError
from pipeline.planning import GridPlan, PathProblem
from pipeline.sampling.realise import Realised
from pipeline.tasks.task import Task

MAX_REPLANS = 8


@dataclass(frozen=True)
class RefusedMotion:
    """A colliding motion of a plan that was refused, and the grid state ``(pose, a, b, k)`` forbidden for it."""

    step: MotionStep
    forbidden: tuple[int, int, int, int]


@dataclass(frozen=True)
class MotionOutcome:
    """The motion check of the final plan (``None`` without a cell or plan) and the motions refused before it."""

    check: MotionCheck | None
    refused: tuple[RefusedMotion, ...]

    @property
    def blocked(self) -> bool:
        """The final plan still has a colliding motion (the re-planning budget was spent)."""
        return self.check is not None and bool(self.check.colliding)


Replan = Callable[[PathProblem], tuple[GridPlan, Realised | None]]


def refuse_colliding_motions(
    task: Task, problem: PathProblem, plan: GridPlan, realised: Realised | None, replan: Replan
) -> tuple[PathProblem, GridPlan, Realised | None, MotionOutcome]:
    """Plan again while the realised plan's motions collide; ``replan(problem)`` plans a restricted problem.

    Returns the (possibly restricted) problem, the final plan and its realisation, and the outcome.
    """
    refused: list[RefusedMotion] = []
    check = check_motion(task, realised.q) if realised is not None else None
    while check is not None and check.colliding and len(refused) < MAX_REPLANS:
        step = check.colliding[0]
        pose = step.start + (1 if step.at >= 0.5 else 0)
        a, b, k = (int(v) for v in plan.path[pose])
        valid = problem.valid.copy()
        valid[pose, a, b, k] = False
        problem = dataclasses.replace(problem, valid=valid)
        refused.append(RefusedMotion(step, (pose, a, b, k)))
        plan, realised = replan(problem)
        check = check_motion(task, realised.q) if realised is not None and plan.feasible else None
    return problem, plan, realised, MotionOutcome(check, tuple(refused))


def raise_if_motion_blocked(task: Task, plan: GridPlan, outcome: MotionOutcome | None) -> None:
    """Raise :class:`InfeasiblePlanError` when refusing colliding motions left no plan, or one that still collides."""
    if outcome is None or not outcome.refused:
        return
    if plan.feasible and not outcome.blocked:
        return
    step = outcome.check.colliding[0] if outcome.blocked and outcome.check is not None else outcome.refused[-1].step
    names = task.poses[step.start].name, task.poses[step.start + 1].name
    where = "inside" if step.clearance_m < 0 else "apart"
    why = (
        f"{len(outcome.refused)} re-plans, each forbidding a state at a colliding motion, found none without"
        if outcome.blocked
        else f"after forbidding {len(outcome.refused)} state(s) at colliding motions no plan is left"
    )
    raise InfeasiblePlanError(
        f"{names[1]}: the joint motion from {names[0]} comes {step.pair} {abs(step.clearance_m) * 1000:.1f} mm "
        f"{where}, below the clearance limit of {(task.limits.min_clearance_m or 0.0) * 1000:.1f} mm; {why}",
        pose_index=step.start + 1,
        limit="min_clearance_m",
    )
