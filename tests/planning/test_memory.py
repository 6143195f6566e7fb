"""The memory estimate of a run, the check that refuses a run that would not fit, and
the estimate against the peak resident memory that ``plan run`` really reaches."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pipeline.bench.path_tasks import path_task
from pipeline.cli.app import app
from pipeline.planning.memory import GIB, MIB, RunTooLargeError, check_run_memory, estimate_run_memory
from pipeline.tasks.task import load_task

TASKS = Path(__file__).resolve().parents[2] / "tasks"
runner = CliRunner()


def test_the_estimate_counts_the_grid_and_the_window_of_holes() -> None:
    estimate = estimate_run_memory(load_task(TASKS / "holes.yaml"))
    # 13 holes × 24 tool rotations (15°) × 72 β (5°) × 8 branches; the window spans ±15° of β (7 values)
    # and ±30° of tool rotation (5 values)
    assert (estimate.poses, estimate.tool_rotations, estimate.parameters) == (13, 24, 72)
    assert estimate.states == 13 * 24 * 72 * 8
    assert estimate.window_edges == 7 * 5


def test_a_run_over_the_limit_is_refused_naming_the_settings_that_reduce_it() -> None:
    task = load_task(TASKS / "holes.yaml")
    with pytest.raises(RunTooLargeError, match=r"about \d+\.\d GiB of memory .* 179,712 states\), but 0\.1 GiB") as err:
        check_run_memory(task, limit_bytes=GIB // 10)
    message = str(err.value)
    assert "redundancy.step_deg 10 (now 5)" in message
    assert "redundancy.tool_rotation.step_deg 30 (now 15)" in message
    assert err.value.file == str(TASKS / "holes.yaml") and err.value.field == "redundancy.step_deg"
    line = (TASKS / "holes.yaml").read_text().splitlines().index("  step_deg: 5") + 1
    assert err.value.line == line and message.startswith(
        f"{TASKS / 'holes.yaml'}:{line}, field 'redundancy.step_deg': "
    )
    assert check_run_memory(task, limit_bytes=64 * GIB).states == 179_712


def test_plan_run_exits_2_before_sampling_a_run_that_does_not_fit(tmp_path: Path) -> None:
    out = tmp_path / "run"
    result = runner.invoke(
        app, ["run", str(TASKS / "holes.yaml"), "--out", str(out), "--quiet", "--max-memory-gib", "0.1"]
    )
    assert result.exit_code == 2, result.output
    assert "GiB of memory" in result.output and "redundancy.step_deg" in result.output
    assert "Traceback" not in result.output
    assert not out.exists()


def test_a_10000_pose_drilling_path_at_a_tenth_of_a_degree_is_refused_on_this_machine(tmp_path: Path) -> None:
    # 10,000 poses × 12 tool rotations × 3,600 β values × 8 branches: about 3.5 billion states,
    # far more than a 24 GiB machine holds
    task_file = path_task(tmp_path, "drill", 10_000, step_deg=0.1, rotation_step_deg=30.0)
    states = estimate_run_memory(load_task(task_file)).states
    assert states > 10_000 * 3_600 * 8
    result = runner.invoke(app, ["run", str(task_file), "--out", str(tmp_path / "run"), "--quiet"])
    assert result.exit_code == 2, result.output
    assert f"{states:,} states" in result.output.replace("\n", " ")


def test_a_bad_memory_limit_is_an_input_error(tmp_path: Path) -> None:
    result = runner.invoke(
        app, ["run", str(TASKS / "holes.yaml"), "--out", str(tmp_path / "r"), "--max-memory-gib", "-1"]
    )
    assert result.exit_code == 2
    assert "--max-memory-gib" in result.output


def _peak_rss_mib(task_file: Path, out: Path) -> float:
    """Peak resident memory (MiB) of ``plan run`` on ``task_file``, measured in its own process."""
    code = "import sys; from pipeline.bench.runs import measured_cli; measured_cli(sys.argv[1:])"
    argv = ["run", str(task_file), "--out", str(out), "--quiet"]
    result = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, check=True)
    figures = json.loads(result.stdout.strip().splitlines()[-1])
    assert figures["exit_code"] == 0, result.stdout
    return float(figures["peak_rss_mib"])


def _check_estimate(task_file: Path, out: Path) -> float:
    """The peak (MiB) of ``plan run`` on ``task_file``, checked against the estimate."""
    measured = _peak_rss_mib(task_file, out)
    estimated = estimate_run_memory(load_task(task_file)).total_bytes / MIB
    # never below the real peak, and not so far above it that a run that fits is refused
    assert measured <= estimated <= 2.0 * measured + 200, (measured, estimated)
    return measured


def test_the_estimate_bounds_the_peak_memory_of_a_1000_pose_path(tmp_path: Path) -> None:
    # λ_sat varying: the objective with an unbounded stand-in, held once with a bit per state
    _check_estimate(path_task(tmp_path, "contact", 1000, parameterisation="e1", step_deg=2.0), tmp_path / "run")


@pytest.mark.slow
@pytest.mark.parametrize(
    ("kind", "parameterisation", "objective", "mode"),
    [
        ("contact", "e1", "lambda_sat", "varying"),
        ("contact", "e1", "condition_number", "constant-e1"),
        ("mill", "swivel", "stiffness", "varying"),
    ],
)
def test_a_10000_pose_path_peaks_below_1_gib(
    tmp_path: Path, kind: str, parameterisation: str, objective: str, mode: str
) -> None:
    # 14.4 million states (E1 or β every 2°, 8 branches); measured 926, 892 and 919 MiB
    task_file = path_task(
        tmp_path, kind, 10_000, parameterisation=parameterisation, step_deg=2.0, objective=objective, mode=mode
    )
    assert _check_estimate(task_file, tmp_path / "run") <= 1024


@pytest.mark.slow
@pytest.mark.parametrize(
    ("kind", "poses", "parameterisation", "step_deg"),
    [("contact", 1000, "e1", 1.0), ("mill", 1000, "swivel", 1.0), ("drill", 13, "swivel", 1.0)],
)
def test_the_estimate_bounds_the_peak_memory_of_long_runs(
    tmp_path: Path, kind: str, poses: int, parameterisation: str, step_deg: float
) -> None:
    task_file = path_task(tmp_path, kind, poses, parameterisation=parameterisation, step_deg=step_deg)
    _check_estimate(task_file, tmp_path / "run")


@pytest.mark.slow
def test_the_estimate_bounds_the_peak_memory_of_a_3000_pose_condition_number_path(tmp_path: Path) -> None:
    # the objective's values held once (in the path problem), the heat map a view of them
    task_file = path_task(
        tmp_path, "contact", 3000, parameterisation="e1", step_deg=2.0, objective="condition_number", mode="constant-e1"
    )
    _check_estimate(task_file, tmp_path / "run")
