"""From a task and its sampled grid to the planner's arrays-only :class:`PathProblem`.

The objective's index becomes the state values; the task's constraints (λ_sat floor,
condition-number ceiling, stiffness floor) and static feasibility (gravity alone must
not saturate a joint) mask states. An unbounded λ_sat (the wrench loads no joint) is
given the finite stand-in :data:`~pipeline.indices.registry.LAMBDA_UNBOUNDED` so the
planner sees finite values; reports show it as unbounded. What each index is (field,
sense, title) is declared in :mod:`pipeline.indices.registry`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.indices.registry import index_spec
from pipeline.planning import Mode, PathProblem
from pipeline.sampling.constraints import states_allowed as states_allowed  # re-exported for the planner
from pipeline.sampling.grid import SampledGrid
from pipeline.tasks.task import ObjectiveKind, PlanMode, Task
from pipeline.types import FloatArray


def index_values(grid: SampledGrid, kind: ObjectiveKind) -> FloatArray:
    """The grid's values of index ``kind`` with an unbounded λ_sat made finite."""
    spec = index_spec(kind)
    values = np.asarray(getattr(grid, spec.field), dtype=float)
    return values if spec.unbounded_at is None else np.where(np.isposinf(values), spec.unbounded_at, values)


@dataclass(frozen=True)
class StandIns:
    """The states where a path problem's values hold an unbounded index's finite stand-in
    (:data:`~pipeline.indices.registry.LAMBDA_UNBOUNDED`) for the grid's ``+inf``.

    ``bits`` packs the grid's ``+inf`` states ``(P, A, B, K)`` one bit per state along the
    branch axis (:func:`numpy.packbits`, axis -1: one byte per (pose, tool rotation,
    parameter) for 8 branches), so the index need not be kept a second time to tell an
    unbounded value from a finite one.
    """

    bits: np.ndarray  # (P, A, B, ceil(K / 8)) uint8
    branches: int
    value: float

    @classmethod
    def of(cls, index: np.ndarray, value: float) -> StandIns:
        """The ``+inf`` states of ``index`` ``(P, A, B, K)``, whose stand-in is ``value``."""
        return cls(np.packbits(np.isposinf(index), axis=-1), int(index.shape[-1]), float(value))

    @property
    def nbytes(self) -> int:
        """Bytes held (one bit per state)."""
        return int(self.bits.nbytes)

    def restore(self, values: FloatArray, poses: slice) -> FloatArray:
        """``values`` — the problem's values at the poses ``poses``, ``(n, A, B, K)`` — with ``+inf``
        wherever the grid had it and the values hold the stand-in (NaN and every other value kept)."""
        unbounded = np.unpackbits(self.bits[poses], axis=-1, count=self.branches).view(bool)
        restored: FloatArray = np.where(unbounded & (values == self.value), np.inf, values)
        return restored


def constraint_mask(task: Task, grid: SampledGrid) -> np.ndarray:
    """States ``(P, A, B, K)`` that are valid, statically feasible and meet every constraint
    (applied by the sampler where it could, else here from the grid's indices)."""
    if grid.allowed is not None:
        return grid.allowed
    clearance = None if grid.clearance_m is None else np.asarray(grid.clearance_m)
    return states_allowed(
        task, grid.valid, np.asarray(grid.gravity_infeasible), np.asarray(grid.lambda_sat),
        np.asarray(grid.condition_number), np.asarray(grid.stiffness_n_per_m), clearance,
    )  # fmt: skip


def build_problem(task: Task, grid: SampledGrid, kind: ObjectiveKind | None = None) -> PathProblem:
    """The path problem of ``task`` on ``grid`` for objective ``kind`` (default the task's)."""
    kind = task.objective.kind if kind is None else kind
    spec = index_spec(kind)
    index = np.asarray(getattr(grid, spec.field), dtype=float)
    allowed = constraint_mask(task, grid)
    valid = allowed & (np.isfinite(index) if spec.unbounded_at is None else ~np.isnan(index) & ~np.isneginf(index))
    if allowed is grid.allowed and np.array_equal(valid, allowed):
        valid = allowed  # the grid's own mask, not a second copy
    values = np.where(valid, index, np.nan)  # = index_values(grid, kind) where valid, without its copy
    if spec.unbounded_at is not None:
        np.copyto(values, spec.unbounded_at, where=np.isposinf(values))
    limits = task.limits
    return PathProblem(
        values=values,
        maximise=index_spec(kind).maximise,
        valid=valid,
        q=grid.q,  # not copied: the planner reads joint angles at valid states only
        parameter_rad=grid.parameter_rad,
        tool_rotation_rad=grid.tool_rotation_rad,
        max_parameter_step_rad=limits.max_parameter_step_rad,
        max_tool_rotation_step_rad=limits.max_tool_rotation_step_rad,
        max_joint_step_rad=limits.max_joint_step_rad,
        allow_branch_change=limits.allow_branch_change,
        segment_break=np.array([pose.segment_break for pose in task.poses], dtype=bool),
    )


def zero_rotation_index(grid: SampledGrid) -> int:
    """The tool-rotation column closest to 0 rad."""
    return int(np.argmin(np.abs(grid.tool_rotation_rad)))


def fixed_parameter_index(task: Task, grid: SampledGrid) -> int:
    """The grid column of the task's fixed β/E1 (the standard scenario), nearest on the circle."""
    gap = np.angle(np.exp(1j * (grid.parameter_rad - task.fixed_value_rad)))
    return int(np.argmin(np.abs(gap)))


def task_mode(task: Task, grid: SampledGrid) -> Mode:
    """The planner mode the task asks for."""
    if task.mode is PlanMode.VARYING:
        return Mode.varying()
    if task.mode is PlanMode.FIXED:
        return Mode.fixed(fixed_parameter_index(task, grid))
    return Mode.constant()
