"""Progress bars: one per stage on a terminal's stderr, none when quiet or not a terminal."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

from rich.console import Console

from pipeline.cli.progress import shows_progress, stage_bars
from pipeline.planning.task_plan import plan_task
from pipeline.tasks.task import load_task

TASKS = Path(__file__).resolve().parents[2] / "tasks"


def _terminal() -> tuple[Console, io.StringIO]:
    buffer = io.StringIO()
    return Console(file=buffer, force_terminal=True, width=100), buffer


def test_every_stage_of_a_run_gets_a_bar() -> None:
    console, _ = _terminal()
    seen: list[str] = []
    with stage_bars(console, quiet=False) as stages:
        assert stages is not None

        def recording(name: str):  # type: ignore[no-untyped-def]
            seen.append(name)
            return stages(name)

        plan_task(load_task(TASKS / "milling.yaml"), recording, refine=True)
    assert any(name.startswith("standard: ") for name in seen)
    for name in (
        "sampling",
        "best constant: columns",
        "plan: bottleneck pass",
        "plan: least-motion pass",
        "refinement",
    ):
        assert name in seen


def test_quiet_or_not_a_terminal_draws_nothing() -> None:
    console, buffer = _terminal()
    with stage_bars(console, quiet=True) as stages:
        assert stages is None
    assert not shows_progress(Console(file=io.StringIO()), quiet=False)
    assert buffer.getvalue() == ""


def test_plan_run_with_stderr_to_a_file_writes_no_bar(tmp_path: Path) -> None:
    result = subprocess.run(
        [str(Path(sys.executable).parent / "plan"), "run", str(TASKS / "milling.yaml"), "--out", str(tmp_path / "run")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""


def test_sweep_draws_the_stage_bar_on_stderr_and_its_lines_on_stdout() -> None:
    from pipeline.sweep.outcome import VariantResult, VariantStatus
    from pipeline.sweep.terminal import variant_reporter

    nan = float("nan")
    result = VariantResult(
        index=0, key="k", label="offset 0.05", parameters={}, status=VariantStatus.FAILED, error="boom", seconds=0.1,
        objective_index="lambda_sat", standard_feasible=False, plan_feasible=False, standard_worst_lambda_sat=nan,
        standard_worst_stiffness_n_per_m=nan, standard_worst_condition_number=nan, plan_worst_lambda_sat=nan,
        plan_worst_stiffness_n_per_m=nan, plan_worst_condition_number=nan, redundant_worst=nan, gain_percent=nan,
        standard_values=(), plan_values=(), redundant_values=(),
    )  # fmt: skip
    stdout = io.StringIO()
    lines = Console(file=stdout, width=100)
    bars, stderr = _terminal()
    with stage_bars(bars, quiet=False) as stages:
        assert stages is not None
        progress = variant_reporter(lines, False, stages("variants"), 1)
        assert progress is not None
        progress(result, 1, 1)
    assert "[1/1] offset 0.05: failed — boom" in stdout.getvalue()
    assert "variants" in stderr.getvalue() and "offset 0.05" not in stderr.getvalue()
    with stage_bars(bars, quiet=True) as quiet:
        assert quiet is None


def test_plan_sweep_with_stderr_to_a_file_writes_no_bar(tmp_path: Path) -> None:
    from tests.sweep.conftest import SMALL_STUDY, write_files

    study = write_files(tmp_path, SMALL_STUDY.replace("[-0.05, 0.05, 2.0]", "[2.0]"))  # two quick failures
    command = [str(Path(sys.executable).parent / "plan"), "sweep", str(study), "--workers", "0"]
    result = subprocess.run([*command, "--out", str(tmp_path / "run")], capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr
    assert result.stderr == "" and "[2/2] offset_m=0.1 x_m=2: failed" in result.stdout
