"""The ``plan`` command line: thin typer commands over the pipeline's functions.

Exit codes: 0 success, 2 bad input (task file, option, archive, output location),
3 infeasible plan.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from pipeline import __version__
from pipeline.exceptions import PlanError

app = typer.Typer(
    help=(
        "Plan redundancy-resolved paths for 7-DOF arms. Exit codes: 0 success, "
        "2 bad input, 3 infeasible plan."
    ),
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
console = Console()
error_console = Console(stderr=True)


@contextmanager
def _user_errors() -> Iterator[None]:
    """Turn the project's exceptions into a one-paragraph message and exit code."""
    try:
        yield
    except PlanError as error:
        error_console.print(f"[bold red]error:[/] {error}", highlight=False, soft_wrap=True)
        raise typer.Exit(error.exit_code) from None


@app.callback()
def main(
    version: Annotated[bool, typer.Option("--version", help="Print the version and exit.")] = False,
) -> None:
    """plan: batch task planning for redundant robot arms."""
    if version:
        console.print(__version__)
        raise typer.Exit(0)


@app.command()
def robots() -> None:
    """List the robot models with their limits (degrees and N·m)."""
    from pipeline.robots import ROBOTS

    for robot in ROBOTS.values():
        table = Table(title=f"{robot.name}: {robot.title}")
        for column in ("joint", "range (deg)", "velocity (deg/s)", "torque (N·m)", "stiffness (N·m/rad)"):
            table.add_column(column, justify="right")
        stiffness = robot.joint_stiffness_nm_per_rad
        for i in range(robot.n_joints):
            table.add_row(
                f"A{i + 1}",
                f"±{math.degrees(robot.q_max_rad[i]):.0f}",
                f"{math.degrees(robot.qd_max_rad_s[i]):.0f}",
                f"{robot.tau_max_nm[i]:.0f}",
                "—" if stiffness is None else f"{stiffness[i]:.3g}",
            )
        console.print(table)
        console.print(
            f"  lengths base–shoulder {robot.d_bs:.3f} m, shoulder–elbow {robot.d_se:.3f} m, "
            f"elbow–wrist {robot.d_ew:.3f} m, wrist–flange {robot.d_wf:.3f} m; "
            f"mass sets: {', '.join(m.name for m in robot.mass_sets)}"
        )


@app.command()
def bench(
    names: Annotated[list[str] | None, typer.Argument(help="Benchmarks to run (default: all).")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object, one entry per benchmark.")] = False,
    quick: Annotated[bool, typer.Option("--quick", help="Small problem sizes, for smoke tests.")] = False,
) -> None:
    """Time the batched pipeline against one-at-a-time baselines in the same process."""
    from pipeline.bench import run_benchmarks

    with _user_errors():
        results = run_benchmarks(names, quick)
    if as_json:
        sys.stdout.write(json.dumps({r.name: r.as_json() for r in results}, indent=2) + "\n")
        return
    table = Table(title="plan bench")
    for column in ("benchmark", "unit", "per second", "baseline per second", "ratio", "peak MiB", "notes"):
        table.add_column(column)
    for r in results:
        notes = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.extra.items())
        table.add_row(
            r.name, r.unit, f"{r.per_second:,.0f}", f"{r.baseline_per_second:,.0f}",
            f"{r.ratio:,.1f}×", f"{r.peak_mib:,.1f}", notes,
        )
    console.print(table)


