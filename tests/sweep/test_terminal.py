"""The sweep's terminal output: the per-variant callback and the fitted results table."""

from __future__ import annotations

import dataclasses
import io
from types import SimpleNamespace
from typing import cast

import pytest
from rich.console import Console

from pipeline.exceptions import InputError
from pipeline.sweep.execute import StudyRun
from pipeline.sweep.outcome import VariantResult, VariantStatus
from pipeline.sweep.terminal import DROP_ORDER, parse_sweep_columns, results_table, variant_reporter

NAN = float("nan")


def failed(label: str = "offset 0.05") -> VariantResult:
    return VariantResult(
        index=0, key="k", label=label, parameters={}, status=VariantStatus.FAILED, error="boom", seconds=0.1,
        objective_index="lambda_sat", standard_feasible=False, plan_feasible=False, standard_worst_lambda_sat=NAN,
        standard_worst_stiffness_n_per_m=NAN, standard_worst_condition_number=NAN, plan_worst_lambda_sat=NAN,
        plan_worst_stiffness_n_per_m=NAN, plan_worst_condition_number=NAN, redundant_worst=NAN, gain_percent=NAN,
        standard_values=(), plan_values=(), redundant_values=(),
    )  # fmt: skip


def test_the_reporter_prints_a_line_and_moves_the_bar() -> None:
    out = io.StringIO()
    moves: list[tuple[int, int]] = []
    report = variant_reporter(Console(file=out, width=100), False, lambda d, t: moves.append((d, t)), 3)
    assert report is not None and moves == [(0, 3)]
    report(failed(), 1, 3)
    assert "[1/3] offset 0.05: failed — boom" in out.getvalue() and moves == [(0, 3), (1, 3)]
    assert variant_reporter(Console(file=out), True, None, 3) is None


def test_columns_keep_the_parameters_and_the_plan() -> None:
    assert parse_sweep_columns("gain, status") == ["parameters", "status", "plan", "gain"]
    assert set(DROP_ORDER).isdisjoint({"parameters", "plan"})
    with pytest.raises(InputError, match=r"field '--columns': no column given"):
        parse_sweep_columns(" , ")


def _run(environment: object, clearance_m: float) -> StudyRun:
    """A finished one-variant study whose base task has (or has not) a cell."""
    row = dataclasses.replace(failed(), status=VariantStatus.PLANNED, error=None, plan_worst_clearance_m=clearance_m)
    study = SimpleNamespace(name="s", axes=(), task=SimpleNamespace(environment=environment))
    return cast(StudyRun, SimpleNamespace(study=study, results=(row,)))


def test_the_clearance_column_shows_for_a_study_with_a_cell_only() -> None:
    table, dropped = results_table(_run(object(), 0.0123), 200)
    headers = [" ".join(str(c.header).split()) for c in table.columns]
    assert "clearance (mm)" in headers and not dropped
    cells = list(table.columns[headers.index("clearance (mm)")].cells)
    assert cells == ["12.3"]
    table, _ = results_table(_run(None, NAN), 200)
    assert all("clearance" not in str(c.header) for c in table.columns)
    assert "clearance" in parse_sweep_columns("clearance")
