"""Planning one task: sample → path problem → plan → baselines → refinement.

:func:`plan_task` turns a validated task into a :class:`PlannedTask` (the sampled grid,
the plan and its baselines, all realised exactly);
:func:`pipeline.record.assemble.record_of` turns that into the run record the writers
read. The CLI only wires these to files and the terminal.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Collection
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from pipeline.collision.cell import cell_model
from pipeline.exceptions import InfeasiblePlanError, InputError
from pipeline.indices.registry import index_spec, worst
from pipeline.planning import GridPlan, PathProblem
from pipeline.planning.baselines import Baselines, compare_baselines
from pipeline.planning.from_task import (
    StandIns,
    build_problem,
    fixed_parameter_index,
    index_values,
    task_mode,
    zero_rotation_index,
)
from pipeline.planning.memory import check_run_memory
from pipeline.planning.motion_refusal import MotionOutcome, raise_if_motion_blocked, refuse_colliding_motions
from pipeline.planning.pareto import ParetoFront, pareto_front
from pipeline.planning.pose_bests import better_of
from pipeline.planning.progress import Stages, stage
from pipeline.planning.refine import Evaluate, RefineStatus
from pipeline.robots.model import SerialArm
from pipeline.sampling.branch_states import OPTIONAL_FIELDS, branch_states
from pipeline.sampling.constraints import states_allowed
from pipeline.sampling.grid import SampledGrid
from pipeline.sampling.grid_index import SolvedIndex
from pipeline.sampling.realise import Realised, realise
from pipeline.sampling.sampler import (
    TaskArrays,
    sample_task,
    task_arrays,
)
from pipeline.sampling.threads import chunks_in_threads, worker_count
from pipeline.tasks.task import ObjectiveKind, Task

# States per chunk of an off-grid evaluation, chunks evaluated in threads (:func:`state_evaluator`).
EVALUATION_CHUNK = 8192


@dataclass(frozen=True)
class PlannedTask:
    """A task's grid, its plan and baselines, and how long each stage took (s).

    ``realised`` is the plan — refined where refinement improved it — evaluated exactly;
    it is ``None`` when the plan is infeasible.
    """

    task: Task
    grid: SampledGrid
    problem: PathProblem
    plan: GridPlan
    baselines: Baselines
    realised: Realised | None
    per_pose_grid_best: np.ndarray  # (P,) each pose's own best grid value
    per_pose_continuous_best: np.ndarray  # (P,) each pose's own best refined alone (NaN without refinement)
    seconds: dict[str, float] = field(default_factory=dict)
    motion: MotionOutcome | None = None  # motions between poses (with a cell): checked, and those refused
    # where problem.values hold the unbounded stand-in for the grid's +inf (λ_sat), when the grid does not
    # keep the objective's index itself
    stand_ins: StandIns | None = None

    @property
    def maximise(self) -> bool:
        """True when the objective's worst value is maximised."""
        return self.problem.maximise


def require_serial_arm(task: Task) -> None:
    """Raise :class:`InputError` for tasks ``plan run`` cannot record (the planar seed arm).

    The planar arm of seed 001 Fig. 3 is sampled (``plan sample``) and reproduced in
    tests; its plans have no URDF, 7-joint rows or controller conventions to record.
    """
    if not isinstance(task.robot, SerialArm):
        raise InputError(
            f"robot {task.robot.name!r} is a planar seed model: plan sample shows its landscape "
            "(e.g. plan sample examples/planar3.yaml); plan run plans and records 7-DOF arms only",
            file=task.source,
            field="robot",
        )


def evaluated_fields(task: Task) -> frozenset[str]:
    """The optional indices (:data:`~pipeline.sampling.branch_states.OPTIONAL_FIELDS`) that the objective
    or a constraint of ``task`` reads: the only ones :func:`state_evaluator` evaluates."""
    objective = task.objective
    fields = {index_spec(objective.kind).field}
    if objective.lambda_sat_min is not None:
        fields.add("lambda_sat")
    if objective.condition_number_max is not None:
        fields.add("condition_number")
    if objective.stiffness_min_n_per_m is not None:
        fields.add("stiffness_n_per_m")
    if task.limits.min_clearance_m is not None:
        fields.add("clearance_m")
    return frozenset(fields & OPTIONAL_FIELDS)


def state_evaluator(task: Task, arrays: TaskArrays) -> Evaluate:
    """The planner's view of off-grid states: the objective's terms, q and validity.

    For λ_sat the terms are the per-joint saturating intensities λ_i (the state's
    value is their minimum; ``+inf`` for a joint the wrench does not load, left out of
    the refinement's programs); for stiffness and the condition number the index itself.
    Validity includes the task's constraints, as on the grid.
    """
    kind = task.objective.kind
    needed = evaluated_fields(task)
    # The exact clearance shares one Pinocchio data object: it is evaluated on one thread.
    workers = 1 if "clearance_m" in needed else worker_count()

    def chunk(
        pose: np.ndarray, tool: np.ndarray, parameter: np.ndarray, branch: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        ev = branch_states(task, arrays, pose, tool, parameter, np.asarray(branch, dtype=np.int64), needed)
        allowed = states_allowed(
            task, ev.valid, ev.gravity_infeasible, ev.lambda_sat, ev.condition_number, ev.stiffness_n_per_m,
            ev.clearance_m,
        )  # fmt: skip
        # λ_sat: the per-joint λ_i, +inf for a joint the wrench does not load (that term never binds)
        terms = ev.lambda_joint if kind is ObjectiveKind.LAMBDA_SAT else ev.index(index_spec(kind).field)[:, None]
        return terms, ev.q, allowed & ~np.isnan(terms).any(axis=1)

    def evaluate(
        pose: np.ndarray, tool: np.ndarray, parameter: np.ndarray, branch: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        count = len(pose)
        if workers == 1 or count <= EVALUATION_CHUNK:
            return chunk(pose, tool, parameter, branch)
        parts = [slice(start, start + EVALUATION_CHUNK) for start in range(0, count, EVALUATION_CHUNK)]
        # the kernels release the GIL and a state's values do not depend on its batch: the same values,
        # on every core (BLAS on one thread each: its products here are of small matrices)
        with threadpool_limits(limits=1, user_api="blas"):
            done = list(
                chunks_in_threads(
                    lambda part: chunk(pose[part], tool[part], parameter[part], branch[part]), parts, workers
                )
            )
        terms, q, ok = (np.concatenate(field) for field in zip(*done, strict=True))
        return terms, q, ok

    return evaluate


def kept_fields(task: Task, also: Collection[ObjectiveKind] = ()) -> frozenset[str]:
    """The grid fields a planned task stores: the objective's index (the path problem's values
    and the heat map), the clearance with a cell (its heat map and the collision checks), and the
    indices ``also`` (a trade-off's second index). The others are evaluated again where read."""
    names = {index_spec(kind).field for kind in (task.objective.kind, *also)}
    if cell_model(task) is not None:
        names |= {"clearance_m", "clearance_pair"}
    return frozenset(names)


def plan_task(
    task: Task,
    progress: Stages | None = None,
    refine: bool = True,
    memory_limit_bytes: int | None = None,
    also_keep: Collection[ObjectiveKind] = (),
) -> PlannedTask:
    """Sample ``task``, plan it in its mode, refine the plan, and plan the baselines.

    An infeasible plan is returned, not raised: the caller decides (``plan run``
    exits with code 3 and the explanation). ``progress`` reports the ``sampling``
    and the stages of :func:`~pipeline.planning.baselines.compare_baselines`.
    Before sampling, a run whose estimated memory exceeds ``memory_limit_bytes``
    (default: the memory available) raises :class:`~pipeline.planning.memory.RunTooLargeError`.
    The grid stores the indices of :func:`kept_fields` (``also_keep``: further objectives to be
    read over the whole grid, as :func:`trade_off` does).
    """
    if isinstance(task.robot, SerialArm):
        check_run_memory(task, memory_limit_bytes)
    seconds: dict[str, float] = {}
    start = time.perf_counter()
    grid = sample_task(task, stage(progress, "sampling"), keep=kept_fields(task, also_keep))
    seconds["sampling"] = time.perf_counter() - start
    start = time.perf_counter()
    arrays = task_arrays(task)
    problem = build_problem(task, grid)
    grid, stand_ins = _objective_held_once(task, arrays, grid, also_keep)

    def plan_problem(problem: PathProblem) -> tuple[Baselines, Realised | None]:
        baselines = compare_baselines(
            problem,
            standard_parameter_index=fixed_parameter_index(task, grid),
            standard_tool_rotation_index=zero_rotation_index(grid),
            mode=task_mode(task, grid),
            evaluate=state_evaluator(task, arrays) if refine else None,
            progress=progress,
        )
        plan = baselines.grid_optimum
        if not plan.feasible:
            return baselines, None
        best = baselines.refined
        if best is not None and best.status is RefineStatus.IMPROVED:
            return baselines, realise(task, arrays, best.tool_rotation_rad, best.parameter_rad, best.branch)
        a, b, k = plan.path[:, 0], plan.path[:, 1], plan.path[:, 2]
        return baselines, realise(task, arrays, grid.tool_rotation_rad[a], grid.parameter_rad[b], k)

    baselines, realised = plan_problem(problem)
    motion = None
    if cell_model(task) is not None:
        latest = [baselines]

        def replan(restricted: PathProblem) -> tuple[GridPlan, Realised | None]:
            latest[0], again = plan_problem(restricted)
            return latest[0].grid_optimum, again

        problem, _, realised, motion = refuse_colliding_motions(task, problem, baselines.grid_optimum, realised, replan)
        baselines = latest[0]
    refined_s = baselines.refined.total_s if baselines.refined else 0.0
    seconds["planning"] = time.perf_counter() - start - refined_s
    if baselines.refined is not None:
        seconds["refinement"] = baselines.refined.total_s
    plan = baselines.grid_optimum
    continuous_best = baselines.continuous_best_by_pose
    if realised is not None and baselines.refined is not None and baselines.refined.status is RefineStatus.IMPROVED:
        # the refined plan as realised exactly (its round-off may differ from the evaluator's) bounds each
        # pose's continuous best from below, as the refinement's own values do in compare_baselines
        values = realised.index(index_spec(task.objective.kind).field)
        continuous_best = better_of(continuous_best, values, problem.maximise)
        baselines = dataclasses.replace(
            baselines,
            continuous_best_by_pose=continuous_best,
            per_pose_continuous_best=worst(continuous_best, problem.maximise),
        )
    return PlannedTask(
        task=task,
        grid=grid,
        problem=problem,
        plan=plan,
        baselines=baselines,
        realised=realised,
        per_pose_grid_best=baselines.grid_best_by_pose,
        per_pose_continuous_best=continuous_best,
        seconds=seconds,
        motion=motion,
        stand_ins=stand_ins,
    )


def _objective_held_once(
    task: Task, arrays: TaskArrays, grid: SampledGrid, also_keep: Collection[ObjectiveKind]
) -> tuple[SampledGrid, StandIns | None]:
    """``grid`` without its own copy of the objective's index, which the path problem's values hold at
    every allowed state (all the heat map reads), and where an unbounded index stands in there as a
    finite value, the states where the grid had ``+inf`` (one bit each). The index is evaluated again
    where read elsewhere (a single pose's explanation, a baseline's states). A trade-off's index
    (``also_keep``) stays stored."""
    spec = index_spec(task.objective.kind)
    if task.objective.kind in also_keep:
        return grid, None
    stored = np.asarray(getattr(grid, spec.field))
    stand_ins = None if spec.unbounded_at is None else StandIns.of(stored, spec.unbounded_at)
    lazy: dict[str, Any] = {
        spec.field: SolvedIndex(task, arrays, grid.parameter_rad, grid.tool_rotation_rad, spec.field, stored.dtype)
    }
    return dataclasses.replace(grid, **lazy), stand_ins


def raise_if_collision_blocked(planned: PlannedTask) -> None:
    """Raise :class:`InfeasiblePlanError` naming the first pose whose every otherwise allowed state is closer
    to the cell (or the robot itself) than ``limits.min_clearance_m``, with the nearest pair and distance, or
    whose refusal of colliding joint motions between poses left no plan (or one that still collides)."""
    task, grid = planned.task, planned.grid
    raise_if_motion_blocked(task, planned.plan, planned.motion)
    limit = task.limits.min_clearance_m
    if planned.plan.feasible or limit is None or grid.clearance_m is None or grid.clearance_pair is None:
        return
    model = cell_model(task)
    for p, pose in enumerate(task.poses):
        if planned.problem.valid[p].any():
            continue
        free = states_allowed(task, grid.valid[p], grid.gravity_infeasible[p], grid.lambda_sat[p],
                              grid.condition_number[p], grid.stiffness_n_per_m[p])  # fmt: skip
        if not free.any():
            continue
        values = np.where(free, grid.clearance_m[p], -np.inf)
        best = np.unravel_index(int(np.argmax(values)), values.shape)
        distance = float(values[best])
        pair = int(grid.clearance_pair[p][best])
        names = " vs ".join(model.pair_names[pair]) if model is not None and pair >= 0 else "?"
        where = "inside" if distance < 0 else "apart"
        raise InfeasiblePlanError(
            f"{pose.name}: {names} {abs(distance) * 1000:.1f} mm {where} at the best of every β, tool rotation "
            f"and branch, below the clearance limit of {limit * 1000:.1f} mm",
            pose_index=p,
            limit="min_clearance_m",
        )


def trade_off(planned: PlannedTask, second: ObjectiveKind, levels: int | None = None) -> ParetoFront:
    """Non-dominated grid plans between the task's objective and index ``second``.

    Both are judged by their worst value along the path, each in its own sense; the
    second index is masked like the objective (an unbounded λ_sat stands in as
    :data:`LAMBDA_UNBOUNDED`).
    """
    values = index_values(planned.grid, second)
    problem = planned.problem
    usable = problem.valid & np.isfinite(values)
    if not np.array_equal(usable, problem.valid):
        problem = dataclasses.replace(problem, valid=usable, values=np.where(usable, problem.values, np.nan))
    return pareto_front(
        problem,
        np.where(usable, values, 0.0),
        index_spec(second).maximise,
        mode=task_mode(planned.task, planned.grid),
        levels=levels,
    )
