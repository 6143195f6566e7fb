"""Benchmarks of the grid planner: ``dp_1d`` and ``dp_2d``.

Synthetic but realistic problems: values smooth in β with noise, joint angles that
vary smoothly with β, tool rotation and pose (steep enough somewhere for the joint-step
limit to bind), and a few percent of invalid states (joint limits, random holes).

* ``dp_1d``: 10,000 poses × 360 β × 8 branches (A = 1), ±5° β steps, 0.1 rad joint step.
* ``dp_2d``: 100 poses × 72 tool rotations × 360 β × 8 branches, ±10° tool-rotation and
  ±5° β steps, 0.1 rad joint step.

The baseline is :func:`pipeline.planning.edgewise.solve_edgewise`, the same two
recursions checking every edge, run in the same process on the first poses of the
same problem and extrapolated per pose; its answer on that slice is compared with the
planner's (``agree``). ``seconds`` is the planner's wall time for the whole problem
(problem construction and validation excluded, timed as ``build_seconds``).
"""

from __future__ import annotations

import math
import time

import numpy as np

from pipeline.bench import BenchResult, benchmark, measure
from pipeline.planning import Mode, PathProblem, solve
from pipeline.planning.edgewise import solve_edgewise

_JOINTS = 7
_JOINT_LIMIT_RAD = np.radians([170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0])  # iiwa ranges, see facts/iiwa14.md
_POSES_PER_CHUNK = 16


def synthetic_problem(
    poses: int,
    rotations: int,
    parameters: int,
    branches: int,
    *,
    seed: int,
    max_parameter_step_deg: float = 5.0,
    max_tool_rotation_step_deg: float = 10.0,
    max_joint_step_rad: float = 0.1,
) -> PathProblem:
    """A maximised-index problem of the given sizes (tool rotations 5° apart)."""
    rng = np.random.default_rng(seed)
    beta = -math.pi + 2.0 * math.pi * np.arange(parameters) / parameters
    rotation = np.radians(5.0) * (np.arange(rotations) - (rotations - 1) / 2.0)
    shape = (poses, rotations, parameters, branches)
    # Per branch and joint: offset, amplitude in β, phase, drift per pose, tool coupling.
    offset = rng.uniform(-1.5, 1.5, (branches, _JOINTS))
    # Slopes dq/dβ up to 1.2 rad/rad, as the iiwa's joints 3 and 5 reach near singular
    # swivel angles; joint 4 (the elbow) hardly depends on β.
    amplitude = rng.uniform(0.05, 1.2, (branches, _JOINTS))
    amplitude[:, 3] *= 0.05
    phase = rng.uniform(-math.pi, math.pi, (branches, _JOINTS))
    drift = rng.uniform(-0.01, 0.01, _JOINTS)
    coupling = rng.uniform(-0.5, 0.5, _JOINTS)
    value_phase = rng.uniform(-math.pi, math.pi, branches)
    q = np.empty(shape + (_JOINTS,))
    values = np.empty(shape)
    valid = np.empty(shape, dtype=bool)
    b = beta[None, None, :, None, None]
    a = rotation[None, :, None, None, None]
    for start in range(0, poses, _POSES_PER_CHUNK):
        stop = min(poses, start + _POSES_PER_CHUNK)
        p = np.arange(start, stop, dtype=float)[:, None, None, None, None]
        angles = offset + amplitude * np.sin(b + phase + drift * p + coupling * a)
        q[start:stop] = angles
        smooth = (
            2.0
            + 0.8 * np.sin(b[..., 0] + value_phase + 0.002 * p[..., 0])
            + 0.3 * np.cos(2.0 * b[..., 0] - value_phase + 0.5 * a[..., 0])
        )
        values[start:stop] = smooth + 0.05 * rng.standard_normal(smooth.shape)
        inside = (np.abs(angles) <= _JOINT_LIMIT_RAD).all(axis=-1)
        valid[start:stop] = inside & (rng.random(inside.shape) > 0.02)
    return PathProblem(
        values=values,
        maximise=True,
        valid=valid,
        q=q,
        parameter_rad=beta,
        tool_rotation_rad=rotation,
        max_parameter_step_rad=math.radians(max_parameter_step_deg),
        max_tool_rotation_step_rad=math.radians(max_tool_rotation_step_deg),
        max_joint_step_rad=max_joint_step_rad,
        allow_branch_change=False,
        segment_break=np.zeros(poses, dtype=bool),
    )


def _run(name: str, sizes: tuple[int, int, int, int], baseline_poses: int, description: str) -> BenchResult:
    poses, rotations, parameters, branches = sizes
    start = time.perf_counter()
    problem = synthetic_problem(poses, rotations, parameters, branches, seed=5)
    build_seconds = time.perf_counter() - start
    with measure() as ours:
        plan = solve(problem, Mode.varying())
    head = problem.head(baseline_poses)
    with measure(trace_memory=False) as reference:
        baseline = solve_edgewise(head, Mode.varying())
    head_plan = solve(head, Mode.varying())
    agree = (
        baseline.feasible == head_plan.feasible
        and (not baseline.feasible or baseline.worst_value == head_plan.worst_value)
        and (not baseline.feasible or abs(baseline.total_motion_rad - head_plan.total_motion_rad) <= 1e-9)
    )
    baseline_seconds = reference.seconds * (poses / baseline_poses)
    return BenchResult(
        name=name,
        unit="poses",
        per_second=poses / ours.seconds,
        baseline_per_second=poses / baseline_seconds,
        peak_mib=ours.peak_mib,
        description=description,
        extra={
            "seconds": ours.seconds,
            "baseline_seconds_extrapolated": baseline_seconds,
            "baseline_poses": baseline_poses,
            "classification_seconds": plan.timings.classification_s,
            "build_seconds": build_seconds,
            "input_mib": (problem.q.nbytes + problem.values.nbytes + problem.valid.nbytes) / 2**20,
            "worst_value": plan.worst_value,
            "agree": agree,
        },
    )


@benchmark("dp_1d")
def dp_1d(quick: bool) -> BenchResult:
    """Planning 10,000 poses × 360 β × 8 branches, ±5° β steps, exact joint-step limit."""
    sizes = (200, 1, 360, 8) if quick else (10_000, 1, 360, 8)
    return _run("dp_1d", sizes, 20 if quick else 200, "grid DP, A = 1: poses planned per second")


@benchmark("dp_2d")
def dp_2d(quick: bool) -> BenchResult:
    """Planning 100 poses × 72 tool rotations × 360 β × 8 branches, exact joint-step limit."""
    sizes = (4, 12, 72, 8) if quick else (100, 72, 360, 8)
    return _run("dp_2d", sizes, 2 if quick else 3, "grid DP, 2-D redundancy: poses planned per second")
