"""Benchmarks ``ik`` and ``beta_arcs``: closed-form SRS inverse kinematics and feasible swivel arcs.

Workload: seeded random flange poses of the iiwa 14 (forward kinematics of uniform
configurations within the joint limits, so every pose is reachable).

``ik`` — ours: one batched :func:`pipeline.kinematics.ik_srs.ik_swivel` call over 1,000 poses ×
360 swivel angles × 8 branches (2.88 M solutions, those outside the joint limits
included since both versions compute them). Baseline: the same function called for
one pose and one β at a time (8 solutions per call) on a few hundred of them; its
rate extrapolates to the full problem. ``ik_e1`` — the same for
:func:`pipeline.kinematics.ik_srs.ik_e1` at 360 values of E1.

``beta_arcs`` — ours: :func:`pipeline.kinematics.redundancy_arcs.beta_arc_table` over many poses
in one call (exact arcs of all 8 branches). Baseline: ssik's self-motion charts
(``Manipulator.self_motion(T)``, then ``in_limits()`` of each of the 8 charts) one
pose at a time when ssik is importable; otherwise a dense sweep of 3,600 β one pose
at a time (grid resolution only, not exact).

Timing: the best of ``REPEATS`` runs of each version (one run with ``quick``), with
memory tracing off; the peak memory comes from one more, traced, run of ours.
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from pipeline.bench import BenchResult, benchmark, measure
from pipeline.kinematics.forward import flange_poses
from pipeline.kinematics.ik_srs import ik_e1, ik_swivel
from pipeline.kinematics.redundancy_arcs import beta_arc_table
from pipeline.robots import SerialArm, get_robot
from pipeline.types import FloatArray

SEED = 2018
# (poses, β values, baseline (pose, β) calls)
IK_FULL = (1_000, 360, 300)
IK_QUICK = (20, 36, 20)
# (poses, baseline poses)
ARCS_FULL = (2_000, 40)
ARCS_QUICK = (20, 4)
DENSE_SWEEP = 3_600
REPEATS = 3


def best_seconds(run: Callable[[], object], repeats: int) -> float:
    """The shortest wall time (s) of ``repeats`` calls of ``run``."""
    best = math.inf
    for _ in range(repeats):
        with measure(trace_memory=False) as m:
            run()
        best = min(best, m.seconds)
    return best


def traced_peak_mib(run: Callable[[], object]) -> float:
    """Peak traced memory (MiB) of one call of ``run``."""
    with measure() as m:
        run()
    return m.peak_mib


def random_flange_poses(arm: SerialArm, n: int, seed: int) -> FloatArray:
    """Flange poses ``(n, 4, 4)`` of configurations drawn uniformly inside the joint limits."""
    q = np.random.default_rng(seed).uniform(-1.0, 1.0, (n, 7)) * np.asarray(arm.q_max_rad)
    return flange_poses(arm, q)


def ssik_manipulator(arm: SerialArm) -> Any:
    """An ssik ``Manipulator`` built from ``arm``'s own joint origins, flange and limits."""
    import ssik

    transforms = np.zeros((arm.n_joints + 1, 4, 4))
    transforms[:, 3, 3] = 1.0
    transforms[:-1, :3, :3] = arm.origin_rotations()
    transforms[:-1, :3, 3] = arm.origin_translations()
    transforms[-1, :3, :3] = np.eye(3)
    transforms[-1, 2, 3] = arm.flange_offset_m
    limits = np.array([(-m, m) for m in arm.q_max_rad])
    return ssik.Manipulator.from_transforms(transforms, limits=limits)


def _ik_result(name: str, solve: Callable[[SerialArm, FloatArray, FloatArray], object], quick: bool) -> BenchResult:
    """IK solutions per second of ``solve(arm, poses, parameter)`` batched against one (pose, value) at a time."""
    arm = get_robot("iiwa14")
    n_poses, n_values, n_loop = IK_QUICK if quick else IK_FULL
    poses = random_flange_poses(arm, n_poses, SEED)
    values = np.linspace(-math.pi, math.pi, n_values, endpoint=False)
    repeats = 1 if quick else REPEATS
    rng = np.random.default_rng(SEED + 1)
    pick_pose = rng.integers(0, n_poses, n_loop)
    pick_value = rng.uniform(-math.pi, math.pi, n_loop)

    def batched() -> None:
        solve(arm, poses[:, None], values)

    def one_at_a_time() -> None:
        for p, b in zip(pick_pose, pick_value, strict=True):
            solve(arm, poses[p], np.asarray(b))

    solve(arm, poses[:1, None], values)  # warm-up: geometry cache, compiled kernels
    seconds = best_seconds(batched, repeats)
    loop_seconds = best_seconds(one_at_a_time, repeats)
    parameter = "β" if name == "ik" else "E1"
    return BenchResult(
        name=name,
        unit="IK solutions",
        per_second=n_poses * n_values * 8 / seconds,
        baseline_per_second=n_loop * 8 / loop_seconds,
        peak_mib=traced_peak_mib(batched),
        description=(
            f"iiwa 14 closed-form {'swivel' if name == 'ik' else 'E1'} IK, all 8 branches: one batched call "
            f"against the same function one (pose, {parameter}) at a time"
        ),
        extra={"poses": n_poses, "values": n_values, "branches": 8, "baseline_calls": n_loop},
    )


@benchmark("ik")
def bench_ik(quick: bool) -> BenchResult:
    """Closed-form swivel IK solutions per second, batched against one (pose, β) at a time."""
    return _ik_result("ik", ik_swivel, quick)


@benchmark("ik_e1")
def bench_ik_e1(quick: bool) -> BenchResult:
    """Closed-form E1 IK solutions per second, batched against one (pose, E1) at a time."""
    return _ik_result("ik_e1", ik_e1, quick)


def _dense_sweep_arcs(arm: SerialArm, pose: FloatArray) -> int:
    """Arcs of all branches at grid resolution from one dense sweep; returns their count."""
    grid = np.linspace(-math.pi, math.pi, DENSE_SWEEP, endpoint=False)
    valid = ik_swivel(arm, pose, grid).valid
    return int(np.count_nonzero(valid & ~np.roll(valid, 1, axis=0)))


@benchmark("beta_arcs")
def bench_beta_arcs(quick: bool) -> BenchResult:
    """Poses per second for the exact feasible β arcs of all 8 branches."""
    arm = get_robot("iiwa14")
    n_poses, n_loop = ARCS_QUICK if quick else ARCS_FULL
    poses = random_flange_poses(arm, n_poses, SEED + 2)
    repeats = 1 if quick else REPEATS

    def batched() -> None:
        beta_arc_table(arm, poses)

    if importlib.util.find_spec("ssik") is not None:
        manipulator = ssik_manipulator(arm)

        def one_at_a_time() -> None:
            for pose in poses[:n_loop]:
                for chart in manipulator.self_motion(pose).charts:
                    chart.in_limits()

        baseline = "ssik self-motion charts, in_limits() of the 8 charts, one pose at a time"
    else:

        def one_at_a_time() -> None:
            for pose in poses[:n_loop]:
                _dense_sweep_arcs(arm, pose)

        baseline = f"dense sweep of {DENSE_SWEEP} β per pose, one pose at a time (grid resolution)"
    beta_arc_table(arm, poses[:1])  # warm-up
    seconds = best_seconds(batched, repeats)
    loop_seconds = best_seconds(one_at_a_time, repeats)
    return BenchResult(
        name="beta_arcs",
        unit="poses",
        per_second=n_poses / seconds,
        baseline_per_second=n_loop / loop_seconds,
        peak_mib=traced_peak_mib(batched),
        description=f"iiwa 14 exact feasible swivel arcs of all 8 branches, batched; baseline: {baseline}",
        extra={"poses": n_poses, "baseline_poses": n_loop, "branches": 8},
    )
