"""Benchmarks of the task pipeline: ``sampling`` (tasks/holes.yaml at 1° β, 5° tool
rotation), ``sampling_e1`` (a 1,000-pose contact line, E1 every 2°) and ``run_holes``
(``plan run tasks/holes.yaml`` end to end, in process).

The baseline of ``sampling`` and ``run_holes`` is the same sampler evaluated one state
(pose, tool rotation, β; its 8 branches) at a time in a Python loop, timed on a few
hundred states and extrapolated to the whole grid; planning and recording are the same
in both. The baseline of ``sampling_e1`` is the vectorised evaluation of every branch of
every state (:func:`~pipeline.sampling.sampler.evaluate_states`, the sampler's former
path, branches outside the joint limits included) in the sampler's chunks, timed on the
first poses and extrapolated per pose.
"""

from __future__ import annotations

import dataclasses
import math
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from pipeline.bench import BenchResult, benchmark, measure, single_blas_thread
from pipeline.kinematics.branches import N_BRANCHES
from pipeline.sampling.grid import SampledGrid
from pipeline.sampling.sampler import (
    CHUNK_STATES,
    evaluate_states,
    grid_rotations,
    sample_task,
    task_arrays,
)
from pipeline.tasks.task import RedundancySampling, Task, load_task, parse_task

TASKS = Path(__file__).resolve().parents[2] / "tasks"
HOLES = TASKS / "holes.yaml"
_LOOP_STATES = 300
# tasks/contact.yaml's 0.2 m line at 0.2 mm spacing: 1,000 poses (quick: 10 mm, 20 poses).
_CONTACT_LINE = "end_m: [0.55, 0.10, 0.30], spacing_m: 0.01"
_BASELINE_POSES = 100


def _holes(step_deg: float | None, rotation_step_deg: float | None, poses: int | None) -> Task:
    task = load_task(HOLES)
    red = task.redundancy
    sampling = RedundancySampling(
        parameterisation=red.parameterisation,
        step_rad=math.radians(step_deg) if step_deg else red.step_rad,
        tool_rotation_min_rad=red.tool_rotation_min_rad,
        tool_rotation_max_rad=red.tool_rotation_max_rad,
        tool_rotation_step_rad=math.radians(rotation_step_deg) if rotation_step_deg else red.tool_rotation_step_rad,
    )
    return dataclasses.replace(task, redundancy=sampling, poses=task.poses[:poses] if poses else task.poses)


def _loop_seconds_per_state(task: Task, states: int) -> float:
    """Seconds per state of the sampler called one state at a time."""
    arrays = task_arrays(task)
    params = task.redundancy.parameter_values()
    rotations = grid_rotations(task)
    rng = np.random.default_rng(0)
    picks = zip(
        rng.integers(len(task.poses), size=states),
        rng.choice(rotations, states),
        rng.choice(params, states),
        strict=True,
    )
    start = time.perf_counter()
    for p, a, b in picks:
        evaluate_states(task, arrays, np.array([p]), np.array([a]), np.array([b]))
    return (time.perf_counter() - start) / states


def _sampling_result(
    name: str, task: Task, baseline_seconds: Callable[[SampledGrid], float], description: str, **extra: object
) -> BenchResult:
    """Configurations per second of sampling ``task`` against ``baseline_seconds(grid)`` for the same grid.

    The task is sampled timed, then again traced for its peak memory (tracing slows numpy), then the
    baseline is timed, all with BLAS on one thread; ``extra`` joins the grid's shape, seconds and valid share.
    """
    with single_blas_thread():
        with measure(trace_memory=False) as ours:
            grid = sample_task(task)
        with measure() as traced:
            sample_task(task)
        baseline = baseline_seconds(grid)
    configurations = grid.valid.size
    return BenchResult(
        name=name,
        unit="configurations",
        per_second=configurations / ours.seconds,
        baseline_per_second=configurations / baseline,
        peak_mib=traced.peak_mib,
        description=description,
        extra={
            "grid_shape": list(grid.shape),
            "seconds": ours.seconds,
            "baseline_seconds_extrapolated": baseline,
            **extra,
            "valid_fraction": float(grid.valid.mean()),
        },
    )


@benchmark("sampling")
def bench_sampling(quick: bool) -> BenchResult:
    """Configurations per second of sampling tasks/holes.yaml at 1° β and 5° tool rotation."""
    task = _holes(5.0, 30.0, 2) if quick else _holes(1.0, 5.0, None)

    def loop_seconds(grid: SampledGrid) -> float:
        return grid.valid.size / N_BRANCHES * _loop_seconds_per_state(task, 30 if quick else _LOOP_STATES)

    description = (
        "tasks/holes.yaml: closed-form IK over tool rotation × β × 8 branches and every index, "
        "against the same sampler called one (pose, rotation, β) state at a time"
    )
    return _sampling_result("sampling", task, loop_seconds, description)


def _contact_line(poses: int) -> Task:
    """tasks/contact.yaml with its line resampled to ``poses`` poses (0.2 m / poses apart)."""
    spacing = 0.2 / poses
    end = 0.10 - spacing
    text = (TASKS / "contact.yaml").read_text()
    if _CONTACT_LINE not in text:
        raise ValueError(f"tasks/contact.yaml no longer holds the line {_CONTACT_LINE!r} this benchmark resamples")
    line = f"end_m: [0.55, {end:.6f}, 0.30], spacing_m: {spacing:.6f}"
    return parse_task(text.replace(_CONTACT_LINE, line), source="contact.yaml")


def _every_branch_seconds(task: Task, poses: int) -> float:
    """Seconds of evaluate_states over every state of the first ``poses`` poses, in the sampler's chunks."""
    arrays = task_arrays(task)
    params = task.redundancy.parameter_values()
    p_idx, b_idx = (g.ravel() for g in np.meshgrid(np.arange(poses), np.arange(params.size), indexing="ij"))
    start = time.perf_counter()
    for first in range(0, p_idx.size, CHUNK_STATES):
        rows = slice(first, first + CHUNK_STATES)
        evaluate_states(task, arrays, p_idx[rows], np.zeros(p_idx[rows].size), params[b_idx[rows]])
    return time.perf_counter() - start


@benchmark("sampling_e1")
def bench_sampling_e1(quick: bool) -> BenchResult:
    """Configurations per second of sampling a 1,000-pose contact line (E1 every 2°, 8 branches)."""
    poses = 20 if quick else 1000
    baseline_poses = 5 if quick else _BASELINE_POSES
    task = _contact_line(poses)
    description = (
        f"tasks/contact.yaml's line at {poses} poses, E1 every 2° × 8 branches: IK and every index "
        "at the branches inside the limits, against evaluating every branch of every state (extrapolated)"
    )
    return _sampling_result(
        "sampling_e1",
        task,
        lambda _: _every_branch_seconds(task, baseline_poses) * poses / baseline_poses,
        description,
        baseline_poses=baseline_poses,
    )


@benchmark("run_holes")
def bench_run_holes(quick: bool) -> BenchResult:
    """``plan run tasks/holes.yaml`` end to end (load, sample, plan, record), runs per second."""
    from pipeline.planning.task_plan import plan_task
    from pipeline.record import write_run
    from pipeline.record.assemble import record_of

    task = _holes(None, None, 3 if quick else None)
    with single_blas_thread(), tempfile.TemporaryDirectory() as folder:
        with measure(trace_memory=False) as ours:
            planned = plan_task(task)
            write_run(record_of(planned), Path(folder) / "run")
        with measure() as traced:  # peak memory of a second, traced run
            plan_task(task)
        per_state = _loop_seconds_per_state(task, 30 if quick else _LOOP_STATES)
    states = planned.grid.valid.size // N_BRANCHES
    baseline_seconds = ours.seconds - planned.seconds["sampling"] + states * per_state
    return BenchResult(
        name="run_holes",
        unit="runs",
        per_second=1.0 / ours.seconds,
        baseline_per_second=1.0 / baseline_seconds,
        peak_mib=traced.peak_mib,
        description="plan run tasks/holes.yaml in process at its default resolution, against the same run "
        "with the sampler called one state at a time (extrapolated)",
        extra={
            "seconds": ours.seconds,
            **{f"{k}_seconds": v for k, v in planned.seconds.items()},
            "grid_shape": list(planned.grid.shape),
        },
    )
