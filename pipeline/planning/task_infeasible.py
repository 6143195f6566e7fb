"""Infeasibility explained in the task's own terms: pose names, task-file lines, constraints.

:mod:`pipeline.planning.infeasible` explains a blocked path problem with array
indices. Here the first blocked pose is named as the task file names it (its name and
the file's line), and when the pose has no state left, the filter that removed its
last states is found by applying the task's filters one at a time in the planner's
order: reachability within the joint limits, gravity alone, ``lambda_sat_min``,
``condition_number_max``, ``stiffness_min_n_per_m``, ``min_clearance_m``. For a task
constraint the message gives the best value the pose reaches on the grid (over the
states the earlier filters left) against the constraint, and the relaxation that would
admit it, as the transition messages give theirs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.exceptions import InfeasiblePlanError
from pipeline.planning.infeasible import Infeasibility, Limit
from pipeline.planning.task_plan import PlannedTask
from pipeline.sampling.grid import SampledGrid
from pipeline.tasks.task import Task


def pose_label(task: Task, index: int) -> str:
    """``pose 'hole-03' (tasks/holes.yaml:57)``: the pose's name and where the task file defines it."""
    pose = task.poses[index]
    where = f"{task.source}:{pose.line}" if pose.line is not None else task.source
    return f"pose {pose.name!r} ({where})"


@dataclass(frozen=True)
class _Filter:
    """A task constraint on the states: its key, its bound, the index and whether larger is better."""

    key: str
    bound: float
    values: np.ndarray  # (A, B, K) of the pose
    larger_is_better: bool
    unit: str

    def keep(self) -> np.ndarray:
        with np.errstate(invalid="ignore"):
            if self.larger_is_better:
                return np.asarray(self.values >= self.bound)
            return np.asarray(self.values <= self.bound)

    def best(self, among: np.ndarray) -> float:
        finite = among & ~np.isnan(self.values)
        if not finite.any():
            return float("nan")
        picked = self.values[finite]
        return float(picked.max() if self.larger_is_better else picked.min())


def _filters(task: Task, grid: SampledGrid, p: int) -> list[_Filter]:
    objective, limits = task.objective, task.limits
    found = []
    if objective.lambda_sat_min is not None:
        found.append(_Filter("lambda_sat_min", objective.lambda_sat_min, grid.lambda_sat[p], True, ""))
    if objective.condition_number_max is not None:
        found.append(
            _Filter("condition_number_max", objective.condition_number_max, grid.condition_number[p], False, "")
        )
    if objective.stiffness_min_n_per_m is not None:
        found.append(
            _Filter("stiffness_min_n_per_m", objective.stiffness_min_n_per_m, grid.stiffness_n_per_m[p], True, " N/m")
        )
    clearance = getattr(grid, "clearance_m", None)
    min_clearance = getattr(limits, "min_clearance_m", None)
    if min_clearance is not None and clearance is not None:
        found.append(_Filter("min_clearance_m", min_clearance, clearance[p], True, " m"))
    return found


def _no_state_reason(task: Task, grid: SampledGrid, p: int) -> str:
    """Which filter removes the last states of pose ``p``, with its best value and relaxation."""
    states = grid.valid[p]
    if not states.any():
        return (
            "no configuration reaches it within the joint limits on the sampled grid "
            "(move the pose closer to the robot, or sample the redundancy finer)"
        )
    left = states & ~grid.gravity_infeasible[p]
    if not left.any():
        return "gravity alone (arm, tool and its mass) drives a joint past its torque limit in every configuration"
    for constraint in _filters(task, grid, p):
        kept = left & constraint.keep()
        if not kept.any():
            best = constraint.best(left)
            relation = "below" if constraint.larger_is_better else "above"
            return (
                f"the constraint {constraint.key} = {constraint.bound:.4g}{constraint.unit} removes its last "
                f"{int(left.sum())} states: the best the pose reaches on the grid is {best:.4g}{constraint.unit}, "
                f"{relation} the bound; relax to {constraint.key} {constraint.bound:.4g} → {best:.4g} to admit it"
            )
        left = kept
    return "its index is not finite in any remaining state (a singular configuration)"


def describe(task: Task, grid: SampledGrid, explanation: Infeasibility) -> str:
    """The explanation of an infeasible plan of ``task`` for people, naming poses and constraints."""
    p = explanation.pose_index
    if not explanation.transition:
        if explanation.limit is Limit.MODE:
            return (
                f"{pose_label(task, p)} has no valid state that the planning mode ({task.mode.value}) allows; "
                "smallest single relaxation: plan in the varying mode"
            )
        return f"{pose_label(task, p)} has no valid state: {_no_state_reason(task, grid, p)}"
    return explanation.transition_message(lambda index: pose_label(task, index))


def raise_if_infeasible(planned: PlannedTask) -> None:
    """Raise :class:`InfeasiblePlanError` (exit code 3) with :func:`describe`'s message when
    the plan is infeasible."""
    explanation = planned.plan.explanation
    if explanation is None:
        return
    raise InfeasiblePlanError(
        describe(planned.task, planned.grid, explanation),
        pose_index=explanation.pose_index,
        limit=explanation.limit.value,
    )
