"""Benchmark ``refine_long``: refining a 1,000-pose path off the grid.

The path is ``tasks/milling.yaml`` sampled every 0.5 mm (1,001 poses; ``quick``: 20 mm,
26 poses) with β every 5°: stiffness along the feed maximised, β varying within ±10°
per pose and the 10° joint-step limit. Sampling and the grid plan are excluded; the
figure is the refinement from the grid optimum (``seconds``, ``cpu_seconds`` the process CPU
time a busy shared machine inflates least, ``iterations``,
``improvement`` in N/m, the LP statuses).

The baseline is the same refinement loop with the same linear program written through
cvxpy with parameters (DPP, canonicalised once, then re-solved, Clarabel), on the
COO canonicalisation backend (the fastest of cvxpy's three here; the one cvxpy picks by
itself from 1,000 parameter values), run in the same process on the first
``baseline_poses`` poses of the path and extrapolated per pose and iteration.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import cvxpy as cp
import numpy as np
from cvxpy.atoms.affine.binary_operators import multiply
from cvxpy.atoms.affine.sum import sum as cp_sum
from cvxpy.atoms.elementwise.abs import abs as cp_abs
from scipy import sparse

from pipeline.bench import BenchResult, benchmark, measure
from pipeline.planning import GridPlan, Mode, PathProblem, solve
from pipeline.planning.refine import Evaluate, refine
from pipeline.planning.refine_program import SOLVER_OPTIONS, Data, Layout, Outcome
from pipeline.planning.task_plan import plan_task, state_evaluator
from pipeline.sampling.sampler import task_arrays
from pipeline.tasks.task import load_task
from pipeline.types import IntArray

CANON_BACKEND = cp.COO_CANON_BACKEND
_USABLE = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)
_TASK = Path(__file__).resolve().parents[2] / "tasks" / "milling.yaml"


def _pick(rows: int, columns: int, row: IntArray, column: IntArray) -> sparse.csr_matrix:
    """Sparse ``(rows, columns)`` matrix with ones at ``(row[j], column[j])``."""
    return sparse.csr_matrix((np.ones(row.size), (row, column)), shape=(rows, columns))


class CvxpyProgram:
    """The same program written with cvxpy parameters (DPP: canonicalised once, re-solved)."""

    def __init__(self, layout: Layout) -> None:
        self.layout = lay = layout
        poses, rows, joints = lay.poses, lay.row_pose.size, lay.joints
        tool_column = np.full(poses, -1, dtype=np.int64)
        tool_column[lay.tool_index] = np.arange(lay.tool_index.size)
        n_tool = lay.tool_index.size
        self.d_tool = cp.Variable(n_tool) if n_tool else None
        self.d_beta = cp.Variable(lay.beta_columns) if lay.beta_columns else None
        self.z = cp.Variable(lay.groups)

        def tool_of(pose: IntArray) -> sparse.csr_matrix:
            keep = tool_column[pose] >= 0
            return _pick(pose.size, n_tool, np.flatnonzero(keep), tool_column[pose][keep])

        def beta_of(pose: IntArray) -> sparse.csr_matrix:
            column = pose if lay.beta_columns == poses else np.zeros_like(pose)
            return _pick(pose.size, lay.beta_columns, np.arange(pose.size), column)

        self.params: dict[str, cp.Parameter] = {}

        def param(name: str, size: int, nonneg: bool = False) -> cp.Parameter:
            self.params[name] = cp.Parameter(size, nonneg=nonneg, name=name)
            return self.params[name]

        linear: cp.Expression = param("value", rows)
        if self.d_tool is not None:
            linear = linear + multiply(param("slope_tool", rows), tool_of(lay.row_pose) @ self.d_tool)
        if self.d_beta is not None:
            linear = linear + multiply(param("slope_beta", rows), beta_of(lay.row_pose) @ self.d_beta)
        groups = _pick(rows, lay.groups, np.arange(rows), lay.row_group)
        constraints = [linear >= groups @ self.z]
        if self.d_tool is not None:
            constraints += [self.d_tool >= param("tool_low", n_tool), self.d_tool <= param("tool_high", n_tool)]
        if self.d_beta is not None:
            size = lay.beta_columns
            constraints += [self.d_beta >= param("beta_low", size), self.d_beta <= param("beta_high", size)]
        links = lay.previous.size
        if links:
            if self.d_tool is not None and lay.tool_step_limited:
                move = tool_of(lay.following) - tool_of(lay.previous)
                step = param("tool_step", links) + move @ self.d_tool
                constraints.append(cp_abs(step) <= param("tool_room", 1, nonneg=True))
            if self.d_beta is not None and lay.beta_columns == poses and lay.beta_step_limited:
                move = beta_of(lay.following) - beta_of(lay.previous)
                step = param("beta_step", links) + move @ self.d_beta
                constraints.append(cp_abs(step) <= param("beta_room", 1, nonneg=True))
            if lay.joint_step_limited and (self.d_tool is not None or self.d_beta is not None):
                # Row l·n + i: joint i of transition l.
                following = np.repeat(lay.following, joints)
                previous = np.repeat(lay.previous, joints)
                step = param("joint_step", links * joints)
                if self.d_tool is not None:
                    step = step + multiply(param("q_tool_next", links * joints), tool_of(following) @ self.d_tool)
                    step = step - multiply(param("q_tool_prev", links * joints), tool_of(previous) @ self.d_tool)
                if self.d_beta is not None:
                    step = step + multiply(param("q_beta_next", links * joints), beta_of(following) @ self.d_beta)
                    step = step - multiply(param("q_beta_prev", links * joints), beta_of(previous) @ self.d_beta)
                constraints.append(cp_abs(step) <= param("joint_room", links * joints, nonneg=True))
        self.program = cp.Problem(cp.Maximize(cp_sum(self.z)), constraints)
        self.tool_column = tool_column

    def _fill(self, data: Data) -> None:
        lay = self.layout
        values = {
            **data.program_fields(lay),
            "tool_step": data.tool_step,
            "beta_step": data.beta_step,
            "tool_room": np.array([data.tool_room]),
            "beta_room": np.array([data.beta_room]),
            "joint_step": data.joint_step.ravel(),
            "joint_room": data.joint_room.ravel(),
        }
        for name, parameter in self.params.items():
            parameter.value = np.asarray(values[name], dtype=float)

    def solve(self, data: Data, solver_options: dict[str, float | int] | None = None) -> Outcome:
        """Solve with ``data``; never raises for a solver outcome (see :class:`Outcome`)."""
        lay = self.layout
        self._fill(data)
        options = {**SOLVER_OPTIONS, **(solver_options or {})}
        start = time.perf_counter()
        empty = np.zeros(0)
        try:
            self.program.solve(solver=cp.CLARABEL, canon_backend=CANON_BACKEND, **options)
        except (cp.SolverError, ValueError) as error:
            return Outcome("solver_error", f"solver error: {error}", empty, empty, empty, time.perf_counter() - start)
        seconds = time.perf_counter() - start
        status = str(self.program.status)
        if status not in _USABLE or self.z.value is None:
            return Outcome(status, f"linear program {status}", empty, empty, empty, seconds)
        d_tool = np.zeros(lay.poses)
        if self.d_tool is not None and self.d_tool.value is not None:
            d_tool[lay.tool_index] = self.d_tool.value
        d_beta = np.zeros(lay.poses)
        if self.d_beta is not None and self.d_beta.value is not None:
            d_beta[:] = np.broadcast_to(np.asarray(self.d_beta.value, dtype=float), (lay.beta_columns,))[
                np.arange(lay.poses) if lay.beta_columns == lay.poses else np.zeros(lay.poses, dtype=np.int64)
            ]
        return Outcome(status, "", d_tool, d_beta, np.asarray(self.z.value, dtype=float).reshape(-1), seconds)


def _planned(spacing_m: float) -> tuple[PathProblem, GridPlan, Evaluate]:
    """The milling path at ``spacing_m``: its problem, grid plan and evaluator."""
    text = (
        _TASK.read_text().replace("spacing_m: 0.025", f"spacing_m: {spacing_m}").replace("step_deg: 2", "step_deg: 5")
    )
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "milling.yaml"
        path.write_text(text)
        task = load_task(path)
    planned = plan_task(task, refine=False)
    return planned.problem, planned.plan, state_evaluator(task, task_arrays(task))


@benchmark("refine_long")
def refine_long(quick: bool) -> BenchResult:
    """Refining a 1,001-pose milling path (stiffness, β varying) from its grid optimum."""
    spacing_m, baseline_poses = (0.02, 10) if quick else (0.0005, 100)
    start = time.perf_counter()
    problem, plan, evaluate = _planned(spacing_m)
    build_seconds = time.perf_counter() - start
    cpu_start = time.process_time()
    with measure(trace_memory=False) as ours:
        refined = refine(problem, plan, evaluate)
    cpu_seconds = time.process_time() - cpu_start
    with measure() as traced:  # memory from a second, traced run of two iterations (tracing slows numpy)
        refine(problem, plan, evaluate, max_iterations=2)
    traced_peak = traced.peak_mib
    head = problem.head(baseline_poses)
    head_plan = solve(head, Mode.varying())
    with measure(trace_memory=False) as reference:
        baseline = refine(head, head_plan, evaluate, program=CvxpyProgram)
    ours_rate = problem.n_poses * max(refined.iterations, 1) / ours.seconds
    baseline_rate = head.n_poses * max(baseline.iterations, 1) / reference.seconds
    return BenchResult(
        name="refine_long",
        unit="pose-iterations",
        per_second=ours_rate,
        baseline_per_second=baseline_rate,
        peak_mib=traced_peak,
        description=(
            f"sequential-LP refinement of a {problem.n_poses}-pose milling path (β every 5°, varying); "
            "baseline: the same loop with the program written through cvxpy parameters (DPP, COO backend)"
        ),
        extra={
            "seconds": ours.seconds,
            "cpu_seconds": cpu_seconds,
            "poses": problem.n_poses,
            "iterations": refined.iterations,
            "status": refined.status.value,
            "message": refined.message,
            "statuses": refined.statuses,
            "improvement": refined.improvement,
            "grid_worst_value": refined.grid_worst_value,
            "worst_value": refined.worst_value,
            "predicted_gain": refined.predicted_gain,
            "solver_seconds": refined.solver_s,
            "evaluate_seconds": refined.evaluate_s,
            "baseline_poses": head.n_poses,
            "baseline_seconds": reference.seconds,
            "baseline_iterations": baseline.iterations,
            "baseline_improvement": baseline.improvement,
            "build_seconds": build_seconds,
        },
    )
