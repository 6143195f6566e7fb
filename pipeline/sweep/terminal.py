"""What ``plan sweep`` shows on the terminal: a line per finished variant and the results table.

The bar itself is drawn by the command line (:func:`pipeline.cli.progress.stage_bars`,
as for ``plan run``); :func:`variant_reporter` turns it into the executor's callback.
The results table is fitted to the terminal's width: columns are dropped in
:data:`DROP_ORDER` until no name or number is cut, and never the variant's parameters
or the plan's worst value.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from rich.console import Console
from rich.table import Table
from rich.text import Text

from pipeline.exceptions import InputError
from pipeline.planning.progress import Progress as BarCallback
from pipeline.sweep.execute import Progress as ProgressCallback
from pipeline.sweep.execute import StudyRun
from pipeline.sweep.outcome import VariantResult, VariantStatus
from pipeline.sweep.study import ParameterValue
from pipeline.table_fit import dropped_note as table_dropped_note
from pipeline.table_fit import fit_columns

_STATUS_STYLE = {
    VariantStatus.PLANNED: "green",
    VariantStatus.INFEASIBLE: "yellow",
    VariantStatus.FAILED: "red",
    VariantStatus.LOST: "red",
}
_MAX_ERROR_CHARS = 160


def _number(value: float) -> str:
    if math.isnan(value):
        return "—"
    return "∞" if math.isinf(value) else f"{value:.4g}"


def variant_line(result: VariantResult, done: int, total: int) -> str:
    """One line per finished variant: its parameters, status and worst values."""
    head = f"[{done}/{total}] {result.label}: [{_STATUS_STYLE[result.status]}]{result.status.value}[/]"
    if result.status in (VariantStatus.FAILED, VariantStatus.LOST):
        return f"{head} — {(result.error or '')[:_MAX_ERROR_CHARS]}"
    return (
        f"{head}, worst {result.objective_index} standard {_number(result.standard_worst)}, "
        f"plan {_number(result.plan_worst)}, redundant {_number(result.redundant_worst)} ({result.seconds:.1f} s)"
    )


def variant_reporter(console: Console, quiet: bool, bar: BarCallback | None, total: int) -> ProgressCallback | None:
    """The executor's callback: :func:`variant_line` per variant on ``console`` and
    ``bar(done, total)`` (the ``variants`` bar, ``None`` when no bar is drawn, set to
    0 of ``total`` at once); ``None`` when ``quiet``."""
    if quiet:
        return None
    if bar is not None:
        bar(0, total)

    def report(result: VariantResult, done: int, total: int) -> None:
        console.print(variant_line(result, done, total), highlight=False, soft_wrap=True)
        if bar is not None:
            bar(done, total)

    return report


def _parameter(value: ParameterValue) -> str:
    return f"{value:g}" if isinstance(value, float) else str(list(value) if isinstance(value, tuple) else value)


# The table's columns besides the parameters: key (for --columns) -> header and cell text of a row.
SWEEP_COLUMNS: dict[str, tuple[str, Callable[[VariantResult], str]]] = {
    "variant": ("variant", lambda r: str(r.index)),
    "status": ("status", lambda r: f"[{_STATUS_STYLE[r.status]}]{r.status.value}[/]"),
    "standard": ("standard", lambda r: _number(r.standard_worst)),
    "plan": ("plan", lambda r: _number(r.plan_worst)),
    "redundant": ("redundant", lambda r: _number(r.redundant_worst)),
    "gain": ("gain %", lambda r: _number(r.gain_percent)),
    "clearance": ("clearance\n(mm)", lambda r: _number(r.plan_worst_clearance_m * 1000)),
    "seconds": ("s", lambda r: "—" if math.isnan(r.seconds) else f"{r.seconds:.1f}"),
}
# Wider than the terminal: columns are dropped in this order (least important first);
# the parameters and the plan's worst value are always kept.
DROP_ORDER = ("seconds", "variant", "redundant", "standard", "clearance", "gain", "status")
_KEPT = ("parameters", "plan")
_ALL = ("variant", "parameters", *(key for key in SWEEP_COLUMNS if key != "variant"))


def parse_sweep_columns(text: str) -> list[str]:
    """The column keys of ``plan sweep --columns`` (comma-separated); the parameters and
    the plan's worst value are always shown."""
    valid = list(_ALL)
    keys = [k.strip() for k in text.split(",") if k.strip()]
    unknown = [k for k in keys if k not in valid]
    if unknown or not keys:
        problem = f"unknown column {unknown[0]!r}" if unknown else "no column given"
        raise InputError(f"{problem}; valid: {', '.join(valid)}", field="--columns")
    chosen = set(keys) | set(_KEPT)
    return [k for k in valid if k in chosen]


def _table_of(run: StudyRun, keys: list[str]) -> tuple[Table, int]:
    """The table with ``keys`` (``parameters``: a column per axis) and the narrowest width it fits uncut."""
    results = run.results
    index = results[0].objective_index if results else ""
    table = Table(title=f"{run.study.name}: {len(results)} variants, worst {index}")
    columns: list[tuple[str, list[str]]] = []
    for key in keys:
        if key == "parameters":
            columns += [(axis.name, [_parameter(r.parameters[axis.name]) for r in results]) for axis in run.study.axes]
        else:
            header, cell = SWEEP_COLUMNS[key]
            columns.append((header, [cell(r) for r in results]))
    narrowest = 1
    for header, cells in columns:
        width = max([len(line) for line in header.splitlines()] + [Text.from_markup(c).cell_len for c in cells])
        narrowest += width + 3  # one space of padding each side and a rule
        table.add_column(header, justify="right", no_wrap=True, min_width=width)
    for row in zip(*(cells for _, cells in columns), strict=True):
        table.add_row(*row)
    return table, narrowest


def results_table(run: StudyRun, width: int, columns: list[str] | None = None) -> tuple[Table, list[str]]:
    """The study table (worst values of the objective index) fitted to ``width``
    characters, and the columns dropped.

    ``columns`` (from :func:`parse_sweep_columns`) defaults to all (the clearance only
    when the study's task models its cell); columns are dropped in :data:`DROP_ORDER`
    until no name or number is cut."""
    cell = run.study.task.environment is not None
    keys = list(columns) if columns is not None else [k for k in _ALL if cell or k != "clearance"]
    return fit_columns(lambda kept: _table_of(run, kept), keys, DROP_ORDER, width)


def dropped_note(dropped: list[str], width: int) -> str:
    """The note under a fitted results table naming the columns left out."""
    return table_dropped_note(dropped, width, DROP_ORDER)
