"""End-to-end benchmarks at the sizes users run: ``run_holes_fine`` and ``run_long``.

- ``run_holes_fine``: ``tasks/holes.yaml`` at 1° β × 5° tool rotation (13 poses × 72 ×
  360 × 8 branch states), load to files;
- ``run_long``: a 10,000-pose contact raster at 1 mm spacing (E1 every 2°, 8 branches,
  the worst condition number minimised at one E1, as ``tasks/contact.yaml``), load to files.

Each run goes through ``plan run``'s stages in a child process, so that its peak
resident memory (``peak_rss_mib``, also given as ``peak_mib``: the child's ``VmHWM``)
is the run's alone. The
baseline, as for ``run_holes``, is the same run with the sampler called one state at a
time: the child times that loop on a few hundred states and extrapolates it over the
grid, planning and writing counted as measured.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pipeline.bench import BenchResult, benchmark
from pipeline.bench.path_tasks import path_task

HOLES = Path(__file__).resolve().parents[2] / "tasks" / "holes.yaml"
_LOOP_STATES = 300


def _replace(text: str, old: str, new: str) -> str:
    if old not in text:
        raise ValueError(f"{HOLES} no longer contains {old!r}: update the fine-grid benchmark")
    return text.replace(old, new)


def fine_holes_task(folder: Path, quick: bool) -> Path:
    """``tasks/holes.yaml`` at 1° β × 5° tool rotation (quick: its first 2 holes at 2° × 10°) in ``folder``."""
    text = HOLES.read_text()
    text = _replace(text, "  step_deg: 5\n", "  step_deg: 2\n" if quick else "  step_deg: 1\n")
    text = _replace(
        text, "max_deg: 165, step_deg: 15}", "max_deg: 170, step_deg: 10}" if quick else "max_deg: 175, step_deg: 5}"
    )
    if quick:
        text = _replace(text, "count: 13}", "count: 2}")
    path = folder / "holes_fine.yaml"
    path.write_text(text)
    return path


def long_contact_task(folder: Path, quick: bool) -> Path:
    """The 10,000-pose contact raster (quick: 20 poses) in ``folder``."""
    poses = 20 if quick else 10_000
    return path_task(folder, "contact", poses, parameterisation="e1", step_deg=2.0,
                     objective="condition_number", mode="constant-e1")  # fmt: skip


def resident_peak_mib() -> float:
    """This process's peak resident memory (MiB) since it started its program.

    ``VmHWM`` of ``/proc/self/status``: unlike a child's ``ru_maxrss`` seen by its parent,
    it does not count the parent's memory at the fork. ``ru_maxrss`` where there is no /proc.
    """
    status = Path("/proc/self/status")
    if status.exists():
        for line in status.read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024  # kB
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def measured_cli(argv: list[str]) -> None:
    """In a child process: run the ``plan`` command line with ``argv``, then print its exit code and
    peak resident memory as one JSON line."""
    from pipeline.cli.app import app

    code = 0
    try:
        app(argv, standalone_mode=False)
    except SystemExit as exit_:
        code = int(exit_.code or 0)
    print(json.dumps({"exit_code": code, "peak_rss_mib": resident_peak_mib()}))


def child(argv: list[str]) -> None:
    """In the child process: run ``plan run`` on ``argv[0]`` into ``argv[1]`` and time the loop
    sampler on ``argv[2]`` states; print the figures as one JSON object."""
    from pipeline.bench.sampling import _loop_seconds_per_state
    from pipeline.kinematics.branches import N_BRANCHES
    from pipeline.planning.task_plan import plan_task
    from pipeline.record import write_run
    from pipeline.record.assemble import record_of
    from pipeline.tasks.task import load_task

    start = time.perf_counter()
    task = load_task(argv[0])
    planned = plan_task(task)
    planned_at = time.perf_counter()
    stages, shape, status = planned.seconds, planned.grid.shape, str(planned.plan.status)
    record = record_of(planned)
    recorded_at = time.perf_counter()
    del planned  # as plan run does: the grid and the path problem are not held while writing
    write_run(record, Path(argv[1]))
    seconds = time.perf_counter() - start
    per_state = _loop_seconds_per_state(task, int(argv[2]))
    states = math.prod(shape) // N_BRANCHES
    figures = {
        "seconds": seconds,
        **{f"{k}_seconds": v for k, v in stages.items()},
        "writing_seconds": seconds - (planned_at - start),  # record_of and write_run
        "record_seconds": recorded_at - planned_at,  # record_of: the summary and heat maps from the plan
        "files_seconds": seconds - (recorded_at - start),  # write_run: summary.json, plan.mcap, plan.rrd
        "baseline_seconds": seconds - stages["sampling"] + states * per_state,
        "grid_shape": list(shape),
        "status": status,
        "peak_rss_mib": resident_peak_mib(),
    }
    print(json.dumps(figures))


def _run_child(task_file: Path, out: Path, loop_states: int) -> tuple[dict[str, Any], float]:
    """The child's figures and its peak resident memory (MiB, as the child measured it)."""
    code = "import sys; from pipeline.bench.runs import child; child(sys.argv[1:])"
    process = subprocess.Popen(
        [sys.executable, "-c", code, str(task_file), str(out), str(loop_states)],
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"},
    )
    output, _ = process.communicate()
    if process.returncode != 0:
        raise RuntimeError(f"the benchmark run of {task_file} failed with exit {process.returncode}")
    figures = json.loads(output.strip().splitlines()[-1])
    return figures, float(figures.pop("peak_rss_mib"))


def _bench_run(name: str, description: str, write_task: Callable[[Path, bool], Path], quick: bool) -> BenchResult:
    """Write the task with ``write_task(folder, quick)``, run it in a child process, and report it."""
    with tempfile.TemporaryDirectory() as folder:
        task_file = write_task(Path(folder), quick)
        figures, rss = _run_child(task_file, Path(folder) / "run", 30 if quick else _LOOP_STATES)
    return BenchResult(
        name=name,
        unit="runs",
        per_second=1.0 / figures["seconds"],
        baseline_per_second=1.0 / figures["baseline_seconds"],
        peak_mib=rss,  # the child's whole resident memory, not only traced buffers
        description=description,
        extra={**figures, "peak_rss_mib": rss},
    )


@benchmark("run_holes_fine")
def bench_run_holes_fine(quick: bool) -> BenchResult:
    """``plan run`` of tasks/holes.yaml at 1° β × 5° tool rotation, load to files, in a child process."""
    description = (
        "plan run tasks/holes.yaml at 1° β and 5° tool rotation, load to files, against the same run with "
        "the sampler called one state at a time (extrapolated)"
    )
    return _bench_run("run_holes_fine", description, fine_holes_task, quick)


@benchmark("run_long")
def bench_run_long(quick: bool) -> BenchResult:
    """``plan run`` of a 10,000-pose contact raster (E1 every 2°), load to files, in a child process."""
    description = (
        "plan run of a 10,000-pose contact raster at 1 mm (E1 every 2°, 8 branches), load to files, against "
        "the same run with the sampler called one state at a time (extrapolated)"
    )
    return _bench_run("run_long", description, long_contact_task, quick)
