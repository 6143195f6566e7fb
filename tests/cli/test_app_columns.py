"""The plan table at 80 and 100 columns, --columns, --version, planar listing and sample headers."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from ..tasks.task_texts import PRESS

ROOT = Path(__file__).resolve().parents[2]
PLAN = [sys.executable, "-c", "from pipeline.cli.app import app; app()"]


def plan(*args: str, columns: int = 150) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "COLUMNS": str(columns)}
    return subprocess.run([*PLAN, *args], capture_output=True, text=True, env=env, cwd=ROOT, timeout=300)


@pytest.fixture(scope="module")
def press(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("press") / "press.yaml"
    path.write_text(PRESS)
    return path


def table_lines(out: str, title: str) -> list[str]:
    lines = out.splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip() == title)
    end = next(i for i in range(start, len(lines)) if lines[i].startswith("└"))
    return lines[start + 1 : end + 1]


@pytest.mark.parametrize(("width", "left_out"), [(80, "turn, status, e1"), (100, "turn")])
def test_the_plan_table_fits_without_cutting_names_or_numbers(press: Path, width: int, left_out: str) -> None:
    result = plan("run", str(press), "--out", str(press.parent / f"run{width}"), "--quiet", columns=width)
    assert result.returncode == 0, result.stderr
    table = table_lines(result.stdout, "plan")
    assert all(len(line) <= width for line in table)
    assert "…" not in result.stdout
    body = [line for line in table if line.startswith("│")]
    assert [line.split("│")[1].strip() for line in body] == ["press-1", "press-2", "press-3"]
    assert all("e+04" in line for line in body)  # the stiffness numbers are whole
    assert "tool rot." not in result.stdout  # a straight drill samples no tool rotation
    assert f"{width} columns: left out {left_out} (dropped in the order turn, status, e1," in result.stdout
    # the standard baseline says why it has no value
    gap = r"[\s│]+"  # the reason wraps inside its cell
    assert re.search(gap.join(["β = 0°", "leaves", "the", "joint", "limits", "at", "press-"]), result.stdout)
    assert "why no value" in result.stdout and "per_pose_continuous_best" in result.stdout


def test_columns_chooses_the_plan_columns(press: Path) -> None:
    result = plan("run", str(press), "--out", str(press.parent / "chosen"), "-q", "--columns", "lambda_sat,beta")
    assert result.returncode == 0, result.stderr
    header = table_lines(result.stdout, "plan")[1:3]
    assert "pose" in header[1] and "λ_sat" in header[1] and "β" in header[0] and "branch" not in header[1]
    bad = plan("run", str(press), "--columns", "lamda_sat")
    assert bad.returncode == 2
    assert "field '--columns': unknown column 'lamda_sat'; valid: pose, beta," in bad.stderr


def test_version_robots_and_planar_sample_header() -> None:
    version = plan("--version")
    assert version.returncode == 0 and version.stdout.startswith("plan ")
    robots = plan("robots", columns=100)
    assert robots.returncode == 0 and "planar3: planar 3-DOF arm" in robots.stdout
    support = " ".join(robots.stdout.split())  # undo the terminal's wrapping
    assert "supports: plan sample (θ × 2 elbow branches" in support and "not plan run, sweep or export" in support
    refused = plan("run", "examples/planar3.yaml", "--out", "/nonexistent/planar", columns=100)
    assert refused.returncode == 2
    message = " ".join(refused.stderr.split())
    assert "plan sample shows its landscape (e.g. plan sample examples/planar3.yaml)" in message
    assert not list((ROOT / "tasks").glob("planar*.yaml"))  # every task in tasks/ runs with plan run
    sample = plan("sample", "examples/planar3.yaml", "-q", columns=100)
    assert sample.returncode == 0, sample.stderr
    assert "planar3: 1 poses × 360 pointing angles θ × 2 branches" in sample.stdout
    assert "none values" not in sample.stdout


def test_sample_prints_unit_warnings_on_stderr(tmp_path: Path) -> None:
    path = tmp_path / "tilted.yaml"
    text = PRESS.replace("approach: [0, 0, -1]", "euler_deg: {convention: XYZ, angles: [3.1416, 0, 0]}")
    path.write_text(text)
    result = plan("sample", str(path), "-q", columns=100)
    assert result.returncode == 0, result.stderr
    assert "warning (degrees_look_like_radians):" in result.stderr
    assert "3.1416 rad = 180.0°" in result.stderr


def test_the_sample_table_keeps_pose_names_and_numbers_whole_at_80_columns() -> None:
    result = plan("sample", "tasks/holes.yaml", "-q", columns=80)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert all(len(line) <= 80 for line in lines)
    names = [line.split("│")[1].strip() for line in lines if line.startswith("│ hole-")]
    assert names == [f"hole-{k:02d}" for k in range(1, 14)]
    assert re.search(r"\d\.\d+e\+04 …", result.stdout) and "e+…" not in result.stdout
