"""Plans as people and tools read them: summary rows, the task document, the run record.

The rows are built from a :class:`~pipeline.sampling.realise.Realised` plan, every index
evaluated exactly at the planned states, so refined plans off the grid are reported as
exactly as grid plans.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from pipeline import __version__
from pipeline.collision.motion import check_motion
from pipeline.geometry import quaternions_wxyz
from pipeline.indices.registry import gain_percent as gain_percent_of
from pipeline.indices.registry import index_spec, spec_of_field, worst
from pipeline.kinematics.ik_srs import kuka_status, kuka_turn, swivel_angles
from pipeline.kinematics.swivel_reference import SwivelReference, configuration_clearance_rad
from pipeline.planning.from_task import StandIns
from pipeline.planning.result import GridPlan
from pipeline.planning.task_plan import PlannedTask
from pipeline.record.json_codec import NULL_REASONS, Nulled
from pipeline.record.reasons import baseline_reasons
from pipeline.record.run_record import HeatMap, RunRecord
from pipeline.record.summary import (
    Baselines,
    BaselineSeries,
    Clearance,
    CollidingMotion,
    GainPercent,
    GridBaselines,
    MotionChecks,
    ObjectiveRow,
    PoseRow,
    Refinement,
    RefusedMotion,
    Summary,
    WarningRow,
)
from pipeline.record.task_document import limits_row, task_document, tool_row
from pipeline.robots import serial_arm
from pipeline.robots.urdf import arm_urdf
from pipeline.run_warnings import RunWarning
from pipeline.sampling.grid import SampledGrid
from pipeline.sampling.realise import Realised
from pipeline.tasks.task import Task
from pipeline.types import FloatArray

UM_PER_M = 1e6


def _number(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def pose_rows(task: Task, plan: Realised) -> list[PoseRow]:
    """The ``summary.json`` pose rows of ``plan`` (SI units, deflection in µm), as models.

    Built from whole-path columns without per-row validation: the rows are checked against
    :class:`~pipeline.record.summary.PoseRow` with the whole summary
    (:attr:`~pipeline.record.run_record.RunRecord.typed_summary`)."""
    return [PoseRow.model_construct(**fields) for fields in _pose_fields(task, plan)]


def pose_objects(task: Task, plan: Realised) -> list[dict[str, Any]]:
    """The JSON objects of :func:`pose_rows` (``row.json_object()`` of each), built without the models."""
    rows = _pose_fields(task, plan)
    for row in rows:
        reasons = row.pop(NULL_REASONS)
        if reasons:
            row[NULL_REASONS] = dict(sorted(reasons.items()))
    return rows


def _pose_fields(task: Task, plan: Realised) -> list[dict[str, Any]]:
    """The fields of every pose row (JSON values; ``null_reasons`` always present)."""
    robot = serial_arm(task.robot)
    reference = SwivelReference(task.redundancy.swivel_reference)
    q = np.asarray(plan.q, dtype=float)
    columns = {
        "position_m": plan.tcp[:, :3, 3].tolist(),
        "quaternion_wxyz": quaternions_wxyz(plan.tcp[:, :3, :3]).tolist(),
        "q_rad": q.tolist(),
        "beta_rad": swivel_angles(robot, q, reference).tolist(),
        "swivel_reference_clearance_rad": configuration_clearance_rad(robot, q, reference).tolist(),
        "tool_rotation_rad": np.asarray(plan.tool_rotation_rad, dtype=float).tolist(),
        "branch": np.asarray(plan.branch).astype(int).tolist(),
        "e1_rad": q[:, 2].tolist(),
        "status": np.asarray(kuka_status(robot, q)).astype(int).tolist(),
        "turn": np.asarray(kuka_turn(q)).astype(int).tolist(),
    }
    indices = {
        "lambda_sat": plan.lambda_sat,
        "stiffness_n_per_m": plan.stiffness_n_per_m,
        "deflection_um": np.asarray(plan.deflection_m) * UM_PER_M,
        "condition_number": plan.condition_number,
    }
    index_columns = {key: np.asarray(values, dtype=float).tolist() for key, values in indices.items()}
    joints = np.asarray(plan.saturating_joint).astype(int).tolist()
    singular = np.asarray(plan.singular).astype(bool).tolist()
    rows = []
    for p, pose in enumerate(task.poses):
        nulls = Nulled()
        fields: dict[str, Any] = {key: column[p] for key, column in columns.items()}
        fields.update({key: nulls.number(key, column[p]) for key, column in index_columns.items()})
        if task.environment is not None:  # the clearance fields are present only with an environment
            fields["clearance_m"] = _number(float(plan.clearance_m[p]))
            fields["nearest_pair"] = plan.clearance_pair[p]
            if plan.nearest_points_m is not None and np.isfinite(plan.nearest_points_m[p]).all():
                fields["nearest_points_m"] = np.asarray(plan.nearest_points_m[p], dtype=float).tolist()
        joint = joints[p]
        fields.update(
            name=pose.name,
            saturating_joint=joint + 1 if joint >= 0 else None,
            singular=[singular[p]],
            null_reasons=nulls.reasons,
        )
        rows.append(fields)
    return rows


def series(values: FloatArray | None, maximise: bool, count: int, unbounded_at: float | None = None) -> BaselineSeries:
    """A baseline series ``{worst, values}``; all-NaN (no such plan) when ``values`` is None.

    Values at or above ``unbounded_at`` (the planner's finite stand-in for an unbounded
    λ_sat) are reported as ``inf``, so they appear as ``null`` with reason ``"inf"`` in
    JSON and as "unbounded" in tables, as the pose rows do.
    """
    if values is None:
        values = np.full(count, np.nan)
    values = np.asarray(values, dtype=float)
    if unbounded_at is not None:
        values = np.where(values >= unbounded_at, np.inf, values)
    nulls = Nulled()
    return BaselineSeries(
        worst=nulls.number("worst", worst(values, maximise)),
        values=nulls.numbers("values", values),
        null_reasons=nulls.reasons,
    )


def _motion_checks(planned: PlannedTask, q: FloatArray) -> MotionChecks:
    """The joint motions of the plan ``q`` checked for collision, and the motions refused before it."""
    task, outcome = planned.task, planned.motion
    motion = outcome.check if outcome is not None else check_motion(task, q)
    steps = [] if motion is None else motion.steps
    names = [pose.name for pose in task.poses]
    nulls = Nulled()
    return MotionChecks(
        interpolation="joint",
        resolution_rad=None if motion is None else motion.resolution_rad,
        checks=sum(m.checks for m in steps),
        worst_m=nulls.number("worst_m", min((m.clearance_m for m in steps), default=math.nan)),
        colliding=[
            CollidingMotion(from_pose=names[m.start], to=names[m.start + 1], clearance_m=m.clearance_m, pair=m.pair)
            for m in (motion.colliding if motion is not None else ())
        ],
        refused=[
            RefusedMotion(
                from_pose=names[r.step.start],
                to=names[r.step.start + 1],
                clearance_m=r.step.clearance_m,
                pair=r.step.pair,
                forbidden_state=[int(i) for i in r.forbidden],
            )
            for r in (() if outcome is None else outcome.refused)
        ],
        null_reasons=nulls.reasons,
    )


def clearance_row(planned: PlannedTask) -> Clearance | None:
    """Clearance of the plan (coal, exact), of the grid baselines, and of the motions between poses."""
    task, realised, grid_clearance = planned.task, planned.realised, planned.grid.clearance_m
    limit = task.limits.min_clearance_m
    if task.environment is None or realised is None or grid_clearance is None or limit is None:
        return None
    count = len(task.poses)
    poses = np.arange(count)
    values = np.asarray(realised.clearance_m, dtype=float)
    worst = int(np.nanargmin(values)) if np.isfinite(values).any() else 0

    def clearance_series(plan: GridPlan) -> BaselineSeries:
        picked = None
        if plan.feasible:
            picked = grid_clearance[poses, plan.path[:, 0], plan.path[:, 1], plan.path[:, 2]]
        return series(picked, True, count)

    b = planned.baselines
    nulls = Nulled()
    return Clearance(
        min_clearance_m=limit,
        worst_m=nulls.number("worst_m", values[worst]),
        worst_pose=task.poses[worst].name,
        worst_pair=realised.clearance_pair[worst],
        values_m=nulls.numbers("values_m", values),
        baselines=GridBaselines(
            standard=clearance_series(b.standard),
            best_constant=clearance_series(b.best_constant),
            grid_optimum=clearance_series(b.grid_optimum),
        ),
        motion=_motion_checks(planned, realised.q),
        null_reasons=nulls.reasons,
    )


# Bytes of the masked copy of one block of poses while a heat map is reduced.
_HEAT_MAP_CHUNK_BYTES = 16 * 2**20


def heat_map(
    task: Task,
    grid: SampledGrid,
    name: str,
    valid: np.ndarray,
    plan: Realised,
    plan_b: np.ndarray,
    held: FloatArray | None = None,
    stand_ins: StandIns | None = None,
) -> HeatMap:
    """The index ``name`` over (pose × parameter × branch), best over the tool rotation.

    ``held``: the index at every ``valid`` state where it is held outside the grid (the
    path problem's values); by default it is read from the grid. ``stand_ins``: where
    ``held`` holds a finite stand-in for the index's ``+inf`` (given back as ``+inf``).
    With one tool rotation, no stand-ins and ``held`` NaN at every state not valid, the
    heat map is a view of ``held``.
    """
    source = getattr(grid, name) if held is None else held
    reduce = np.nanmax if spec_of_field(name).maximise else np.nanmin
    poses, rotations, parameters, branches = valid.shape
    step = max(1, _HEAT_MAP_CHUNK_BYTES // max(1, 8 * valid[0].size))  # poses per block: no full-grid copy
    blocks = [slice(start, start + step) for start in range(0, poses, step)]
    # one tool rotation: the best over it is the value itself, already NaN at every state not valid
    single = rotations == 1 and held is not None and held.dtype == np.float64 and stand_ins is None
    if single and held is not None and all((valid[b] | np.isnan(held[b])).all() for b in blocks):
        return _heat_map(name, held[:, 0], grid, plan, plan_b)
    best = np.empty((poses, parameters, branches))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=RuntimeWarning)  # all-NaN columns stay NaN
        for block in blocks:
            cells = np.asarray(source[block], dtype=float)
            if stand_ins is not None:
                cells = stand_ins.restore(cells, block)
            best[block] = reduce(np.where(valid[block], cells, np.nan), axis=1)
    return _heat_map(name, best, grid, plan, plan_b)


def _heat_map(name: str, best: FloatArray, grid: SampledGrid, plan: Realised, plan_b: np.ndarray) -> HeatMap:
    return HeatMap(
        index_name=name,
        values=best,
        parameter_rad=grid.parameter_rad,
        path_parameter_index=np.asarray(plan_b, dtype=np.int64),
        path_branch=plan.branch,
    )


def file_sha256(path: str) -> str:
    """SHA-256 of a task file's bytes (of the empty string for in-memory tasks)."""
    source = Path(path)
    return hashlib.sha256(source.read_bytes() if source.is_file() else b"").hexdigest()


def run_record(
    task: Task,
    summary: dict[str, Any],
    plan: Realised,
    heatmap: HeatMap | None,
    settings: dict[str, Any],
    software_version: str,
    *,
    summary_is_json: bool = False,
) -> RunRecord:
    """The record the writers read: summary, per-pose arrays, URDF of arm and tool (``summary_is_json``:
    ``summary`` is plain JSON already, see :class:`~pipeline.record.run_record.RunRecord`)."""
    robot = serial_arm(task.robot)
    return RunRecord(
        task_name=task.name,
        task_file_sha256=file_sha256(task.source),
        task_document=task_document(task),
        robot_name=robot.name,
        urdf=arm_urdf(robot, task.masses, task.tool),
        settings=settings,
        software_version=software_version,
        summary=summary,
        heatmap=heatmap,
        joint_torques_nm=plan.torque_nm,
        tau_max_nm=np.asarray(robot.tau_max_nm, dtype=float),
        tcp_poses=plan.tcp,
        wrench_base=plan.wrench_base,
        joint_names=tuple(f"joint_{i + 1}" for i in range(robot.n_joints)),
        summary_is_json=summary_is_json,
    )


def _plan_series(plan: GridPlan, maximise: bool, count: int, unbounded_at: float | None) -> BaselineSeries:
    return series(plan.values if plan.feasible else None, maximise, count, unbounded_at)


def saturation_warnings(task: Task, plan: Realised) -> list[RunWarning]:
    """A ``wrench_saturates`` warning when the plan's worst λ_sat is below 1: the task
    wrench itself (not a multiple of it) drives a joint past its torque limit."""
    lam = np.asarray(plan.lambda_sat, dtype=float)
    below = np.flatnonzero(lam < 1.0)
    if below.size == 0:
        return []
    worst = int(below[np.argmin(lam[below])])
    joint = int(plan.saturating_joint[worst])
    names = [task.poses[p].name for p in below]
    listed = ", ".join(repr(n) for n in names[:5]) + (f" and {len(names) - 5} more" if len(names) > 5 else "")
    message = (
        f"the arm cannot hold the task wrench: worst λ_sat {lam[worst]:.4g} < 1 at pose {task.poses[worst].name!r}"
        f"{f' (joint A{joint + 1} saturates)' if joint >= 0 else ''}; {len(names)} of {len(lam)} poses are below 1 "
        f"({listed}); add `lambda_sat_min: 1` to the objective to require the wrench to be held"
    )
    return [RunWarning("wrench_saturates", message, task.poses[worst].name)]


def motion_warnings(clearance: Clearance | None) -> list[RunWarning]:
    """A ``motion_collides`` warning for every joint motion between poses that comes closer than the limit."""
    if clearance is None:
        return []
    out = []
    for m in clearance.motion.colliding:
        message = (
            f"the joint motion from {m.from_pose!r} to {m.to!r} comes {m.clearance_m * 1000:.1f} mm close "
            f"({m.pair}), below the {clearance.min_clearance_m * 1000:.1f} mm limit"
        )
        out.append(RunWarning("motion_collides", message, m.to))
    return out


def summary_warnings(planned: PlannedTask, clearance: Clearance | None = None) -> list[RunWarning]:
    """Every warning of a planned task: the task loader's, then the plan's."""
    plan_warnings = [] if planned.realised is None else saturation_warnings(planned.task, planned.realised)
    return [*planned.task.warnings, *plan_warnings, *motion_warnings(clearance)]


def objective_row(planned: PlannedTask) -> ObjectiveRow:
    """The objective of a planned task: its index and sense, mode, bounds, and how the refinement went."""
    task, refined = planned.task, planned.baselines.refined
    obj = task.objective
    refinement = None
    if refined is not None:
        nulls = Nulled()
        refinement = Refinement(
            status=refined.status.value,
            improvement=nulls.number("improvement", refined.improvement),
            iterations=refined.iterations,
            solver_s=refined.solver_s,
            message=refined.message,
            null_reasons=nulls.reasons,
        )
    spec = index_spec(obj.kind)
    return ObjectiveRow(
        kind=obj.kind.value,
        index=spec.field,
        sense=spec.sense,
        mode=task.mode.value,
        parameterisation=task.redundancy.parameterisation.value,
        lambda_sat_min=obj.lambda_sat_min,
        condition_number_max=obj.condition_number_max,
        stiffness_min_n_per_m=obj.stiffness_min_n_per_m,
        refinement=refinement,
    )


def typed_summary(planned: PlannedTask) -> Summary:
    """The ``summary.json`` document of a feasible planned task, built from its models."""
    if planned.realised is None:
        raise ValueError("an infeasible plan has no summary")
    return _summary(planned, pose_rows(planned.task, planned.realised))


def _summary(planned: PlannedTask, poses: list[PoseRow]) -> Summary:
    """The summary with the pose rows ``poses`` (empty: the model is made without checking them)."""
    task, maximise, realised = planned.task, planned.maximise, planned.realised
    assert realised is not None
    spec = index_spec(task.objective.kind)
    name = spec.field
    count = len(task.poses)
    b = planned.baselines
    cap = spec.unbounded_at
    plans = {
        "standard": _plan_series(b.standard, maximise, count, cap),
        "best_constant": _plan_series(b.best_constant, maximise, count, cap),
        "grid_optimum": _plan_series(b.grid_optimum, maximise, count, cap),
        "refined": series(realised.index(name), maximise, count, cap),
        "per_pose_grid_best": series(planned.per_pose_grid_best, maximise, count, cap),
        "per_pose_continuous_best": series(planned.per_pose_continuous_best, maximise, count, cap),
    }
    plan_worst = plans["refined"].number("worst")
    gains = Nulled()
    gain_percent = {
        key: gains.number(key, gain_percent_of(plan_worst, plans[key].number("worst"), maximise))
        for key in ("standard", "best_constant", "grid_optimum")
    }
    clearance = clearance_row(planned)
    run_warnings = summary_warnings(planned, clearance)
    summary = (Summary if poses else Summary.model_construct)(
        poses=poses,
        baselines=Baselines(
            standard=plans["standard"],
            best_constant=plans["best_constant"],
            grid_optimum=plans["grid_optimum"],
            refined=plans["refined"],
            per_pose_grid_best=plans["per_pose_grid_best"],
            per_pose_continuous_best=plans["per_pose_continuous_best"],
            gain_percent=GainPercent.model_validate({**gain_percent, "null_reasons": gains.reasons}),
            reasons=baseline_reasons(planned),
            null_reasons={},
        ),
        objective=objective_row(planned),
        limits=limits_row(task),
        tool=tool_row(task),
        warnings=[WarningRow(code=w.code, message=w.message, pose=w.pose) for w in run_warnings],
    )
    if clearance is None:
        return summary
    return summary.model_copy(update={"clearance": clearance})


def summary_of(planned: PlannedTask) -> dict[str, Any]:
    """The ``summary.json`` object of a feasible planned task as plain JSON data (nulls with reasons):
    ``typed_summary(planned).json_object()``, with the pose rows written as JSON objects straight from
    the plan's columns (a model per row, dumped and converted, would cost more than the rest of the
    summary at 10⁴ poses; the record checks the rows against the models once, ``typed_summary``)."""
    if planned.realised is None:
        raise ValueError("an infeasible plan has no summary")
    out = _summary(planned, []).json_object()
    out["poses"] = pose_objects(planned.task, planned.realised)
    return out


def settings_of(planned: PlannedTask) -> dict[str, Any]:
    """The settings an archive records: grid sizes and resolution (rad)."""
    p, a, b, k = planned.grid.shape
    red = planned.task.redundancy
    return {
        "grid_shape": [p, a, b, k],
        "parameterisation": red.parameterisation.value,
        "parameter_step_rad": 2 * math.pi / b,
        "tool_rotation_step_rad": red.tool_rotation_step_rad,
        "mass_set": planned.task.masses.name,
    }


def record_of(planned: PlannedTask) -> RunRecord:
    """The run record of a feasible planned task."""
    task = planned.task
    if planned.realised is None:
        raise ValueError("an infeasible plan has no record")
    name = index_spec(task.objective.kind).field
    valid, path_b = planned.problem.valid, planned.plan.path[:, 1]
    # the problem's values are the objective's index at every valid state, an unbounded λ_sat given back
    # from its stand-in; with no record of the stand-ins the grid still holds the index
    stand_ins = planned.stand_ins
    exact = index_spec(task.objective.kind).unbounded_at is None or stand_ins is not None
    held = planned.problem.values if exact else None
    heatmap = heat_map(task, planned.grid, name, valid, planned.realised, path_b, held, stand_ins)
    summary, settings = summary_of(planned), settings_of(planned)
    record = run_record(task, summary, planned.realised, heatmap, settings, __version__, summary_is_json=True)
    if task.environment is None or name == "clearance_m" or planned.grid.clearance_m is None:
        return record
    clearance = heat_map(task, planned.grid, "clearance_m", valid, planned.realised, path_b)
    return dataclasses.replace(record, clearance_heatmap=clearance)
