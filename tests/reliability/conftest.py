"""Shared pieces of the reliability tests: a small fast task, the ``plan`` command run
in-process (typer's runner) or as a subprocess, and checks of a run folder."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from collections.abc import Callable, Mapping
from pathlib import Path

import pytest
from typer.testing import CliRunner, Result

from pipeline.cli.app import app
from pipeline.exceptions import InputError
from pipeline.record import json_codec, read_archive
from pipeline.record.output_dir import MARKER_NAME
from pipeline.record.summary import normalised_summary
from pipeline.record.writer import MCAP_NAME, RRD_NAME, SUMMARY_NAME

PLAN = Path(sys.executable).with_name("plan")  # the console script of this environment
RUN_FILES = frozenset({MCAP_NAME, RRD_NAME, SUMMARY_NAME, MARKER_NAME})
RRD_MAGIC = b"RRF2"

# Two poses (a drill pose with three tool rotations, a contact pose), β every 30°:
# sampling and planning take about 20 ms, so a `plan run` is dominated by start-up.
SMALL_TASK = """\
name: small
robot: iiwa14
tool:
  name: probe
  mass_kg: 0.5
  tcp: {position_m: [0.0, 0.0, 0.1], quaternion_wxyz: [1.0, 0.0, 0.0, 0.0]}
redundancy:
  parameterisation: swivel
  step_deg: 30
  tool_rotation: {min_deg: -90, max_deg: 90, step_deg: 90}
objective:
  maximise: lambda_sat
limits:
  max_parameter_step_deg: 60
  max_joint_step_deg: 60
poses:
  - name: p1
    position_m: [0.5, 0.0, 0.4]
    quaternion_wxyz: [0.0, 1.0, 0.0, 0.0]
    kind: drill
    wrench: {force_n: [0.0, 0.0, -40.0], frame: base}
  - name: p2
    position_m: [0.5, 0.1, 0.4]
    quaternion_wxyz: [0.0, 1.0, 0.0, 0.0]
    kind: contact
    wrench: {force_n: [0.0, 0.0, -40.0], frame: base}
"""


@pytest.fixture(scope="session")
def small_task(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """:data:`SMALL_TASK` written to a file."""
    path = tmp_path_factory.mktemp("tasks") / "small.yaml"
    path.write_text(SMALL_TASK)
    return path


@pytest.fixture(scope="module")
def good(tmp_path_factory: pytest.TempPathFactory, small_task: Path) -> Path:
    """The plan.mcap of a run of the small task (one per test module)."""
    folder = tmp_path_factory.mktemp("good") / "run"
    result = invoke(["run", str(small_task), "--out", str(folder), "--quiet"])
    assert result.exit_code == 0, result.stderr
    return folder / "plan.mcap"


def invoke(args: list[str]) -> Result:
    """``plan ARGS`` in this process through typer's test runner (stdout and stderr apart)."""
    return CliRunner().invoke(app, args)


def run_plan(
    args: list[str], *, cwd: Path | None = None, env: Mapping[str, str] | None = None, timeout: float = 120.0
) -> subprocess.CompletedProcess[str]:
    """``plan ARGS`` as a subprocess of the console script; ``env`` adds to the environment."""
    return subprocess.run(
        [str(PLAN), *args], cwd=cwd, env={**os.environ, **(env or {})}, capture_output=True, text=True,
        timeout=timeout, check=False,
    )  # fmt: skip


def start_plan(args: list[str], *, cwd: Path | None = None) -> subprocess.Popen[str]:
    """``plan ARGS`` started as a subprocess: stdout discarded, stderr piped (text)."""
    return subprocess.Popen([str(PLAN), *args], cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def clean_error(exit_code: int, stderr: str, expected_code: int = 2) -> list[str]:
    """What is wrong with a failed command's exit code and message (empty when sound):
    the code must be ``expected_code`` and stderr one ``error:`` paragraph, no traceback."""
    problems = []
    if exit_code != expected_code:
        problems.append(f"exit code {exit_code}, expected {expected_code}")
    if not stderr.startswith("error: "):
        problems.append("stderr does not start with 'error: '")
    if "Traceback" in stderr or "\n\n" in stderr.strip():
        problems.append("stderr is not one paragraph without a traceback")
    return problems + ([f"stderr was: {stderr!r}"] if problems else [])


def complete_run_problems(folder: Path) -> list[str]:
    """What is wrong with the run folder ``folder`` (empty when it holds one complete run):
    exactly the three files, ``summary.json`` strict JSON fitting its model, the archive
    readable by :func:`~pipeline.record.read_archive` with the same pose rows, and a
    rerun recording with its magic bytes."""
    names = {p.name for p in folder.iterdir()}
    if names != RUN_FILES:
        return [f"{folder} holds {sorted(names)}, not {sorted(RUN_FILES)}"]
    problems = []
    try:
        summary = normalised_summary(json_codec.decode((folder / SUMMARY_NAME).read_bytes()))
    except ValueError as error:
        return [f"summary.json is not a valid summary: {error}"]
    try:
        archived = read_archive(folder / MCAP_NAME)
    except InputError as error:
        return [f"plan.mcap does not read: {error}"]
    if normalised_summary(archived.summary)["poses"] != summary["poses"]:
        problems.append("plan.mcap and summary.json disagree on the pose rows")
    if (folder / RRD_NAME).read_bytes()[:4] != RRD_MAGIC:
        problems.append("plan.rrd does not start with the rerun magic bytes")
    return problems


def digests(folder: Path) -> dict[str, str]:
    """SHA-256 of every file below ``folder`` by relative path (byte-for-byte identity)."""
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


@pytest.fixture(scope="session")
def earlier_run(tmp_path_factory: pytest.TempPathFactory, small_task: Path) -> Callable[[Path], Path]:
    """Copies a complete run of :data:`SMALL_TASK` (made once, through the CLI in this
    process) into ``<outputs>/earlier``; returns the copy's folder."""
    source = tmp_path_factory.mktemp("earlier") / "run"
    result = invoke(["run", str(small_task), "--out", str(source), "--quiet"])
    if result.exit_code != 0:
        raise RuntimeError(f"the small task did not plan: {result.stderr}")

    def copy(outputs: Path) -> Path:
        target = outputs / "earlier"
        target.mkdir(parents=True)
        for path in source.iterdir():
            (target / path.name).write_bytes(path.read_bytes())
        return target

    return copy
