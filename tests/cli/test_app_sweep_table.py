"""The ``plan sweep`` results table at 80 and 100 columns, and ``--columns``."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pipeline.cli.app import app
from tests.sweep.conftest import write_files

PLAN = [sys.executable, "-c", "from pipeline.cli.app import app; app()"]


@pytest.fixture(scope="module")
def study_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The small study planned once (6 variants, 2 out of reach); resumed runs reprint its table."""
    folder = tmp_path_factory.mktemp("sweep-table")
    study = write_files(folder)
    out = folder / "run"
    result = CliRunner().invoke(app, ["sweep", str(study), "--workers", "0", "--out", str(out), "--quiet"])
    assert result.exit_code == 0, result.output
    return study, out


def resumed(study_run: tuple[Path, Path], columns: int, *options: str) -> subprocess.CompletedProcess[str]:
    study, out = study_run
    env = {**os.environ, "COLUMNS": str(columns)}
    command = [*PLAN, "sweep", str(study), "--workers", "0", "--out", str(out), "--resume", *options]
    return subprocess.run(command, capture_output=True, text=True, env=env, timeout=300, check=False)


def table_lines(out: str) -> list[str]:
    lines = out.splitlines()
    start = next(i for i, line in enumerate(lines) if "small-study: 6 variants, worst lambda_sat" in line)
    end = next(i for i in range(start, len(lines)) if lines[i].startswith("└"))
    return lines[start + 1 : end + 1]


@pytest.mark.parametrize(("width", "left_out"), [(80, "seconds, variant"), (100, None)])
def test_the_results_table_fits_without_cutting_names_or_numbers(
    study_run: tuple[Path, Path], width: int, left_out: str | None
) -> None:
    result = resumed(study_run, width)
    assert result.returncode == 0, result.stderr
    table = table_lines(result.stdout)
    assert all(len(line) <= width for line in table)
    assert "…" not in "\n".join(table)
    header = " ".join(table[:3])
    for name in ("tool.offset_m", "base.x_m", "status", "standard", "plan", "redundant", "gain %"):
        assert name in header
    body = [[cell.strip() for cell in line.split("│")[1:-1]] for line in table if line.startswith("│")]
    parameters = [[o, x] for o in ("0", "0.1") for x in ("-0.05", "0.05", "2")]
    if left_out:
        assert [row[:2] for row in body] == parameters
    else:
        assert [row[:3] for row in body] == [[str(i), *p] for i, p in enumerate(parameters)]
    assert [row.count("—") for row in body] == [0, 0, 4, 0, 0, 4]  # failed rows: no value, whole dashes
    if left_out:
        assert f"{width} columns: left out {left_out} (dropped in the order seconds, variant," in result.stdout
    else:
        assert "left out" not in result.stdout and " s " in table[1] + table[2]


def test_columns_chooses_the_results_columns(study_run: tuple[Path, Path]) -> None:
    result = resumed(study_run, 100, "--columns", "gain,status")
    assert result.returncode == 0, result.stderr
    header = " ".join(table_lines(result.stdout)[:3])
    assert "tool.offset_m" in header and "plan" in header and "gain %" in header and "status" in header
    assert "standard" not in header and "redundant" not in header and "variant" not in header
    bad = resumed(study_run, 100, "--columns", "gian")
    assert bad.returncode == 2
    assert "field '--columns': unknown column 'gian'; valid: variant, parameters, status," in bad.stderr
