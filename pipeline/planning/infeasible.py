"""Why a path problem has no solution: the first blocked pose and the limit to relax.

The planner's forward pass stops at the first pose ``p`` none of whose states can be
reached. Either the pose has no valid state (reachability, joint limits or a task
constraint: :attr:`Limit.VALIDITY`; or only the mode excludes them: :attr:`Limit.MODE`),
or no allowed transition leads from the states reachable at ``p − 1`` to a valid
state at ``p``. For the latter, each limit is relaxed alone, the others kept, and the
smallest value that restores at least one such transition is reported — a local
answer: a relaxed problem may still block at a later pose.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from enum import Enum
from typing import Literal

import numpy as np

from pipeline.exceptions import InfeasiblePlanError
from pipeline.planning.edgewise import least_joint_step
from pipeline.planning.modes import Mode, Rule, transition_rule
from pipeline.planning.problem import PathProblem
from pipeline.planning.steps import best_predecessor
from pipeline.planning.transitions import classify
from pipeline.planning.window_edges import WindowEdges
from pipeline.types import BoolArray


class Limit(str, Enum):
    """What blocks a path."""

    VALIDITY = "validity"  # no valid state at the pose
    PARAMETER_STEP = "parameter_step"
    TOOL_ROTATION_STEP = "tool_rotation_step"
    JOINT_STEP = "joint_step"
    BRANCH_CHANGE = "branch_change"
    MODE = "mode"  # the constant or fixed mode (held parameter, branch or tool rotation)
    SEVERAL = "several"  # no single limit's relaxation restores a transition


_NUMERIC = (Limit.JOINT_STEP, Limit.PARAMETER_STEP, Limit.TOOL_ROTATION_STEP)


@dataclass(frozen=True)
class Relaxation:
    """A limit and the smallest value of it that restores a transition.

    Step limits are in rad. For :attr:`Limit.BRANCH_CHANGE` and :attr:`Limit.MODE`,
    ``current`` is 0 and ``required`` 1: allowing branch changes, or planning in the
    varying mode, suffices.
    """

    limit: Limit
    current: float
    required: float

    def describe(self) -> str:
        """E.g. ``joint_step 10.00° → 12.34°``."""
        if self.limit in _NUMERIC:
            return f"{self.limit.value} {math.degrees(self.current):.4g}° → {math.degrees(self.required):.4g}°"
        if self.limit is Limit.BRANCH_CHANGE:
            return "allow branch changes"
        return "plan in the varying mode"


def _numbered(index: int) -> str:
    return f"pose {index}"


@dataclass(frozen=True)
class Infeasibility:
    """The first blocked pose (0-based) and what blocks it.

    ``transition`` is True when the transition into ``pose_index`` is blocked (the pose
    has valid states); ``reachable_states`` counts the states reachable at the pose
    before. ``relaxations`` lists every limit whose relaxation alone suffices, the
    primary ``limit`` first.
    """

    pose_index: int
    transition: bool
    limit: Limit
    relaxations: tuple[Relaxation, ...]
    reachable_states: int

    def describe(self) -> str:
        """A one-paragraph message for people."""
        if not self.transition:
            if self.limit is Limit.VALIDITY:
                return (
                    f"pose {self.pose_index} has no valid state (unreachable, outside the joint "
                    "limits or failing the task's constraints)"
                )
            return f"pose {self.pose_index} has no valid state that the planning mode allows"
        return self.transition_message(_numbered)

    def transition_message(self, pose: Callable[[int], str]) -> str:
        """The blocked transition into :attr:`pose_index` and its smallest single relaxations,
        each pose named by ``pose(index)``."""
        text = (
            f"no allowed transition into {pose(self.pose_index)} from the {self.reachable_states} "
            f"states reachable at {pose(self.pose_index - 1)}; blocked by {self.limit.value}"
        )
        if self.relaxations:
            text += "; smallest single relaxations: " + ", ".join(r.describe() for r in self.relaxations)
        return text

    def as_error(self) -> InfeasiblePlanError:
        """The project's exception for this cause (exit code 3)."""
        return InfeasiblePlanError(self.describe(), pose_index=self.pose_index, limit=self.limit.value)


def explain(
    problem: PathProblem,
    mode: Mode,
    valid: BoolArray,
    base_valid: BoolArray,
    pose: int,
    reachable: BoolArray | None,
) -> Infeasibility:
    """Explain why no state of ``pose`` can be reached.

    ``valid`` (P, A, B, K) are the states the plan may use (mode applied), ``base_valid``
    the same without the mode; ``reachable`` (A, B, K) the states reachable at
    ``pose − 1`` (``None`` for pose 0).
    """
    if reachable is None or not valid[pose].any():
        limit = Limit.MODE if base_valid[pose].any() else Limit.VALIDITY
        relaxations = (Relaxation(Limit.MODE, 0.0, 1.0),) if limit is Limit.MODE else ()
        return Infeasibility(pose, False, limit, relaxations, 0)
    rule = transition_rule(problem, mode, pose)
    found: list[Relaxation] = []
    if rule.checks_joints:
        needed = least_joint_step(problem, pose, rule, reachable, valid[pose])
        if math.isfinite(needed):
            found.append(Relaxation(Limit.JOINT_STEP, rule.joint_limit_rad, needed))
    rotations, parameters, _ = problem.state_shape
    if not problem.segment_break[pose]:
        if not mode.holds_parameter:
            radius = _least_radius(problem, pose, rule, reachable, valid[pose], "parameter_radius", parameters // 2)
            if radius is not None:
                found.append(
                    Relaxation(
                        Limit.PARAMETER_STEP, problem.max_parameter_step_rad, radius * problem.parameter_spacing_rad
                    )
                )
        radius = _least_radius(problem, pose, rule, reachable, valid[pose], "tool_radius", rotations - 1)
        if radius is not None:
            found.append(
                Relaxation(
                    Limit.TOOL_ROTATION_STEP,
                    problem.max_tool_rotation_step_rad,
                    radius * problem.tool_rotation_spacing_rad,
                )
            )
        may_change_branch = not mode.holds_parameter and not rule.branch_any
        if may_change_branch and _continues(problem, pose, replace(rule, branch_any=True), reachable, valid[pose]):
            found.append(Relaxation(Limit.BRANCH_CHANGE, 0.0, 1.0))
    if mode.holds_parameter:
        free = transition_rule(problem, Mode.varying(), pose)
        if _continues(problem, pose, free, reachable, base_valid[pose]):
            found.append(Relaxation(Limit.MODE, 0.0, 1.0))
    ordered = tuple(sorted(found, key=_severity))
    limit = ordered[0].limit if ordered else Limit.SEVERAL
    return Infeasibility(pose, True, limit, ordered, int(reachable.sum()))


def _severity(relaxation: Relaxation) -> tuple[int, float]:
    """Order relaxations: numeric limits by relative increase, then branch, then mode."""
    if relaxation.limit in _NUMERIC:
        ratio = relaxation.required / relaxation.current if relaxation.current > 0 else math.inf
        return 0, ratio
    return (1, 0.0) if relaxation.limit is Limit.BRANCH_CHANGE else (2, 0.0)


def _continues(problem: PathProblem, pose: int, rule: Rule, reachable: BoolArray, target: BoolArray) -> bool:
    """True when ``rule`` allows some transition from ``reachable`` into ``target``."""
    edges = WindowEdges(problem, rule)
    layer = classify(problem, pose, np.stack([reachable, target]), rule, edges)[0]
    previous = np.append(np.where(reachable, 0.0, -np.inf).reshape(-1), -np.inf)  # with the sentinel
    best = best_predecessor(previous, rule, layer, edges)
    return bool(np.any((best > -np.inf) & target))


def _least_radius(
    problem: PathProblem,
    pose: int,
    rule: Rule,
    reachable: BoolArray,
    target: BoolArray,
    field: Literal["parameter_radius", "tool_radius"],
    largest: int,
) -> int | None:
    """Smallest window radius above the rule's that restores a transition (bisection)."""

    def widened(radius: int) -> Rule:
        if field == "parameter_radius":
            return replace(rule, parameter_radius=radius)
        return replace(rule, tool_radius=radius)

    low = rule.parameter_radius if field == "parameter_radius" else rule.tool_radius
    if low >= largest or not _continues(problem, pose, widened(largest), reachable, target):
        return None
    high = largest
    while high - low > 1:
        middle = (low + high) // 2
        if _continues(problem, pose, widened(middle), reachable, target):
            high = middle
        else:
            low = middle
    return high
