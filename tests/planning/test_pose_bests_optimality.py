"""Each pose's continuous best reaches its continuous optimum: compared with scipy SLSQP, multi-start, pose by pose."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import minimize

from pipeline.planning.from_task import build_problem
from pipeline.planning.pose_bests import per_pose_continuous_best, per_pose_grid_best
from pipeline.planning.problem import PathProblem
from pipeline.planning.task_plan import kept_fields, state_evaluator
from pipeline.sampling.sampler import sample_task, task_arrays
from pipeline.tasks.task import load_task

from .continuous_oracle import Evaluate
from .test_refine_optimality import CASES, TASKS

_STEP_RAD = 1e-7


def _pose_optimum(problem: PathProblem, evaluate: Evaluate, pose: int, branch: int, seed: int) -> float:
    """The best value SLSQP reaches at ``pose`` on ``branch`` from the branch's best grid state and two seeded
    perturbations of it (within one grid spacing): max t with s·term/scale ≥ t, the tool rotation in its range."""
    sign = 1.0 if problem.maximise else -1.0
    scored = np.where(problem.valid[pose, :, :, branch], sign * problem.values[pose, :, :, branch], -np.inf)
    a, b = np.unravel_index(int(np.argmax(scored)), scored.shape)
    tool_free = problem.state_shape[0] > 1 and problem.valid[pose].any(axis=(1, 2)).sum() > 1
    low, high = problem.tool_rotation_rad[0], problem.tool_rotation_rad[-1]
    start = problem.parameter_rad[0]

    def terms(xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        tool = xs[:, 0] if tool_free else np.full(len(xs), problem.tool_rotation_rad[a])
        beta = start + np.mod(xs[:, -1] - start, 2 * math.pi)
        count = len(xs)
        out, _, valid = evaluate(np.full(count, pose), tool, beta, np.full(count, branch))
        return np.asarray(out, dtype=float), np.asarray(valid, dtype=bool)

    centre = np.array([problem.tool_rotation_rad[a], problem.parameter_rad[b]])[0 if tool_free else 1 :]
    finite = np.isfinite(terms(centre[None])[0][0])
    scale = max(float(np.min(np.abs(terms(centre[None])[0][0][finite]))), 1e-12)

    def gaps(x: np.ndarray) -> np.ndarray:
        values, _ = terms(x[None, :-1])
        out: np.ndarray = sign * values[0, finite] / scale - x[-1]
        return out

    def jacobian(x: np.ndarray) -> np.ndarray:
        eye = np.eye(x.size - 1) * _STEP_RAD
        values, _ = terms(np.concatenate([x[:-1] + eye, x[:-1] - eye]))
        slopes = sign * (values[: x.size - 1, finite] - values[x.size - 1 :, finite]) / (2 * _STEP_RAD * scale)
        return np.concatenate([slopes.T, -np.ones((int(finite.sum()), 1))], axis=1)

    spacing = np.array([problem.tool_rotation_spacing_rad, problem.parameter_spacing_rad])[0 if tool_free else 1 :]
    bounds = ([(low, high)] if tool_free else []) + [(None, None), (None, None)]
    rng = np.random.default_rng(seed)
    best = -math.inf
    for attempt in range(3):
        x0 = centre + (0.0 if attempt == 0 else 1.0) * rng.uniform(-1, 1, centre.size) * spacing
        if tool_free:
            x0[0] = np.clip(x0[0], low, high)
        x0 = np.append(x0, 0.0)
        x0[-1] = float(np.min(gaps(x0)))
        result = minimize(
            lambda x: -x[-1],
            x0,
            jac=lambda x: np.append(np.zeros(x.size - 1), -1.0),
            method="SLSQP",
            bounds=bounds,
            constraints=[{"type": "ineq", "fun": gaps, "jac": jacobian}],
            options={"maxiter": 300, "ftol": 1e-13},
        )
        values, valid = terms(result.x[None, :-1])
        if valid[0]:
            best = max(best, float(np.min(sign * values[0, finite])))
    return sign * best


@pytest.mark.parametrize("name", ["holes-3-lambda", "contact-3-condition-constant", "milling-3-stiffness"])
def test_each_pose_matches_a_multistart_continuous_optimiser(tmp_path: Path, name: str) -> None:
    source, replacements, poses = CASES[name]
    text = (TASKS / source).read_text()
    for old, new in replacements.items():
        text = text.replace(old, new)
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    task = load_task(path)
    problem = build_problem(task, sample_task(task, keep=kept_fields(task)))
    evaluate = state_evaluator(task, task_arrays(task))
    best = per_pose_continuous_best(problem, evaluate)
    grid = per_pose_grid_best(problem)
    sign = 1.0 if problem.maximise else -1.0
    for pose in range(poses):
        # the same three branches the continuous best starts from: those of the best grid values
        scored = np.where(problem.valid[pose], sign * problem.values[pose], -np.inf).max(axis=(0, 1))
        branches = np.argsort(-scored, kind="stable")[:3]
        found = [_pose_optimum(problem, evaluate, pose, int(k), seed=pose) for k in branches if np.isfinite(scored[k])]
        oracle = sign * max(sign * np.array(found + [grid[pose]]))
        assert best[pose] == pytest.approx(oracle, rel=1e-4)
        assert sign * best[pose] >= sign * oracle - 1e-6 * abs(oracle)
