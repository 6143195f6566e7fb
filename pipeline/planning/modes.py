"""How the redundancy may vary along the path, and the transition rule this gives each pose.

* ``varying``: every state may change within the problem's limits (the default).
* ``constant``: one parameter value ``b`` and one branch ``k`` for the whole path, the
  tool rotation still varies within its limit. The planner picks the best constant
  value — for a minimised index the min over ``b`` of the max along the path (seed
  002 §IV); constant β or constant E1 depending on which parameter the caller sampled.
* ``fixed``: ``constant`` with ``b`` given (e.g. β = 0, the "standard scenario" of seed
  001 §4); the branch is still the best single one.

Any mode may also hold the tool rotation at one index (``tool_rotation_index``), as
the standard scenario does with rotation 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from pipeline.exceptions import InputError
from pipeline.planning.problem import PathProblem
from pipeline.types import BoolArray


class ModeKind(str, Enum):
    """The three planning modes."""

    VARYING = "varying"
    CONSTANT = "constant"
    FIXED = "fixed"


@dataclass(frozen=True)
class Mode:
    """A planning mode; ``parameter_index`` is given for ``fixed`` only."""

    kind: ModeKind = ModeKind.VARYING
    parameter_index: int | None = None
    tool_rotation_index: int | None = None

    def __post_init__(self) -> None:
        kind = ModeKind(self.kind)
        object.__setattr__(self, "kind", kind)
        if (kind is ModeKind.FIXED) != (self.parameter_index is not None):
            raise InputError("parameter_index is given for the fixed mode and only for it", field="mode")

    @classmethod
    def varying(cls, tool_rotation_index: int | None = None) -> Mode:
        """Redundancy free within the limits."""
        return cls(ModeKind.VARYING, None, tool_rotation_index)

    @classmethod
    def constant(cls, tool_rotation_index: int | None = None) -> Mode:
        """One parameter value and one branch for the whole path, both chosen optimally."""
        return cls(ModeKind.CONSTANT, None, tool_rotation_index)

    @classmethod
    def fixed(cls, parameter_index: int, tool_rotation_index: int | None = None) -> Mode:
        """Parameter held at ``parameter_index``; one branch, chosen optimally."""
        return cls(ModeKind.FIXED, int(parameter_index), tool_rotation_index)

    def includes(self, other: Mode) -> bool:
        """True when every plan under ``other`` is also a plan under this mode (``fixed`` ⊂ ``constant`` ⊂
        ``varying``, a held tool rotation within a free one)."""
        if self.tool_rotation_index is not None and other.tool_rotation_index != self.tool_rotation_index:
            return False
        if self.kind is ModeKind.VARYING:
            return True
        if self.kind is ModeKind.CONSTANT:
            return other.kind is not ModeKind.VARYING
        return other.kind is ModeKind.FIXED and other.parameter_index == self.parameter_index

    @property
    def holds_parameter(self) -> bool:
        """True when ``b`` and ``k`` stay the same along the whole path."""
        return self.kind is not ModeKind.VARYING

    def state_mask(self, problem: PathProblem) -> BoolArray | None:
        """States ``(A, B, K)`` the mode allows at every pose (``None``: all of them)."""
        rotations, parameters, branches = problem.state_shape
        if self.parameter_index is None and self.tool_rotation_index is None:
            return None
        mask = np.ones((rotations, parameters, branches), dtype=bool)
        if self.parameter_index is not None:
            if not 0 <= self.parameter_index < parameters:
                raise InputError(
                    f"parameter_index must lie in [0, {parameters}), got {self.parameter_index}", field="mode"
                )
            mask[:, np.arange(parameters) != self.parameter_index, :] = False
        if self.tool_rotation_index is not None:
            if not 0 <= self.tool_rotation_index < rotations:
                raise InputError(
                    f"tool_rotation_index must lie in [0, {rotations}), got {self.tool_rotation_index}", field="mode"
                )
            mask[np.arange(rotations) != self.tool_rotation_index, :, :] = False
        return mask


@dataclass(frozen=True)
class Rule:
    """Which predecessors a state may have: windows in grid steps, branches, joint step.

    A state ``(a, b, k)`` may follow ``(a', b', k')`` when ``|a − a'| ≤ tool_radius``, the
    periodic distance of ``b`` and ``b'`` is at most ``parameter_radius``, ``k' = k`` unless
    ``branch_any``, and ``max_i |Δq_i| ≤ joint_limit_rad`` (``inf``: not checked).
    """

    tool_radius: int
    parameter_radius: int
    branch_any: bool
    joint_limit_rad: float

    @property
    def checks_joints(self) -> bool:
        """True when the joint-step limit applies."""
        return math.isfinite(self.joint_limit_rad)


def distinct_rules(rules: tuple[Rule, ...]) -> tuple[Rule, ...]:
    """The different rules of ``rules``, in order of first use; a shared object (:func:`transition_rules`
    shares them) is compared once."""
    shared = {id(rule): rule for rule in rules}
    return tuple(dict.fromkeys(shared.values()))


class RuleRuns:
    """The runs of consecutive transitions with the same rule, of ``rules`` (``rules[t]``: into pose ``t + 1``)."""

    def __init__(self, rules: tuple[Rule, ...]) -> None:
        shared = {id(rule): rule for rule in rules}
        number = {rule: n for n, rule in enumerate(dict.fromkeys(shared.values()))}
        of_object = {key: number[rule] for key, rule in shared.items()}  # each shared object hashed once
        codes = np.array([of_object[id(rule)] for rule in rules], dtype=np.int64)
        changes = np.flatnonzero(codes[1:] != codes[:-1]) + 1  # transitions whose rule differs from the one before
        run = np.searchsorted(changes, np.arange(codes.size), side="right")  # the run of each transition
        self._start = np.concatenate([[0], changes])[run]
        self._end = np.append(changes, codes.size)[run]

    def start(self, transition: int) -> int:
        """The first transition of ``transition``'s run."""
        return int(self._start[transition])

    def end(self, transition: int) -> int:
        """The first transition after ``transition``'s run (the number of transitions after the last run)."""
        return int(self._end[transition])


def transition_rules(problem: PathProblem, mode: Mode) -> tuple[Rule, ...]:
    """The rules of every transition, ``[p − 1]`` into pose ``p``: :func:`transition_rule`'s, the two
    kinds (across a segment break or not) built once and shared."""
    kinds = {
        bool(broken): transition_rule(problem, mode, int(np.flatnonzero(problem.segment_break[1:] == broken)[0]) + 1)
        for broken in np.unique(problem.segment_break[1:])
    }
    return tuple(kinds[bool(broken)] for broken in problem.segment_break[1:])


def transition_rule(problem: PathProblem, mode: Mode, pose: int) -> Rule:
    """The rule of the transition into ``pose`` (1 ≤ pose < P) under ``mode``.

    A segment break frees the tool rotation, the joint step and — unless the mode
    holds them — the parameter and the branch.
    """
    rotations, parameters, _ = problem.state_shape
    held = mode.holds_parameter
    if problem.segment_break[pose]:
        return Rule(rotations - 1, 0 if held else parameters // 2, not held, math.inf)
    return Rule(
        problem.tool_rotation_radius,
        0 if held else problem.parameter_radius,
        problem.allow_branch_change and not held,
        problem.max_joint_step_rad,
    )
