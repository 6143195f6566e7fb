"""The ``plan`` command line: thin typer commands over the pipeline's functions.

Exit codes: 0 success, 2 bad input (task file, option, archive, output location),
3 infeasible plan (the mapping is :mod:`pipeline.cli.errors`); tables are built in
:mod:`pipeline.cli.tables`.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape

from pipeline import __version__
from pipeline.cli.errors import error_console, interrupted, run_signals, user_errors
from pipeline.cli.options import QuietOption, SpeedOption, TaskPath, check_speed, memory_limit_bytes
from pipeline.cli.progress import stage_bars
from pipeline.cli.tables import (
    baselines_table,
    bench_table,
    clearance_line,
    dropped_line,
    front_line,
    front_table,
    landscape_table,
    parse_columns,
    plan_table,
    planar_table,
    robot_lengths_line,
    robot_table,
    seconds_line,
    warning_lines,
)
from pipeline.tasks.task import ObjectiveKind

app = typer.Typer(
    help=("Plan redundancy-resolved paths for 7-DOF arms. Exit codes: 0 success, 2 bad input, 3 infeasible plan."),
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
# Wide tables when the output is a file or a CI log, where rich would assume 80 columns,
# unless COLUMNS says how wide.
console = Console(width=None if sys.stdout.isatty() or os.environ.get("COLUMNS") else 150)


# What ``plan robots`` says the planar seed arm supports.
PLANAR_SUPPORT = (
    "  supports: plan sample (θ × 2 elbow branches: λ_sat and condition number; no joint stiffness is "
    "published), e.g. plan sample examples/planar3.yaml; not plan run, sweep or export, which plan and "
    "record 7-DOF arms (URDF, KUKA status/turn, 7-joint rows)"
)


def _version(value: bool) -> None:
    if value:
        console.print(f"plan {__version__}", highlight=False)
        raise typer.Exit(0)


@app.callback(invoke_without_command=True)
def main(
    context: typer.Context,
    version: Annotated[
        bool, typer.Option("--version", help="Print the version and exit.", callback=_version, is_eager=True)
    ] = False,
) -> None:
    """plan: batch task planning for redundant robot arms."""
    if context.invoked_subcommand is None:
        console.print(context.get_help())
        raise typer.Exit(0)


@app.command()
def robots() -> None:
    """List the robot models with their limits (degrees and N·m)."""
    from pipeline.robots import ROBOTS
    from pipeline.tasks.task import PLANAR_ROBOTS

    for robot in ROBOTS.values():
        console.print(robot_table(robot))
        console.print(robot_lengths_line(robot))
    for planar in PLANAR_ROBOTS.values():
        console.print(planar_table(planar))
        console.print(PLANAR_SUPPORT, highlight=False, soft_wrap=True)


@app.command()
def bench(
    names: Annotated[list[str] | None, typer.Argument(help="Benchmarks to run (default: all).")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object, one entry per benchmark.")] = False,
    quick: Annotated[bool, typer.Option("--quick", help="Small problem sizes, for smoke tests.")] = False,
) -> None:
    """Time the batched pipeline against one-at-a-time baselines in the same process."""
    from pipeline.bench import run_benchmarks

    with user_errors():
        results = run_benchmarks(names, quick)
    if as_json:
        sys.stdout.write(json.dumps({r.name: r.as_json() for r in results}, indent=2) + "\n")
        return
    console.print(bench_table(results))


@app.command()
def sample(task_file: TaskPath, quiet: QuietOption = False) -> None:
    """Sample a task's redundancy and print each pose's landscape before planning."""
    from pipeline.sampling.sampler import sample_task
    from pipeline.tasks.task import load_task

    with user_errors():
        task = load_task(task_file)
        with stage_bars(error_console, quiet) as stages:
            grid = sample_task(task, None if stages is None else stages("sampling"))
    for line in warning_lines(task.warnings):
        error_console.print(line, highlight=False, soft_wrap=True)
    console.print(landscape_table(task, grid))


@app.command()
def run(
    task_file: TaskPath,
    out: Annotated[Path | None, typer.Option(help="Run folder (default outputs/<task>/<UTC timestamp>/).")] = None,
    force: Annotated[bool, typer.Option(help="Replace an existing run folder given with --out.")] = False,
    spawn: Annotated[bool, typer.Option(help="Also stream the recording to a newly spawned rerun viewer.")] = False,
    connect: Annotated[
        str | None, typer.Option(help="Also stream to a running viewer, e.g. rerun+http://127.0.0.1:9876/proxy.")
    ] = None,
    pareto: Annotated[
        ObjectiveKind | None,
        typer.Option(help="Also print the non-dominated plans between the objective and this index."),
    ] = None,
    export: Annotated[
        str | None,
        typer.Option(help="Also write these exports into the run folder: sunrise, ros2, csv (comma-separated)."),
    ] = None,
    speed: SpeedOption = 0.5,
    max_memory_gib: Annotated[
        float | None,
        typer.Option(help="Refuse (exit 2) a run estimated to need more memory (GiB; default: what is available)."),
    ] = None,
    columns: Annotated[
        str | None,
        typer.Option(
            help="Plan table columns, comma-separated: pose, beta, tool_rotation, branch, e1, status, turn, "
            "lambda_sat, saturating_joint, stiffness, deflection, condition_number, clearance, nearest_pair."
        ),
    ] = None,
    quiet: QuietOption = False,
) -> None:
    """Plan a task and write plan.rrd, plan.mcap and summary.json to a new run folder.

    Exit codes: 0 planned, 2 bad input or unwritable output, 3 infeasible.
    """
    from pipeline.planning.task_infeasible import raise_if_infeasible
    from pipeline.planning.task_plan import plan_task, raise_if_collision_blocked, require_serial_arm, trade_off
    from pipeline.record import ViewerSink, write_run
    from pipeline.record.assemble import record_of
    from pipeline.record.export import parse_formats
    from pipeline.tasks.task import load_task

    with run_signals() as published:  # the whole command: a signal after publishing reports the run
        with user_errors():
            exports = parse_formats(export, field="--export") if export is not None else []
            chosen = parse_columns(columns) if columns is not None else None
            check_speed(speed)
            limit = memory_limit_bytes(max_memory_gib)
            task = load_task(task_file)
            require_serial_arm(task)
            with stage_bars(error_console, quiet) as progress:
                planned = plan_task(
                    task, progress, memory_limit_bytes=limit, also_keep=() if pareto is None else (pareto,)
                )
                raise_if_collision_blocked(planned)
                raise_if_infeasible(planned)
                record = record_of(planned)
                seconds, kept = planned.seconds, planned if pareto is not None else None  # the trade-off reads it
                del planned  # so that its grid and path problem are freed before the writers peak in memory
                viewer = ViewerSink(spawn=spawn, connect_url=connect) if spawn or connect else None
                writing = None if progress is None else progress("writing")
                files = write_run(
                    record,
                    out,
                    force=force,
                    viewer=viewer,
                    exports=exports,
                    speed=speed,
                    progress=writing,
                    on_publish=published.append,
                )
        summary = record.typed_summary
        table, dropped = plan_table(summary, console, chosen)
        console.print(table)
        if dropped:
            console.print(dropped_line(dropped, console.width), highlight=False)
        if summary.clearance is not None:
            console.print(clearance_line(summary))
        for line in warning_lines(summary.warnings):
            console.print(line, highlight=False, soft_wrap=True)
        console.print(baselines_table(summary))
        console.print(seconds_line(seconds))
        if pareto is not None and kept is not None:
            front = trade_off(kept, pareto)
            console.print(front_table(front, kept.task.objective.kind, pareto))
            console.print(front_line(front))
        names = ", ".join(["plan.rrd", "plan.mcap", "summary.json", *(path.name for path in files.exports)])
        console.print(f"wrote {escape(str(files.folder))}/ ({escape(names)})", highlight=False, soft_wrap=True)


@app.command()
def replay(
    archive: Annotated[Path, typer.Argument(help="A plan.mcap archive written by plan run.")],
    out: Annotated[Path | None, typer.Option(help="Where to write the recording (.rrd).")] = None,
    spawn: Annotated[bool, typer.Option(help="Stream to a newly spawned rerun viewer.")] = False,
    connect: Annotated[str | None, typer.Option(help="Stream to a running viewer.")] = None,
) -> None:
    """Re-create the rerun recording of a run from its MCAP archive alone (no re-planning)."""
    from pipeline.record import ViewerSink, replay_archive

    with user_errors():
        if out is None and not spawn and connect is None:
            from pipeline.exceptions import InputError

            raise InputError("give --out FILE.rrd, --spawn or --connect", field="--out")
        viewer = ViewerSink(spawn=spawn, connect_url=connect) if spawn or connect else None
        written = replay_archive(archive, out, viewer)
    if written is not None:
        console.print(f"wrote {escape(str(written))}", highlight=False, soft_wrap=True)


@app.command(name="export")
def export_command(
    run_dir: Annotated[Path, typer.Argument(help="A run folder written by plan run (its plan.mcap is read).")],
    format: Annotated[str, typer.Option("--format", help="sunrise, ros2 or csv (comma-separated for several).")],
    out: Annotated[Path | None, typer.Option(help="File to write (one format; default: in the run folder).")] = None,
    speed: SpeedOption = 0.5,
    force: Annotated[bool, typer.Option(help="Replace an existing output file.")] = False,
) -> None:
    """Export a run for the cell from its archive alone: a Sunrise Java file, a ROS 2 MCAP or a CSV table.

    Exit codes: 0 written, 2 bad input (no archive, unknown format or schema version, existing output).
    """
    from pipeline.record.export import export_run, parse_formats

    with user_errors():
        formats = parse_formats(format)
        check_speed(speed)
        written = export_run(run_dir, formats, out=out, speed=speed, force=force)
    for path in written:
        console.print(f"wrote {escape(str(path))}", highlight=False, soft_wrap=True)


@app.command()
def sweep(
    study_file: Annotated[
        Path, typer.Argument(help="Study file (YAML): a base task and the parameters to vary, see docs/sweep.md.")
    ],
    scheduler: Annotated[
        str | None, typer.Option(help="A running Dask scheduler, e.g. tcp://127.0.0.1:8786 (default: a local cluster).")
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(help="Processes of the local cluster (default: one per core; 0: plan in this process)."),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option(
            help="Study folder (default outputs/<study>/<UTC timestamp>/); with --resume, the folder to resume."
        ),
    ] = None,
    resume: Annotated[
        bool, typer.Option(help="Resume the interrupted study in --out, skipping the variants it finished.")
    ] = False,
    columns: Annotated[
        str | None,
        typer.Option(
            help="Results table columns, comma-separated: variant, parameters, status, standard, plan, redundant, "
            "gain, seconds (parameters and plan always shown)."
        ),
    ] = None,
    quiet: QuietOption = False,
) -> None:
    """Plan every variant of a design or placement study; write its table, archive and recording.

    Exit codes: 0 the study ran (a failed variant is a row with its error), 2 bad input or
    unwritable output, 130 interrupted.
    """
    from pipeline.sweep import VariantStatus, load_study
    from pipeline.sweep.execute import check_executor, prepare_folder, run_study
    from pipeline.sweep.terminal import dropped_note, parse_sweep_columns, results_table, variant_reporter

    with user_errors():
        chosen = parse_sweep_columns(columns) if columns is not None else None
        study = load_study(study_file)
        check_executor(scheduler, workers)
        folder = prepare_folder(study, out=out, resume=resume)
        if not quiet:
            console.print(
                f"study {study.name}: {study.variant_count} variants in {folder}/", highlight=False, soft_wrap=True
            )
        try:
            with stage_bars(error_console, quiet) as stages:
                bar = None if stages is None else stages("variants")
                progress = variant_reporter(console, quiet, bar, study.variant_count)
                done = run_study(study, folder, scheduler=scheduler, workers=workers, progress=progress)
        except KeyboardInterrupt:
            raise interrupted(f"interrupted: resume with plan sweep {study_file} --resume --out {folder}") from None
    if not quiet:
        table, dropped = results_table(done, console.width, chosen)
        console.print(table)
        if dropped:
            console.print(dropped_note(dropped, console.width), highlight=False)
    failed = sum(1 for r in done.results if r.status in (VariantStatus.FAILED, VariantStatus.LOST))
    console.print(
        f"wrote {done.folder}/ (results.parquet, results.csv, study.mcap, study.rrd); "
        f"{done.resumed} variants from the journal, {failed} failed"
        + (f"; {done.rejected} journal rows failed their checksum and were planned again" if done.rejected else ""),
        highlight=False,
        soft_wrap=True,
    )
