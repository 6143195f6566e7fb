"""Benchmarks of the grid planner: ``dp_1d`` and ``dp_2d``.

Synthetic but realistic problems: values smooth in β with noise; joint angles smooth
in β, tool rotation and pose, with slopes dq/dβ up to 1.2 rad/rad (the iiwa's joints
3 and 5 reach such slopes near singular swivel angles, joint 4 hardly moves) and
joint 7 turning with the tool; a few percent of invalid states (joint ranges and
random holes). The joint-step limit is enforced exactly and binds in part of the
windows (``edge_checked_fraction``: the valid targets whose window the planner
resolved edge by edge).

* ``dp_1d``: 10,000 poses × 360 β × 8 branches (A = 1), ±5° β steps, 0.1 rad joint step.
* ``dp_2d``: 100 poses × 72 tool rotations (5° apart) × 360 β × 8 branches, ±10°
  tool-rotation and ±5° β steps, 0.2 rad joint step (a 10° tool step alone turns
  joint 7 by 0.17 rad).

The baseline is :func:`pipeline.planning.edgewise.solve_edgewise`, the same two
recursions checking every edge, run in the same process on the first poses of the
same problem and extrapolated per pose; its answer on that slice is compared with the
planner's (``agree``). ``at_least_seconds`` (and ``at_least_cpu_seconds``) time the same problem solved again
knowing the plan's worst value (``solve(at_least=...)``: only the states reaching it are
targets), ``at_least_agree`` says that its plan is the same, ties included.
``seconds`` is the planner's wall time for the whole problem
(building and validating the problem excluded: ``build_seconds``; both:
``seconds_with_build``; a 2-pose problem built and planned first, untimed, loads the
compiled kernels of both), ``cpu_seconds`` its process CPU time (what a busy shared
machine inflates least); ``peak_mib`` comes from a second, traced run (tracing slows
numpy), beside ``input_mib`` of the stored arrays. The joint angles are not stored:
:class:`~pipeline.bench.synthetic_angles.SyntheticAngles` computes them when the
planner asks (``angles_mib_not_stored`` is what they would take), as the pipeline's
own problems solve them again from the inverse kinematics.
"""

from __future__ import annotations

import math
import time

import numpy as np

from pipeline.bench import BenchResult, benchmark, measure, single_blas_thread
from pipeline.bench.synthetic_angles import SyntheticAngles
from pipeline.planning import Mode, PathProblem, solve
from pipeline.planning.edgewise import solve_edgewise
from pipeline.planning.modes import transition_rule
from pipeline.planning.transitions import classify
from pipeline.planning.window_edges import WindowEdges
from pipeline.sampling.threads import chunks_in_threads
from pipeline.types import BoolArray, FloatArray

_JOINTS = 7
_JOINT_RANGE_RAD = np.radians([170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0])  # iiwa 14, facts/iiwa14.md
_POSES_PER_CHUNK = 16
_SAMPLED_TRANSITIONS = 20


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
    """A maximised-index problem of the given sizes (tool rotations 5° apart, centred on 0)."""
    rng = np.random.default_rng(seed)
    beta = -math.pi + 2.0 * math.pi * np.arange(parameters) / parameters
    rotation = np.radians(5.0) * (np.arange(rotations) - (rotations - 1) / 2.0)
    shape = (poses, rotations, parameters, branches)
    # Per branch and joint: offset, amplitude in β (the slope's bound), phase; per joint:
    # drift per pose and how much the joint turns with the tool (joint 7: one for one).
    offset = rng.uniform(-1.5, 1.5, (branches, _JOINTS))
    amplitude = rng.uniform(0.05, 1.2, (branches, _JOINTS))
    amplitude[:, 3] *= 0.05
    phase = rng.uniform(-math.pi, math.pi, (branches, _JOINTS))
    drift = rng.uniform(-0.01, 0.01, _JOINTS)
    coupling = rng.uniform(-0.2, 0.2, _JOINTS)
    coupling[6] = 1.0
    value_phase = rng.uniform(-math.pi, math.pi, branches)
    q = SyntheticAngles(
        offset, amplitude, phase, drift, coupling, beta, rotation, poses, float(np.max(_JOINT_RANGE_RAD))
    )
    values = np.empty(shape)
    valid = np.empty(shape, dtype=bool)
    b = beta[None, None, :, None]
    a = rotation[None, :, None, None]
    # value = 2 + 0.8 sin(β + φ + 0.002 p) + 0.3 cos(2β − φ + a/2) + 0.05 N(0, 1). The smooth part and the
    # joint-range check of each chunk run in threads (numpy's sine and the compiled check release the GIL);
    # the generator's draws (normals, then the holes' uniforms) stay here, chunk after chunk, in their order.
    beta_phase, tool_term = b + value_phase, 0.3 * np.cos(2.0 * b - value_phase + 0.5 * a)

    def smooth_and_inside(start: int) -> tuple[FloatArray, BoolArray]:
        stop = min(poses, start + _POSES_PER_CHUNK)
        p = np.arange(start, stop, dtype=float)[:, None, None, None]
        wave = beta_phase + 0.002 * p  # then 2 + 0.8 sin(·), in place (products and sums commute)
        np.sin(wave, out=wave)
        wave *= 0.8
        wave += 2.0
        return wave + tool_term, q.block_inside(start, stop, _JOINT_RANGE_RAD)

    draws = np.empty((_POSES_PER_CHUNK,) + shape[1:])
    starts = range(0, poses, _POSES_PER_CHUNK)
    for start, (smooth, inside) in zip(starts, chunks_in_threads(smooth_and_inside, starts), strict=True):
        stop = min(poses, start + _POSES_PER_CHUNK)
        chunk = values[start:stop]
        rng.standard_normal(out=chunk)
        chunk *= 0.05
        chunk += smooth
        uniform = draws[: stop - start]
        rng.random(out=uniform)
        np.logical_and(inside, uniform > 0.02, out=valid[start:stop])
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


def _edge_checked_fraction(problem: PathProblem) -> float:
    """Share of valid targets resolved edge by edge, over evenly spread transitions."""
    rule = transition_rule(problem, Mode.varying(), 1)
    edges = WindowEdges(problem, rule)
    mixed = targets = 0
    for pose in np.unique(np.linspace(1, problem.n_poses - 1, _SAMPLED_TRANSITIONS).astype(int)):
        layer = classify(problem, int(pose), problem.valid[pose - 1 : pose + 1], rule, edges)[0]
        mixed += layer.mixed.size
        targets += int(problem.valid[pose].sum())
    return mixed / max(targets, 1)


def _run(name: str, sizes: tuple[int, int, int, int], joint_step_rad: float, baseline_poses: int) -> BenchResult:
    poses = sizes[0]
    # Untimed: a small problem of the same kind loads the compiled kernels of the build and the planner.
    solve(synthetic_problem(2, min(sizes[1], 2), sizes[2], sizes[3], seed=5, max_joint_step_rad=joint_step_rad))
    start = time.perf_counter()
    problem = synthetic_problem(*sizes, seed=5, max_joint_step_rad=joint_step_rad)
    build_seconds = time.perf_counter() - start
    with single_blas_thread():
        cpu_start = time.process_time()
        with measure(trace_memory=False) as ours:
            plan = solve(problem)
        cpu_seconds = time.process_time() - cpu_start
        with measure() as traced:
            solve(problem)
        # Known the plan's worst value, the states below it are left out of the search: few targets.
        at_least_cpu = time.process_time()
        with measure(trace_memory=False) as bounded:
            bounded_plan = solve(problem, at_least=plan.worst_value) if plan.feasible else plan
        at_least_cpu = time.process_time() - at_least_cpu
        head = problem.head(baseline_poses)
        with measure(trace_memory=False) as reference:
            baseline = solve_edgewise(head)
        head_plan = solve(head)
    agree = baseline.feasible == head_plan.feasible and (
        not baseline.feasible
        or (
            baseline.worst_value == head_plan.worst_value
            and abs(baseline.total_motion_rad - head_plan.total_motion_rad) <= 1e-9
        )
    )
    # Pose 0 has no incoming transition: extrapolate per transition.
    baseline_seconds = reference.seconds * (poses - 1) / max(baseline_poses - 1, 1)
    return BenchResult(
        name=name,
        unit="poses",
        per_second=poses / ours.seconds,
        baseline_per_second=poses / baseline_seconds,
        peak_mib=traced.peak_mib,
        description=(
            f"exact grid DP (bottleneck + least motion), {' × '.join(map(str, sizes))} (P, A, B, K), "
            f"{joint_step_rad:g} rad joint step; baseline: the same recursions checking every edge"
        ),
        extra={
            "seconds": ours.seconds,
            "cpu_seconds": cpu_seconds,
            "bottleneck_seconds": plan.timings.bottleneck_s,
            "tie_break_seconds": plan.timings.tie_break_s,
            "baseline_seconds_extrapolated": baseline_seconds,
            "baseline_poses": baseline_poses,
            "build_seconds": build_seconds,
            "input_mib": (problem.values.nbytes + problem.valid.nbytes) / 2**20,
            "angles_mib_not_stored": problem.q.nbytes / 2**20,
            "seconds_with_build": build_seconds + ours.seconds,
            "edge_checked_fraction": _edge_checked_fraction(problem),
            "worst_value": plan.worst_value,
            "agree": agree,
            "at_least_seconds": bounded.seconds,
            "at_least_cpu_seconds": at_least_cpu,
            "at_least_agree": bool(
                np.array_equal(bounded_plan.path, plan.path)
                and bounded_plan.worst_value == plan.worst_value
                and bounded_plan.total_motion_rad == plan.total_motion_rad
            ),
        },
    )


@benchmark("dp_1d")
def dp_1d(quick: bool) -> BenchResult:
    """Planning 10,000 poses × 360 β × 8 branches, ±5° β steps, exact joint-step limit."""
    sizes = (300, 1, 360, 8) if quick else (10_000, 1, 360, 8)
    return _run("dp_1d", sizes, 0.1, 30 if quick else 300)


@benchmark("dp_2d")
def dp_2d(quick: bool) -> BenchResult:
    """Planning 100 poses × 72 tool rotations × 360 β × 8 branches, exact joint-step limit."""
    sizes = (4, 12, 72, 8) if quick else (100, 72, 360, 8)
    return _run("dp_2d", sizes, 0.2, 3 if quick else 4)
