"""Plans in the held modes (``constant``, ``fixed``) as restrictions of the grid.

A held mode keeps the parameter index ``b`` and the branch ``k`` along the whole path,
so a plan stays in one column ``(b, k)`` and only the tool rotation may vary. The
columns are therefore independent problems, and only those valid at every pose (at
some allowed tool rotation) can carry a plan:

* with a single allowed tool rotation (6-DOF poses, or a mode holding it — the
  standard scenario), a column's path is fixed; it is feasible when it is valid at
  every pose and every non-break transition meets the joint-step limit, checked in
  float64 exactly as :mod:`pipeline.planning.transitions` decides it, and its worst
  value is the worst along it. No dynamic programme is run.
* otherwise the candidate columns form a smaller :class:`PathProblem` of shape
  ``(P, A, 1, C)`` (the columns as branches, the branch held), solved by
  :func:`pipeline.planning.dp.solve` under ``constant``.

:func:`explain_held` explains an infeasible held mode on the same kind of restriction —
every column the mode allows, at its allowed tool rotations: the first pose that no
plan reaches and the states reached before it are the whole grid's, so
:func:`~pipeline.planning.infeasible.explain` gives the whole grid's explanation
without a dynamic programme over the states the mode excludes. At a single allowed
tool rotation no dynamic programme is run at all: a column is reached at a pose when
it is valid there and was reached at the pose before with a step that meets the
joint-step limit (or across a segment break), so the columns are swept pose by pose,
solving the angles only of the columns still reached.

Both give exactly the plan :func:`~pipeline.planning.dp.solve` finds on the whole grid,
ties included: the restriction keeps the order of flat state indices, the transition
rules (held modes allow no parameter step and no branch change) and the motions
(only the tool rotation moves). In the fixed case every feasible column has motion 0,
so the plan is the column of smallest flat index among those of best worst value. An
infeasible restriction returns ``None``: the caller solves the whole grid, which also
explains why.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import numpy as np

from pipeline.planning.infeasible import explain
from pipeline.planning.modes import Mode
from pipeline.planning.problem import PathProblem
from pipeline.planning.progress import Progress, Stages, stage
from pipeline.planning.result import GridPlan, Timings
from pipeline.types import BoolArray, FloatArray, IntArray

# Poses per chunk when checking the columns of a fixed tool rotation (bounds temporary memory).
_COLUMN_STATES_PER_CHUNK = 1 << 18


def _allowed_rotations(problem: PathProblem, mode: Mode) -> IntArray:
    rotations = problem.state_shape[0]
    if mode.tool_rotation_index is not None:
        return np.array([mode.tool_rotation_index], dtype=np.int64)
    return np.arange(rotations, dtype=np.int64)


def _candidate_columns(problem: PathProblem, valid: BoolArray, mode: Mode, rotations: IntArray) -> BoolArray:
    """Columns ``(B, K)`` ``valid`` at some allowed tool rotation of every pose."""
    parameters, branches = problem.state_shape[1:]
    candidate = np.ones((parameters, branches), dtype=bool)
    if mode.parameter_index is not None:
        candidate[np.arange(parameters) != mode.parameter_index] = False
    chunk = max(1, _COLUMN_STATES_PER_CHUNK // max(candidate.size * rotations.size, 1))
    for start in range(0, problem.n_poses, chunk):  # a block of poses at a time: bounds the temporaries
        candidate &= valid[start : start + chunk][:, rotations].any(axis=1).all(axis=0)
    return candidate


def solve_held(
    problem: PathProblem, mode: Mode, progress: Stages | None = None, at_least: float | None = None
) -> GridPlan | None:
    """The plan of ``problem`` under the held ``mode``, or ``None`` when it is infeasible.

    ``progress`` reports the ``columns`` check or the passes of the column problem.
    ``at_least``: a worst value some plan under ``mode`` is known to reach (as for
    :func:`~pipeline.planning.dp.solve`): the states that do not reach it are left out,
    so fewer columns are candidates; should none remain feasible, they are checked again
    without it.
    """
    if not mode.holds_parameter:
        raise ValueError("solve_held plans the constant and fixed modes only")
    mode.state_mask(problem)  # validates the mode's indices
    start = time.perf_counter()
    path = None
    if at_least is not None:
        from pipeline.planning.dp import reaching  # dp imports this module

        path = _held_path(problem, problem.valid & reaching(problem, at_least), mode, progress, at_least)
    if path is None:
        path = _held_path(problem, problem.valid, mode, progress, None)
    if path is None:
        return None
    elapsed = time.perf_counter() - start
    return GridPlan.from_path(problem, mode, path, Timings(elapsed, 0.0, elapsed))


def _held_path(
    problem: PathProblem, valid: BoolArray, mode: Mode, progress: Stages | None, at_least: float | None
) -> IntArray | None:
    """The held plan's path ``(P, 3)`` through the states ``valid`` ``(P, A, B, K)`` (those reaching
    ``at_least`` when given), or ``None`` when no column is feasible."""
    rotations = _allowed_rotations(problem, mode)
    candidate = _candidate_columns(problem, valid, mode, rotations)
    columns_b, columns_k = np.nonzero(candidate)
    if columns_b.size == 0:
        return None
    if rotations.size == 1:
        progress_columns = stage(progress, "columns")
        return _fixed_rotation_path(problem, valid, int(rotations[0]), columns_b, columns_k, progress_columns)
    return _column_problem_path(problem, columns_b, columns_k, progress, at_least)


def _fixed_rotation_path(
    problem: PathProblem,
    states: BoolArray,
    rotation: int,
    columns_b: IntArray,
    columns_k: IntArray,
    progress: Progress | None,
) -> IntArray | None:
    """The best column through ``states`` at one tool rotation (smallest flat index among the best), as a path.

    The worst values need no joint angles; the joint steps are then checked column by
    column in the order of the answer (best worst value first, then flat index), in
    batches doubling in size, up to the first column that meets them: usually one.
    """
    poses, count = problem.n_poses, columns_b.size
    sign = 1.0 if problem.maximise else -1.0
    worst = np.full(count, np.inf)
    whole = np.ones(count, dtype=bool)
    chunk = max(1, _COLUMN_STATES_PER_CHUNK // max(count, 1))
    for start in range(0, poses, chunk):
        valid = states[start : start + chunk, rotation][:, columns_b, columns_k]
        values = problem.values[start : start + chunk, rotation][:, columns_b, columns_k]
        whole &= valid.all(axis=0)
        worst = np.minimum(worst, np.where(valid, sign * values, -np.inf).min(axis=0))
    order = np.argsort(-worst, kind="stable")  # the answer's order: best worst value, then flat index
    order = order[whole[order]]
    if order.size == 0:
        return None
    chosen = int(order[0])
    if np.isfinite(problem.max_joint_step_rad):
        done, batch = 0, 1
        while True:
            if done >= order.size:
                return None
            columns = order[done : done + batch]
            meets = _meet_joint_steps(problem, states, rotation, columns_b[columns], columns_k[columns], progress)
            if meets.any():
                chosen = int(columns[int(np.argmax(meets))])
                break
            done, batch = done + batch, 2 * batch
    if progress is not None:
        progress(poses, poses)
    path = np.empty((poses, 3), dtype=np.int64)
    path[:] = (rotation, columns_b[chosen], columns_k[chosen])
    return path


def _meet_joint_steps(
    problem: PathProblem,
    states: BoolArray,
    rotation: int,
    columns_b: IntArray,
    columns_k: IntArray,
    progress: Progress | None,
) -> BoolArray:
    """Which columns ``(C,)`` at one tool rotation meet the joint-step limit at every transition between two
    of their ``states`` (outside segment breaks), decided in float64 as the planner's transitions are."""
    poses, count = problem.n_poses, columns_b.size
    meets = np.ones(count, dtype=bool)
    chunk = max(2, _COLUMN_STATES_PER_CHUNK // max(count, 1))
    limit = problem.max_joint_step_rad
    for start in range(0, poses - 1, chunk - 1):
        stop = min(poses, start + chunk)
        valid = states[start:stop, rotation][:, columns_b, columns_k]
        q = _column_angles(problem, start, stop, rotation, columns_b, columns_k)
        step = np.abs(q[1:] - q[:-1])
        largest = step[..., 0].copy()
        for joint in range(1, step.shape[-1]):
            np.maximum(largest, step[..., joint], out=largest)
        free = problem.segment_break[start + 1 : stop, None]
        with np.errstate(invalid="ignore"):
            meets &= ((largest <= limit) | free | ~(valid[1:] & valid[:-1])).all(axis=0)
        if progress is not None:
            progress(stop, poses)
        if not meets.any():
            break
    return meets


def _column_angles(
    problem: PathProblem, start: int, stop: int, rotation: int, columns_b: IntArray, columns_k: IntArray
) -> FloatArray:
    """Joint angles (rad) ``(m, C, n)`` of the columns at poses ``start … stop − 1`` and one tool rotation.

    Solved state by state when there are fewer columns than parameter values (the
    standard scenario's one column of branches), else as whole poses; the angles are
    the same either way (:mod:`pipeline.sampling.joint_angles`).
    """
    count = columns_b.size
    if count >= problem.state_shape[1]:
        block: FloatArray = problem.q_block(start, stop, rotation)[:, 0][:, columns_b, columns_k]
        return block
    poses = np.repeat(np.arange(start, stop, dtype=np.int64), count)
    rows = stop - start
    q = problem.q_states(poses, np.full(poses.size, rotation), np.tile(columns_b, rows), np.tile(columns_k, rows))
    return q.reshape(rows, count, problem.n_joints)


class _ColumnAngles:
    """The joint angles of the columns ``(b, k)`` of a problem as a ``(P, A, 1, C, n)`` source
    (``A = 1`` when held at one tool ``rotation``)."""

    def __init__(
        self,
        problem: PathProblem,
        columns_b: IntArray,
        columns_k: IntArray,
        poses: int | None = None,
        rotation: int | None = None,
    ):
        self.problem, self.columns_b, self.columns_k, self.rotation = problem, columns_b, columns_k, rotation
        rotations = problem.state_shape[0] if rotation is None else 1
        count = problem.n_poses if poses is None else poses
        self.shape = (count, rotations, 1, int(columns_b.size), problem.n_joints)
        self.bound_rad = problem.joint_bound_rad

    @property
    def nbytes(self) -> int:
        return int(np.prod(self.shape)) * 8

    def block(self, start: int, stop: int) -> FloatArray:
        rotations = range(self.shape[1])
        return np.stack([self.rotation_block(start, stop, r)[:, 0] for r in rotations], axis=1)

    def rotation_block(self, start: int, stop: int, rotation: int) -> FloatArray:
        whole = rotation if self.rotation is None else self.rotation  # held: its one rotation is 0 here
        q = _column_angles(self.problem, start, min(stop, self.shape[0]), whole, self.columns_b, self.columns_k)
        return q[:, None, None]

    def states(self, poses: np.ndarray, a: np.ndarray, b: np.ndarray, k: np.ndarray) -> FloatArray:
        del b  # the single parameter column
        rotation = a if self.rotation is None else np.full_like(a, self.rotation)
        return self.problem.q_states(poses, rotation, self.columns_b[k], self.columns_k[k])

    def head(self, poses: int) -> _ColumnAngles:
        return _ColumnAngles(self.problem, self.columns_b, self.columns_k, poses, self.rotation)

    def __array__(self, dtype: Any = None, copy: Any = None) -> FloatArray:
        q = self.block(0, self.shape[0])
        return q if dtype is None else q.astype(dtype)

    def __getitem__(self, key: Any) -> Any:
        return np.asarray(self)[key]


def _columns(
    problem: PathProblem, valid: BoolArray, columns_b: IntArray, columns_k: IntArray, rotation: int | None
) -> PathProblem:
    """The columns ``(b, k)`` of ``problem`` (at one tool ``rotation``, or all) as a ``(P, A, 1, C)`` problem
    whose branches are the columns, held, their states ``valid`` ``(P, A, B, K)``."""
    rotations = slice(None) if rotation is None else slice(rotation, rotation + 1)
    values = problem.values[:, rotations][:, :, columns_b, columns_k]
    return dataclasses.replace(
        problem,
        values=values[:, :, None],
        valid=valid[:, rotations][:, :, columns_b, columns_k][:, :, None],
        q=_ColumnAngles(problem, columns_b, columns_k, rotation=rotation),
        parameter_rad=np.zeros(1),
        tool_rotation_rad=problem.tool_rotation_rad[rotations],
        allow_branch_change=False,
    )


def _column_problem_path(
    problem: PathProblem, columns_b: IntArray, columns_k: IntArray, progress: Stages | None, at_least: float | None
) -> IntArray | None:
    """The constant-mode plan over the candidate columns, solved as a ``(P, A, 1, C)`` problem (the states
    not reaching ``at_least`` left out of its search, as :func:`~pipeline.planning.dp.solve` does)."""
    from pipeline.planning.dp import solve  # dp imports this module

    columns = _columns(problem, problem.valid, columns_b, columns_k, None)
    plan = solve(columns, Mode.constant(), progress=progress, at_least=at_least)
    if not plan.feasible:
        return None
    column = plan.path[:, 2]
    return np.stack([plan.path[:, 0], columns_b[column], columns_k[column]], axis=-1).astype(np.int64)


def _first_unreached_column(
    problem: PathProblem, rotation: int, columns_b: IntArray, columns_k: IntArray, progress: Progress | None
) -> tuple[int, BoolArray | None]:
    """The first pose that no column ``(b, k)`` held at one tool ``rotation`` reaches, and the columns ``(C,)``
    reached at the pose before (``None`` when it is the first pose), as
    :func:`~pipeline.planning.dp.first_unreached` finds them on the columns' problem.

    ``ValueError`` when a column reaches the last pose.
    """
    poses = problem.n_poses
    reached = problem.valid[0, rotation][columns_b, columns_k]
    if not reached.any():
        return 0, None
    limit = problem.max_joint_step_rad
    pose = 1
    while True:
        if pose == poses:
            raise ValueError("every pose is reached: the problem is feasible")
        live = np.flatnonzero(reached)
        stop = min(poses, pose + max(1, _COLUMN_STATES_PER_CHUNK // live.size))
        survive = problem.valid[pose:stop, rotation][:, columns_b[live], columns_k[live]]  # (m, L)
        if np.isfinite(limit):
            q = _column_angles(problem, pose - 1, stop, rotation, columns_b[live], columns_k[live])
            largest = np.abs(q[1:, :, 0] - q[:-1, :, 0])
            for joint in range(1, q.shape[-1]):
                np.maximum(largest, np.abs(q[1:, :, joint] - q[:-1, :, joint]), out=largest)
            with np.errstate(invalid="ignore"):
                survive &= (largest <= limit) | problem.segment_break[pose:stop, None]
        survive = np.logical_and.accumulate(survive, axis=0)
        none = ~survive.any(axis=1)
        if none.any():
            first = int(np.argmax(none))
            if first > 0:
                reached = np.zeros_like(reached)
                reached[live] = survive[first - 1]
            return pose + first, reached
        reached = np.zeros_like(reached)
        reached[live] = survive[-1]
        pose = stop
        if progress is not None:
            progress(pose, poses)


def explain_held(problem: PathProblem, mode: Mode, progress: Stages | None = None) -> GridPlan:
    """The infeasible plan of ``problem`` under the held ``mode`` (one for which :func:`solve_held` returns
    ``None``), with the explanation :func:`~pipeline.planning.dp.solve` gives on the whole grid.

    ``progress`` reports the ``bottleneck pass`` over the restriction, up to the pose not reached.
    """
    from pipeline.planning.dp import first_unreached, plan_valid  # dp imports this module

    if not mode.holds_parameter:
        raise ValueError("explain_held explains the constant and fixed modes only")
    start = time.perf_counter()
    parameters, branches = problem.state_shape[1:]
    held = np.arange(parameters) if mode.parameter_index is None else np.array([mode.parameter_index])
    columns_b, columns_k = np.repeat(held, branches), np.tile(np.arange(branches), held.size)
    rotations = _allowed_rotations(problem, mode)
    if rotations.size == 1:
        rotation = int(rotations[0])
        pose, column_reached = _first_unreached_column(
            problem, rotation, columns_b, columns_k, stage(progress, "bottleneck pass")
        )
        reached = None if column_reached is None else column_reached[None, None, :]
    else:
        restricted = _columns(problem, problem.valid, columns_b, columns_k, mode.tool_rotation_index)
        pose, reached = first_unreached(restricted, Mode.constant(), progress)
    reachable = None
    if reached is not None:
        reachable = np.zeros(problem.state_shape, dtype=bool)
        reachable[rotations[:, None], columns_b[None, :], columns_k[None, :]] = reached[:, 0, :]
    explanation = explain(problem, mode, plan_valid(problem, mode), problem.valid, pose, reachable)
    elapsed = time.perf_counter() - start
    return GridPlan.infeasible(problem, mode, explanation, Timings(elapsed, 0.0, elapsed))
