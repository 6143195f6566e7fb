"""Benchmarks of collision checking: ``clearance`` (the batched bound against Pinocchio + coal) and
``run_holes_fixture`` (``plan run tasks/holes_fixture.yaml`` against ``tasks/holes.yaml``, in process).

``clearance``: the iiwa 14 with the holes tool in a 10-primitive cell (a table, three
boxes, three cylinders, two spheres, one mesh hull), random seeded configurations within
the joint limits; the baseline is ``pin.computeDistances`` over the same pairs, one
configuration at a time. The batched model runs compiled (numba), spread over numba's
threads (as many as cores unless ``NUMBA_NUM_THREADS`` says otherwise; the count is in
the description and ``threads``), and again on one thread (``one_thread_per_second``,
``one_thread_ratio``); the first calls of both kernels, which compile them or load them
from numba's cache (and start numba's threads), are not timed but reported as
``compile_seconds``. The three timings are taken in :data:`ROUNDS` interleaved rounds (one in
``--quick``), so that a slow spell of the machine falls on all of them; the figures are the
rounds' medians, ``round_ratios`` each round's ratio (the bound on numba's threads against
the loop of the same round) and ``round_ratio_median`` their median. The coal loop's own
speed varies most (up to 2× from round to round on a shared machine), hence 11 rounds
rather than a few.

``run_holes_fixture``: both runs once untimed (loading what they use), then
:data:`_FIXTURE_ROUNDS` interleaved timed rounds; ``seconds`` and ``holes_seconds`` are
their medians, ``round_ratios`` each round's holes time over its fixture time.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from pipeline.bench import BenchResult, benchmark, measure, single_blas_thread
from pipeline.collision.batch import PARALLEL_FROM, BatchClearance
from pipeline.collision.exact import ExactClearance
from pipeline.robots import get_robot
from pipeline.robots.model import Tool, tcp_from_offset_tilt
from pipeline.tasks.environment import Environment, Obstacle, ObstacleKind
from pipeline.tasks.task import load_task

TASKS = Path(__file__).resolve().parents[2] / "tasks"
ROUNDS = 11  # interleaved rounds of the clearance timings
_FIXTURE_ROUNDS = 3  # timed rounds of the two end-to-end runs


def _at(x: float, y: float, z: float) -> np.ndarray:
    out = np.eye(4)
    out[:3, 3] = (x, y, z)
    return out


def bench_cell() -> Environment:
    """Ten primitives around the iiwa: a table, three boxes, three cylinders, two spheres and a mesh."""
    cube = np.array([[x, y, z] for x in (-0.1, 0.1) for y in (-0.1, 0.1) for z in (-0.1, 0.1)])
    faces = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                      [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])  # fmt: skip
    none: frozenset[str] = frozenset()
    return Environment(
        (
            Obstacle("table", ObstacleKind.HALFSPACE, _at(0, 0, 0), (), frozenset({"link_0"})),
            Obstacle("box-1", ObstacleKind.BOX, _at(0.6, 0.3, 0.4), (0.2, 0.3, 0.4), none),
            Obstacle("box-2", ObstacleKind.BOX, _at(-0.5, 0.5, 0.8), (0.3, 0.1, 0.2), none),
            Obstacle("box-3", ObstacleKind.BOX, _at(0.0, -0.7, 0.3), (0.6, 0.2, 0.6), none),
            Obstacle("post-1", ObstacleKind.CYLINDER, _at(0.7, -0.4, 0.5), (0.05, 1.0), none),
            Obstacle("post-2", ObstacleKind.CYLINDER, _at(-0.6, -0.3, 0.5), (0.08, 1.0), none),
            Obstacle("post-3", ObstacleKind.CYLINDER, _at(-0.2, 0.8, 1.0), (0.1, 0.3), none),
            Obstacle("ball-1", ObstacleKind.SPHERE, _at(0.4, 0.0, 1.3), (0.1,), none),
            Obstacle("ball-2", ObstacleKind.SPHERE, _at(-0.4, -0.2, 1.2), (0.15,), none),
            Obstacle("part", ObstacleKind.MESH, _at(0.5, -0.5, 1.0), (), none, cube, faces),
        )
    )


@benchmark("clearance")
def bench_clearance(quick: bool) -> BenchResult:
    """Configurations per second of the batched clearance bound against Pinocchio + coal one at a time."""
    arm = get_robot("iiwa14")
    tool = Tool(name="drill", tcp=tcp_from_offset_tilt(0.05, np.radians(20.0), 0.20), collision_radius_m=0.03)
    start = time.perf_counter()
    batch = BatchClearance(arm, tool, bench_cell())
    batch.evaluate(np.zeros((1, 7)))  # the one-thread kernel
    batch.evaluate(np.zeros((PARALLEL_FROM, 7)))  # the threaded one, and numba's thread pool
    compile_seconds = time.perf_counter() - start
    exact = ExactClearance(batch, tool)
    rng = np.random.default_rng(0)
    q = rng.uniform(-1.0, 1.0, (20_000 if quick else 200_000, 7)) * np.asarray(arm.q_max_rad)
    loop = q[: 50 if quick else 5000]
    import numba  # loaded here, not when the benchmarks are listed

    threads = numba.config.NUMBA_NUM_THREADS  # type: ignore[attr-defined]
    rates: dict[str, list[float]] = {"threads": [], "one_thread": [], "loop": []}
    with single_blas_thread():
        batch.evaluate(q[:100])
        with measure() as traced:
            batch.evaluate(q[: q.shape[0] // 10])
        for _ in range(1 if quick else ROUNDS):
            with measure(trace_memory=False) as ours:
                batch.evaluate(q, threads=threads)
            with measure(trace_memory=False) as one:
                batch.evaluate(q, threads=1)
            with measure(trace_memory=False) as base:
                exact.clearance(loop)
            rates["threads"].append(q.shape[0] / ours.seconds)
            rates["one_thread"].append(q.shape[0] / one.seconds)
            rates["loop"].append(loop.shape[0] / base.seconds)
    median = {name: float(np.median(values)) for name, values in rates.items()}
    round_ratios = [ours / base for ours, base in zip(rates["threads"], rates["loop"], strict=True)]
    return BenchResult(
        name="clearance",
        unit="configurations",
        per_second=median["threads"],
        baseline_per_second=median["loop"],
        peak_mib=traced.peak_mib,
        description="iiwa 14 + tool in a 10-primitive cell: smallest signed distance over "
        f"{len(batch.pairs.names)} pairs, compiled bound batched on {threads} numba thread{'s' if threads > 1 else ''} "
        "against pin.computeDistances one at a time on one thread (one_thread_per_second: the bound on one thread); "
        f"medians of {len(rates['loop'])} interleaved round{'s' if len(rates['loop']) > 1 else ''}",
        extra={
            "pairs": len(batch.pairs.names),
            "configurations": int(q.shape[0]),
            "threads": threads,
            "seconds": q.shape[0] / median["threads"],
            "one_thread_per_second": median["one_thread"],
            "one_thread_ratio": median["one_thread"] / median["loop"],
            "round_ratios": round_ratios,
            "round_ratio_median": float(np.median(round_ratios)),
            "compile_seconds": compile_seconds,
        },
    )


@benchmark("run_holes_fixture")
def bench_run_holes_fixture(quick: bool) -> BenchResult:
    """``plan run tasks/holes_fixture.yaml`` end to end against ``tasks/holes.yaml`` (runs per second)."""
    from pipeline.planning.task_plan import plan_task
    from pipeline.record import write_run
    from pipeline.record.assemble import record_of

    tasks = {name: load_task(TASKS / f"{name}.yaml") for name in ("holes", "holes_fixture")}
    if quick:
        import dataclasses

        tasks = {name: dataclasses.replace(task, poses=task.poses[:2]) for name, task in tasks.items()}
    # The compiled kernels are loaded (or compiled) once per process, like a module import: not timed.
    start = time.perf_counter()
    fixture = tasks["holes_fixture"]
    BatchClearance(fixture.robot, fixture.tool, bench_cell()).evaluate(np.zeros((1, 7)))  # type: ignore[arg-type]
    compile_seconds = time.perf_counter() - start
    # Runs of about a second vary by a third from one to the next: a first untimed round loads what
    # each run uses, then interleaved rounds give a median per task.
    timed: dict[str, list[float]] = {name: [] for name in tasks}
    with single_blas_thread(), tempfile.TemporaryDirectory() as folder:
        for round_index in range(1 + _FIXTURE_ROUNDS):
            for name, task in tasks.items():
                with measure(trace_memory=False) as run:
                    write_run(record_of(plan_task(task)), Path(folder) / f"{name}-{round_index}")
                if round_index:
                    timed[name].append(run.seconds)
    seconds = {name: float(np.median(values)) for name, values in timed.items()}
    return BenchResult(
        name="run_holes_fixture",
        unit="runs",
        per_second=1.0 / seconds["holes_fixture"],
        baseline_per_second=1.0 / seconds["holes"],
        peak_mib=0.0,
        description="plan run tasks/holes_fixture.yaml (collision-aware) against tasks/holes.yaml, in process, "
        f"the clearance kernels loaded before, medians of {_FIXTURE_ROUNDS} interleaved rounds after an untimed "
        "one; the goal is a ratio of at least 0.5",
        extra={
            "seconds": seconds["holes_fixture"],
            "holes_seconds": seconds["holes"],
            "round_ratios": [h / f for h, f in zip(timed["holes"], timed["holes_fixture"], strict=True)],
            "compile_seconds": compile_seconds,
        },
    )
