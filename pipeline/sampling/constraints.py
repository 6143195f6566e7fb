"""Which grid states a task allows: valid, statically feasible and inside every constraint.

Shared by the sampler (which applies it chunk by chunk, so the grid need not keep the
indices the constraints read) and the planner's off-grid evaluation
(:func:`pipeline.planning.task_plan.state_evaluator`).
"""

from __future__ import annotations

import numpy as np

from pipeline.tasks.task import Task
from pipeline.types import FloatArray


def states_allowed(
    task: Task,
    valid: np.ndarray,
    gravity_infeasible: np.ndarray,
    lambda_sat: FloatArray,
    condition_number: FloatArray,
    stiffness_n_per_m: FloatArray,
    clearance_m: FloatArray | None = None,
) -> np.ndarray:
    """Valid states where gravity alone saturates no joint and every task constraint holds
    (the clearance limit among them, when the task models its cell); arrays of one shape."""
    objective = task.objective
    mask: np.ndarray = valid & ~gravity_infeasible
    with np.errstate(invalid="ignore"):
        if objective.lambda_sat_min is not None:
            mask &= lambda_sat >= objective.lambda_sat_min
        if objective.condition_number_max is not None:
            mask &= condition_number <= objective.condition_number_max
        if objective.stiffness_min_n_per_m is not None:
            mask &= stiffness_n_per_m >= objective.stiffness_min_n_per_m
        if task.limits.min_clearance_m is not None and clearance_m is not None:
            mask &= clearance_m >= task.limits.min_clearance_m
    return mask


def fields_read(task: Task) -> frozenset[str]:
    """The grid fields :func:`states_allowed` reads for ``task`` (the sampler evaluates at least these)."""
    objective, names = task.objective, {"valid", "gravity_infeasible"}
    for limit, name in (
        (objective.lambda_sat_min, "lambda_sat"),
        (objective.condition_number_max, "condition_number"),
        (objective.stiffness_min_n_per_m, "stiffness_n_per_m"),
        (task.limits.min_clearance_m, "clearance_m"),
    ):
        if limit is not None:
            names.add(name)
    return frozenset(names)
