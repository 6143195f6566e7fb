"""What a worker sends back for one variant: a compact row, never the sampled grid.

Three scenarios are reported, following seed 001 §IV (Fig. 7):

- **standard**: the pipeline's ``standard`` baseline, the redundancy held at the base
  task's ``fixed_deg`` (β = 0 for ``tasks/holes.yaml``) with the tool rotation at 0,
  so the end-effector orientation is fully constrained (dashed lines of Fig. 7).
- **redundant**: each pose optimised on its own over the whole redundancy grid, the
  planner's per-pose grid best (thick lines of Fig. 7: "the same 2-dimensional
  redundancy space ... for each hole position").
- **plan**: the path ``plan run`` plans in the base task's mode (refined off the grid
  where refinement improved it, evaluated exactly), whose step limits bind
  consecutive poses. It is never worse than the standard scenario (a standard path is
  one of its candidates); the redundant scenario bounds it on the grid, and
  refinement off the grid may pass that bound slightly.

Per-pose series (``standard_values``, ``plan_values``, ``redundant_values``) hold the
objective's index (``objective_index``, e.g. ``lambda_sat``); the worst values of all
three indices are given for the standard and plan scenarios. "Worst" is the
smallest λ_sat or stiffness (N/m) and the largest condition number; it is NaN when a
pose has no value (the scenario is infeasible there). An unbounded λ_sat is ``inf``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from enum import Enum
from typing import Any

import numpy as np

from pipeline.indices.registry import REPORTED_FIELDS, gain_percent, index_spec, spec_of_field, worst
from pipeline.planning.task_infeasible import describe as describe_infeasible
from pipeline.planning.task_plan import PlannedTask
from pipeline.record.json_codec import NULL_REASONS, json_ready
from pipeline.sweep.study import ParameterValue
from pipeline.sweep.variants import Variant
from pipeline.types import FloatArray


class VariantStatus(str, Enum):
    """How a variant ended."""

    PLANNED = "planned"  # the plan is feasible
    INFEASIBLE = "infeasible"  # sampled, but no path meets the limits; ``error`` explains
    FAILED = "failed"  # the pipeline raised (e.g. an unreachable pose); ``error`` says what
    LOST = "lost"  # the executor lost it (a worker died); not journaled, retried on resume


@dataclass(frozen=True)
class VariantResult:
    """One row of the study table (SI units; parameters in study units)."""

    index: int
    key: str
    label: str
    parameters: Mapping[str, ParameterValue]
    status: VariantStatus
    error: str | None
    seconds: float  # wall time of sampling and planning on the worker (s)
    objective_index: str
    standard_feasible: bool
    plan_feasible: bool
    standard_worst_lambda_sat: float
    standard_worst_stiffness_n_per_m: float
    standard_worst_condition_number: float
    plan_worst_lambda_sat: float
    plan_worst_stiffness_n_per_m: float
    plan_worst_condition_number: float
    redundant_worst: float  # worst over poses of each pose's own best objective value
    gain_percent: float  # plan worst over standard worst, positive is better
    standard_values: tuple[float, ...]
    plan_values: tuple[float, ...]
    redundant_values: tuple[float, ...]
    # The plan's worst clearance (m, coal) when the task models its cell; NaN without one.
    plan_worst_clearance_m: float = math.nan

    @property
    def standard_worst(self) -> float:
        """The standard scenario's worst value of the objective index."""
        return float(getattr(self, f"standard_worst_{self.objective_index}"))

    @property
    def plan_worst(self) -> float:
        """The plan's worst value of the objective index."""
        return float(getattr(self, f"plan_worst_{self.objective_index}"))

    def to_json(self) -> dict[str, Any]:
        """The row as plain JSON (non-finite floats nulled with ``null_reasons``)."""
        row = asdict(self)
        row["status"] = self.status.value
        row["parameters"] = {k: list(v) if isinstance(v, tuple) else v for k, v in self.parameters.items()}
        for name in _SERIES:
            row[name] = list(row[name])
        out: dict[str, Any] = json_ready(row)
        return out

    @classmethod
    def from_json(cls, row: Mapping[str, Any]) -> VariantResult:
        """The inverse of :meth:`to_json` (raises ``KeyError``/``TypeError``/``ValueError`` on a bad row)."""
        reasons: Mapping[str, str] = row.get(NULL_REASONS) or {}

        def number(value: Any, path: str) -> float:
            if value is None:
                return float(reasons.get(path, "nan"))
            if not isinstance(value, int | float) or isinstance(value, bool):
                raise TypeError(f"{path}: expected a number, got {value!r}")
            return float(value)

        values: dict[str, Any] = {}
        for spec in fields(cls):
            if spec.name == "plan_worst_clearance_m" and spec.name not in row:
                continue  # rows journaled before the clearance column: its default
            raw = row[spec.name]
            if spec.name in _SERIES:
                values[spec.name] = tuple(number(v, f"{spec.name}/{i}") for i, v in enumerate(raw))
            elif spec.name in _FLOATS:
                values[spec.name] = number(raw, spec.name)
            elif spec.name == "parameters":
                values[spec.name] = {k: _parameter(v) for k, v in raw.items()}
            elif spec.name == "status":
                values[spec.name] = VariantStatus(raw)
            else:
                values[spec.name] = raw
        return cls(**values)


def _parameter(value: Any) -> ParameterValue:
    if isinstance(value, list):
        return (float(value[0]), float(value[1]), float(value[2]))
    if isinstance(value, str):
        return value
    return float(value)


_SERIES = ("standard_values", "plan_values", "redundant_values")
_FLOATS = tuple(f.name for f in fields(VariantResult) if f.type == "float")


def _series(values: FloatArray) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


def outcome_of(variant: Variant, planned: PlannedTask, seconds: float) -> VariantResult:
    """The row of ``variant`` planned as ``planned``."""
    task, grid = planned.task, planned.grid
    spec = index_spec(task.objective.kind)
    objective = spec.field
    count = len(task.poses)
    nan = np.full(count, np.nan)
    standard = planned.baselines.standard
    standard_indices = {name: nan for name in REPORTED_FIELDS}
    if standard.feasible:
        a, b, k = standard.path[:, 0], standard.path[:, 1], standard.path[:, 2]
        poses = np.arange(count)
        standard_indices = {name: np.asarray(getattr(grid, name)[poses, a, b, k], float) for name in REPORTED_FIELDS}
    plan, realised = planned.plan, planned.realised
    plan_indices = {name: nan if realised is None else realised.index(name) for name in REPORTED_FIELDS}
    redundant = np.asarray(planned.per_pose_grid_best, dtype=float)
    if spec.unbounded_at is not None:
        redundant = np.where(redundant >= spec.unbounded_at, np.inf, redundant)
    standard_worst = {name: worst(values, spec_of_field(name).maximise) for name, values in standard_indices.items()}
    plan_worst = {name: worst(values, spec_of_field(name).maximise) for name, values in plan_indices.items()}
    explanation = None if plan.explanation is None else describe_infeasible(task, grid, plan.explanation)
    return VariantResult(
        index=variant.index,
        key=variant.key,
        label=variant.label,
        parameters=dict(variant.parameters),
        status=VariantStatus.PLANNED if plan.feasible else VariantStatus.INFEASIBLE,
        error=explanation,
        seconds=seconds,
        objective_index=objective,
        standard_feasible=standard.feasible,
        plan_feasible=plan.feasible,
        standard_worst_lambda_sat=standard_worst["lambda_sat"],
        standard_worst_stiffness_n_per_m=standard_worst["stiffness_n_per_m"],
        standard_worst_condition_number=standard_worst["condition_number"],
        plan_worst_lambda_sat=plan_worst["lambda_sat"],
        plan_worst_stiffness_n_per_m=plan_worst["stiffness_n_per_m"],
        plan_worst_condition_number=plan_worst["condition_number"],
        redundant_worst=worst(redundant, spec.maximise),
        gain_percent=gain_percent(plan_worst[objective], standard_worst[objective], spec.maximise),
        standard_values=_series(standard_indices[objective]),
        plan_values=_series(plan_indices[objective]),
        redundant_values=_series(redundant),
        plan_worst_clearance_m=_worst_clearance(planned),
    )


def _worst_clearance(planned: PlannedTask) -> float:
    """The plan's smallest clearance over its poses (m, coal); NaN without a cell or a plan."""
    realised = planned.realised
    if planned.task.environment is None or realised is None:
        return math.nan
    return worst(np.asarray(realised.clearance_m, dtype=float), True)


def failed_result(variant: Variant, status: VariantStatus, error: str, seconds: float) -> VariantResult:
    """The row of a variant that produced no plan (``FAILED`` or ``LOST``), NaN values."""
    count = len(variant.task.poses)
    empty = (math.nan,) * count
    return VariantResult(
        index=variant.index,
        key=variant.key,
        label=variant.label,
        parameters=dict(variant.parameters),
        status=status,
        error=error,
        seconds=seconds,
        objective_index=index_spec(variant.task.objective.kind).field,
        standard_feasible=False,
        plan_feasible=False,
        standard_worst_lambda_sat=math.nan,
        standard_worst_stiffness_n_per_m=math.nan,
        standard_worst_condition_number=math.nan,
        plan_worst_lambda_sat=math.nan,
        plan_worst_stiffness_n_per_m=math.nan,
        plan_worst_condition_number=math.nan,
        redundant_worst=math.nan,
        gain_percent=math.nan,
        standard_values=empty,
        plan_values=empty,
        redundant_values=empty,
    )
