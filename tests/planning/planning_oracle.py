"""Brute-force reference for the planner: enumerate every path of a small problem.

Written from the problem's definition only (limits on the actual grid values and joint
angles), independently of the planner's windows and recursions.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from pipeline.planning import Mode, ModeKind, PathProblem

ANGLE_TOLERANCE_RAD = 1e-9  # the problem's documented slack on angular steps


@dataclass(frozen=True)
class Enumeration:
    """Every allowed path with its worst value and motion."""

    paths: np.ndarray  # (N, P, 3) of (a, b, k)
    worst: np.ndarray  # (N,)
    motion: np.ndarray  # (N,)


def wrapped(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped to [−π, π)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def allowed_steps(problem: PathProblem, mode: Mode, source: np.ndarray, target: np.ndarray, pose: int) -> np.ndarray:
    """Whether transitions ``source → target`` (…, 3) into ``pose`` are allowed, from the definition."""
    held = mode.kind is not ModeKind.VARYING
    same_held = (source[..., 1] == target[..., 1]) & (source[..., 2] == target[..., 2])
    if problem.segment_break[pose]:
        return same_held if held else np.ones(source.shape[:-1], dtype=bool)
    beta = problem.parameter_rad
    rotation = problem.tool_rotation_rad
    d_beta = np.abs(wrapped(beta[target[..., 1]] - beta[source[..., 1]]))
    d_rotation = np.abs(rotation[target[..., 0]] - rotation[source[..., 0]])
    q_source = problem.q[pose - 1, source[..., 0], source[..., 1], source[..., 2]]
    q_target = problem.q[pose, target[..., 0], target[..., 1], target[..., 2]]
    d_joint = np.abs(q_target - q_source).max(axis=-1)
    ok = (d_rotation <= problem.max_tool_rotation_step_rad + ANGLE_TOLERANCE_RAD) & (
        d_joint <= problem.max_joint_step_rad
    )
    if held:
        return ok & same_held
    ok &= d_beta <= problem.max_parameter_step_rad + ANGLE_TOLERANCE_RAD
    if not problem.allow_branch_change:
        ok &= source[..., 2] == target[..., 2]
    return ok


def state_allowed(problem: PathProblem, mode: Mode, pose: int, state: np.ndarray) -> np.ndarray:
    """Valid and permitted by the mode's fixed indices."""
    ok = problem.valid[pose, state[..., 0], state[..., 1], state[..., 2]]
    if mode.parameter_index is not None:
        ok &= state[..., 1] == mode.parameter_index
    if mode.tool_rotation_index is not None:
        ok &= state[..., 0] == mode.tool_rotation_index
    return ok


def motion(problem: PathProblem, path: np.ndarray) -> np.ndarray:
    """Total motion (rad) of paths (…, P, 3) from the grid values."""
    beta = problem.parameter_rad[path[..., 1]]
    rotation = problem.tool_rotation_rad[path[..., 0]]
    d_beta = np.abs(wrapped(np.diff(beta, axis=-1)))
    d_rotation = np.abs(np.diff(rotation, axis=-1))
    change = np.diff(path[..., 2], axis=-1) != 0
    return (d_beta + d_rotation + problem.branch_change_cost_rad * change).sum(axis=-1)


def enumerate_paths(problem: PathProblem, mode: Mode, restrict: np.ndarray | None = None) -> Enumeration:
    """All allowed paths (vectorised over the product of the per-pose state sets)."""
    rotations, parameters, branches = problem.state_shape
    states = np.array(list(itertools.product(range(rotations), range(parameters), range(branches))))
    poses = problem.n_poses
    index = np.stack(np.meshgrid(*[np.arange(len(states))] * poses, indexing="ij"), axis=-1).reshape(-1, poses)
    paths = states[index]  # (N, P, 3)
    ok = np.ones(len(paths), dtype=bool)
    for pose in range(poses):
        ok &= state_allowed(problem, mode, pose, paths[:, pose])
        if restrict is not None:
            ok &= restrict[pose, paths[:, pose, 0], paths[:, pose, 1], paths[:, pose, 2]]
        if pose:
            ok &= allowed_steps(problem, mode, paths[:, pose - 1], paths[:, pose], pose)
    paths = paths[ok]
    values = problem.values[np.arange(poses), paths[..., 0], paths[..., 1], paths[..., 2]]
    worst = values.min(axis=1) if problem.maximise else values.max(axis=1)
    return Enumeration(paths, worst, motion(problem, paths))


def path_is_allowed(problem: PathProblem, mode: Mode, path: np.ndarray) -> bool:
    """Every state and every transition of ``path`` (P, 3) respects every limit."""
    ok = all(bool(state_allowed(problem, mode, p, path[p])) for p in range(problem.n_poses))
    return ok and all(bool(allowed_steps(problem, mode, path[p - 1], path[p], p)) for p in range(1, problem.n_poses))
