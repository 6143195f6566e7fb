"""The same task gives byte-identical ``/plan/poses`` messages: repeated in one process,
in separate processes, and with one or two BLAS threads.

The task varies β and the tool rotation along five drill poses, so the plan goes
through sampling, the DP and the convex refinement. ``OPENBLAS_NUM_THREADS`` is set
per subprocess; ``OPENBLAS_CORETYPE``, if the environment sets it, is left alone.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from mcap.reader import make_reader

from pipeline.record import read_plan_poses

from ..sweep.conftest import SMALL_TASK
from ..tasks.task_texts import edit
from .conftest import PLAN, invoke

# The sweep tests' three-hole task (6 tool rotations) as five holes 0.05 m apart, β every 10°.
TASK = edit(
    "  step_deg: 30\n",
    "  step_deg: 10\n",
    edit("pitch_m: [0.0, 0.1, 0.0], count: 3", "pitch_m: [0.0, 0.05, 0.0], count: 5", SMALL_TASK),
)


def pose_messages(archive: Path) -> list[bytes]:
    """The raw bytes of the ``/plan/poses`` messages, in sequence order."""
    with open(archive, "rb") as stream:
        found = [(m.sequence, m.data) for _, _, m in make_reader(stream).iter_messages(topics=["/plan/poses"])]
    return [data for _, data in sorted(found)]


@pytest.fixture(scope="module")
def task(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """:data:`TASK` written to a file."""
    path = tmp_path_factory.mktemp("determinism") / "determinism.yaml"
    path.write_text(TASK)
    return path


@pytest.fixture(scope="module")
def in_process(task: Path, tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    """The archives of two runs in this process."""
    out = []
    for run in range(2):
        folder = tmp_path_factory.mktemp("in-process") / f"run-{run}"
        result = invoke(["run", str(task), "--out", str(folder), "--quiet"])
        assert result.exit_code == 0, result.stderr
        out.append(folder / "plan.mcap")
    return out


@pytest.fixture(scope="module")
def subprocesses(task: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[bytes]]:
    """The pose messages of four concurrent ``plan run`` processes: two with the
    environment as it is, and one each with 1 and 2 OpenBLAS threads."""
    folder = tmp_path_factory.mktemp("processes")
    settings = {
        "default-a": {},
        "default-b": {},
        "blas-1": {"OPENBLAS_NUM_THREADS": "1"},
        "blas-2": {"OPENBLAS_NUM_THREADS": "2"},
    }
    running = {
        name: subprocess.Popen(
            [str(PLAN), "run", str(task), "--out", str(folder / name), "--quiet"],
            env={**os.environ, **extra},
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        for name, extra in settings.items()
    }
    for name, process in running.items():
        _, stderr = process.communicate(timeout=300)
        assert process.returncode == 0, f"{name}: {stderr}"
    return {name: pose_messages(folder / name / "plan.mcap") for name in settings}


def test_repeated_runs_in_one_process_are_byte_identical(in_process: list[Path]) -> None:
    first, second = (pose_messages(archive) for archive in in_process)
    assert len(first) == 5
    assert first == second


def test_separate_processes_are_byte_identical(in_process: list[Path], subprocesses: dict[str, list[bytes]]) -> None:
    assert subprocesses["default-a"] == subprocesses["default-b"] == pose_messages(in_process[0])


def test_one_and_two_blas_threads_are_byte_identical(subprocesses: dict[str, list[bytes]]) -> None:
    assert subprocesses["blas-1"] == subprocesses["blas-2"] == subprocesses["default-a"]


@pytest.mark.parametrize("threads", [1, 2])
def test_the_thread_setting_reaches_openblas(threads: int) -> None:
    probe = "import json, numpy, threadpoolctl; print(json.dumps(threadpoolctl.threadpool_info()))"
    env = {**os.environ, "OPENBLAS_NUM_THREADS": str(threads)}
    info = json.loads(
        subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True).stdout
    )
    blas = [entry for entry in info if entry["internal_api"] == "openblas"]
    assert blas and all(entry["num_threads"] == threads for entry in blas)


def test_the_raw_messages_are_the_archive_pose_rows(in_process: list[Path]) -> None:
    rows = read_plan_poses(in_process[0])
    assert [json.loads(data) for data in pose_messages(in_process[0])] == rows
    assert len({row["name"] for row in rows}) == 5
