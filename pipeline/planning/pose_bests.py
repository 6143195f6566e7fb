"""Each pose's best value taken on its own: on the grid, and refined off it.

Neither is a certified bound on what a path can reach (the grid best is beaten by
plans off the grid; the continuous best comes from a local search), so neither is
called one:

* :func:`per_pose_grid_best`: each pose's best valid grid value.
* :func:`per_pose_continuous_best`: each pose refined alone — no limits between poses,
  no mode — with the refinement's machinery (:mod:`pipeline.planning.refine_program`,
  one epigraph variable and one trust region per start), from the best grid state of
  each of its ``starts`` best branches; never below the grid best. The starts' programs
  are independent, each in one or two coordinates, and solved exactly
  (:mod:`pipeline.planning.exact_program`); a start's slopes are taken again only after
  it moves.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from pipeline.indices.registry import best_per_pose
from pipeline.planning.exact_program import program_for
from pipeline.planning.problem import PathProblem
from pipeline.planning.refine import RELEVANT_RATIO
from pipeline.planning.refine_program import Data, Layout
from pipeline.planning.refine_states import Evaluate, Slopes, StateEvaluator, States
from pipeline.planning.trust_region import next_radius, step_in_spacings
from pipeline.types import BoolArray, FloatArray, IntArray


def better_of(first: FloatArray, second: FloatArray, maximise: bool) -> FloatArray:
    """The better of two values at every pose (the larger when ``maximise``); NaN only where both are NaN."""
    out: FloatArray = np.fmax(first, second) if maximise else np.fmin(first, second)
    return out


# Bytes of one float64 temporary over a block of poses' states (the rest of the grid is not copied).
_CHUNK_BYTES = 16 * 2**20
# The per-start arrays of States (its limits_ok is not per start).
_PER_STATE = ("tool", "beta", "terms", "q", "values", "signed", "ok")


def _chunks(problem: PathProblem) -> list[slice]:
    """Blocks of poses whose per-state temporaries take about :data:`_CHUNK_BYTES` (float64 each)."""
    poses = max(1, _CHUNK_BYTES // (8 * problem.n_states))
    return [slice(start, start + poses) for start in range(0, problem.n_poses, poses)]


def per_pose_grid_best(problem: PathProblem) -> FloatArray:
    """Each pose's best valid grid value, ``(P,)`` (NaN where a pose has none)."""
    parts = [best_per_pose(problem.values[c], problem.valid[c], problem.maximise) for c in _chunks(problem)]
    return np.concatenate(parts)


def _starts(problem: PathProblem, starts: int) -> tuple[IntArray, IntArray, IntArray, IntArray]:
    """(pose, a, b, k) of the best grid state of each pose's ``starts`` best branches."""
    sign = 1.0 if problem.maximise else -1.0
    poses, rotations, parameters, branches = problem.values.shape
    cell = np.empty((poses, branches), dtype=np.int64)
    best = np.empty((poses, branches))
    for chunk in _chunks(problem):  # a block of poses at a time: the scores are a float64 per state
        scored = np.where(problem.valid[chunk], sign * np.nan_to_num(problem.values[chunk], nan=0.0), -np.inf)
        per_branch = scored.transpose(0, 3, 1, 2).reshape(scored.shape[0], branches, rotations * parameters)
        cell[chunk] = per_branch.argmax(axis=2)  # (P, K)
        best[chunk] = np.take_along_axis(per_branch, cell[chunk][..., None], axis=2)[..., 0]
    order = np.argsort(-best, axis=1, kind="stable")[:, : max(1, starts)]
    pose = np.repeat(np.arange(poses), order.shape[1])
    branch = order.ravel()
    keep = np.isfinite(best[pose, branch])
    pose, branch = pose[keep], branch[keep]
    a, b = np.divmod(cell[pose, branch], parameters)
    return pose, a.astype(np.int64), b.astype(np.int64), branch.astype(np.int64)


def per_pose_continuous_best(
    problem: PathProblem,
    evaluate: Evaluate,
    *,
    starts: int = 3,
    max_iterations: int = 60,
    min_trust_region: float = 1e-6,
    finite_difference_rad: float = 1e-6,
    tolerance: float = 1e-9,
    grid_best: FloatArray | None = None,
) -> FloatArray:
    """Each pose's best value refined alone, ``(P,)`` (NaN where a pose has no valid state).

    ``grid_best``: :func:`per_pose_grid_best` of ``problem`` when the caller has it.

    Every start keeps its own trust region (grid spacings; updated by
    :func:`~pipeline.planning.trust_region.next_radius`, at most 1) and stops where its
    program predicts no gain above ``tolerance``·max(1, |value|) or its region falls
    below ``min_trust_region``; all starts share one linear program per iteration.
    """
    grid_best = per_pose_grid_best(problem) if grid_best is None else grid_best
    pose, a, b, branch = _starts(problem, starts)
    if pose.size == 0:
        return grid_best
    count = pose.size
    evaluator = StateEvaluator(
        problem, branch, evaluate, np.zeros(max(count - 1, 0), dtype=bool), finite_difference_rad, pose
    )
    sign = evaluator.sign
    current = evaluator.states(problem.tool_rotation_rad[a].astype(float), problem.parameter_rad[b].astype(float))
    rows = _rows(current, sign)
    group = np.full(count, -1, dtype=np.int64)
    has_rows = rows.any(axis=1)
    group[has_rows] = np.arange(int(has_rows.sum()))
    valid_rotations = problem.valid.any(axis=(2, 3)).sum(axis=1)  # (P,)
    tool_index = np.flatnonzero(valid_rotations[pose] > 1) if problem.state_shape[0] > 1 else np.zeros(0, np.int64)
    row_start, row_term = np.nonzero(rows)
    program = program_for(
        Layout(
            poses=count,
            joints=current.q.shape[1],
            tool_index=tool_index,
            beta_columns=count,
            row_pose=row_start,
            row_term=row_term,
            row_group=group[row_start],
            groups=int(has_rows.sum()),
            previous=np.zeros(0, dtype=np.int64),
            following=np.zeros(0, dtype=np.int64),
            tool_step_limited=False,
            beta_step_limited=False,
            joint_step_limited=False,
        )
    )
    rho = np.where(has_rows & current.ok, 1.0, 0.0)
    low, high = problem.tool_rotation_rad[0], problem.tool_rotation_rad[-1]
    slopes = _no_slopes(current)
    stale = np.ones(count, dtype=bool)  # starts moved since their slopes were taken
    for _ in range(max_iterations if row_start.size else 0):
        active = rho >= min_trust_region
        if not active.any():
            break
        slopes = _slopes_of(evaluator, current, np.flatnonzero(active & stale), slopes)
        stale &= ~active
        still = np.isfinite(current.terms[row_start, row_term])
        moved = still & active[row_start]  # slopes of the starts that may move (the others' boxes are empty)
        out_of_reach = current.signed + RELEVANT_RATIO * np.maximum(np.abs(current.signed), 1.0)
        reach_tool = np.where(active, rho, 0.0)[tool_index] * problem.tool_rotation_spacing_rad
        reach_beta = np.where(active, rho, 0.0) * problem.parameter_spacing_rad
        tool = current.tool[tool_index]
        empty = np.zeros(0)
        outcome = program.solve(
            Data(
                # A kept term gone infinite cannot bind: it stands in just out of the start's reach.
                value=np.where(still, sign * current.terms[row_start, row_term], out_of_reach[row_start]),
                slope_tool=np.where(moved, sign * slopes.terms_tool[row_start, row_term], 0.0),
                slope_beta=np.where(moved, sign * slopes.terms_beta[row_start, row_term], 0.0),
                q_tool=slopes.q_tool,
                q_beta=slopes.q_beta,
                tool_low=np.maximum(-reach_tool, low - tool),
                tool_high=np.minimum(reach_tool, high - tool),
                beta_low=-reach_beta,
                beta_high=reach_beta,
                tool_step=empty,
                beta_step=empty,
                tool_room=0.0,
                beta_room=0.0,
                joint_step=np.zeros((0, current.q.shape[1])),
                joint_room=np.zeros((0, current.q.shape[1])),
            )
        )
        if not outcome.usable:
            rho = rho / 2.0
            continue
        predicted = np.where(has_rows, outcome.predicted[np.maximum(group, 0)], -np.inf)
        gain = predicted - current.signed
        converged = gain <= tolerance * np.maximum(1.0, np.abs(current.signed))
        rho = np.where(converged, 0.0, rho)
        moving = np.flatnonzero(active & ~converged)
        if moving.size == 0:
            continue
        candidate = evaluator.on(moving).states(
            np.clip(current.tool[moving] + outcome.d_tool[moving], low, high),
            current.beta[moving] + outcome.d_beta[moving],
        )
        improved = candidate.ok & (candidate.signed > current.signed[moving])
        achieved = np.where(candidate.ok, candidate.signed - current.signed[moving], np.nan)
        step = step_in_spacings(problem, outcome.d_tool[moving], outcome.d_beta[moving])
        rho[moving] = next_radius(rho[moving], step, gain[moving], achieved, improved, 1.0)
        current = _put(current, moving[improved], _take(candidate, np.flatnonzero(improved)))
        stale[moving[improved]] = True
    best = np.full(problem.n_poses, -np.inf)
    np.maximum.at(best, pose, np.where(current.ok, current.signed, -np.inf))
    found = sign * best
    out: FloatArray = np.where(np.isnan(grid_best), np.nan, better_of(found, grid_best, sign > 0))
    return out


def _put_rows(full: np.ndarray, index: IntArray, values: np.ndarray) -> np.ndarray:
    out = full.copy()
    out[index] = values
    return out


def _no_slopes(current: States) -> Slopes:
    """Zero slopes at every start of ``current``."""
    return Slopes(*(np.zeros_like(whole) for whole in (current.terms, current.q, current.terms, current.q)))


def _slopes_of(evaluator: StateEvaluator, current: States, index: IntArray, slopes: Slopes) -> Slopes:
    """``slopes`` with those at the starts ``index`` taken anew (finite differences there only)."""
    if index.size == 0:
        return slopes
    some = evaluator.on(index).slopes(_take(current, index))
    return Slopes(
        *(
            _put_rows(whole, index, part)
            for whole, part in zip(
                (slopes.terms_tool, slopes.q_tool, slopes.terms_beta, slopes.q_beta),
                (some.terms_tool, some.q_tool, some.terms_beta, some.q_beta),
                strict=True,
            )
        )
    )


def _take(current: States, index: IntArray) -> States:
    """The states ``index`` of ``current``."""
    rows: dict[str, Any] = {name: getattr(current, name)[index] for name in _PER_STATE}
    return replace(current, **rows)


def _put(current: States, index: IntArray, some: States) -> States:
    """``current`` with the states ``index`` replaced by ``some``'s (in order)."""
    rows: dict[str, Any] = {name: _put_rows(getattr(current, name), index, getattr(some, name)) for name in _PER_STATE}
    return replace(current, **rows)


def _rows(current: States, sign: float) -> BoolArray:
    """Terms (S, T) of each start that enter its program: finite, within :data:`RELEVANT_RATIO` of its own value."""
    signed_terms = sign * current.terms
    reach = RELEVANT_RATIO * np.maximum(np.abs(current.signed), 1.0)[:, None]
    with np.errstate(invalid="ignore"):
        near = signed_terms - current.signed[:, None] <= reach
    out: BoolArray = np.isfinite(signed_terms) & near & current.ok[:, None]
    return out
