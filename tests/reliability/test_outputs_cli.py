"""Unwritable output locations and competing writers through ``plan run``.

The tests run as root, which ignores permission bits, so unwritable places are made
with the file system's structure instead: a path below a regular file, a file where
the run folder should be, a read-only pseudo file system, a name too long.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

import pytest

from .conftest import (
    clean_error,
    complete_run_problems,
    digests,
    invoke,
    run_plan,
    start_plan,
)


def _leftovers(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith("."))


def test_a_path_below_a_regular_file_is_exit_2(tmp_path: Path, small_task: Path) -> None:
    blocker = tmp_path / "notes.txt"
    blocker.write_text("not a folder\n")
    result = invoke(["run", str(small_task), "--out", str(blocker / "run"), "--quiet"])
    assert clean_error(result.exit_code, result.stderr) == []
    assert f"cannot write {blocker / 'run'}: {blocker} is a file, not a folder" in result.stderr
    assert blocker.read_text() == "not a folder\n"


def test_a_file_where_the_run_folder_should_be_is_exit_2(tmp_path: Path, small_task: Path) -> None:
    blocker = tmp_path / "run"
    blocker.write_text("keep me\n")
    result = invoke(["run", str(small_task), "--out", str(blocker), "--quiet"])
    assert clean_error(result.exit_code, result.stderr) == []
    assert f"{blocker} exists and is not a folder; --force replaces only an earlier run folder" in result.stderr
    assert blocker.read_text() == "keep me\n" and _leftovers(tmp_path) == []


def test_force_over_a_regular_file_refuses_and_keeps_the_file(tmp_path: Path, small_task: Path) -> None:
    blocker = tmp_path / "run"
    blocker.write_text("keep me\n")
    result = invoke(["run", str(small_task), "--out", str(blocker), "--force", "--quiet"])
    assert "exists and is not a folder" in result.stderr
    assert clean_error(result.exit_code, result.stderr) == []
    assert blocker.is_file() and blocker.read_text() == "keep me\n" and _leftovers(tmp_path) == []


@pytest.mark.skipif(not Path("/sys/kernel").is_dir(), reason="needs Linux sysfs, read-only even for root")
def test_a_read_only_file_system_is_exit_2(small_task: Path) -> None:
    target = Path("/sys/kernel/plan-reliability-run")
    result = invoke(["run", str(small_task), "--out", str(target), "--quiet"])
    assert clean_error(result.exit_code, result.stderr) == []
    assert f"cannot write {target}:" in result.stderr
    assert not target.exists()


def test_a_name_too_long_is_exit_2(tmp_path: Path, small_task: Path) -> None:
    target = tmp_path / ("n" * 300)  # NAME_MAX is 255 bytes on Linux file systems
    result = invoke(["run", str(small_task), "--out", str(target), "--quiet"])
    assert clean_error(result.exit_code, result.stderr) == []
    assert "File name too long" in result.stderr


def test_the_real_command_prints_one_paragraph_and_no_traceback(tmp_path: Path, small_task: Path) -> None:
    result = run_plan(["run", str(small_task), "--out", "/dev/null/run", "--quiet"])
    assert clean_error(result.returncode, result.stderr) == []
    assert result.stderr == "error: cannot write /dev/null/run: /dev/null is a file, not a folder\n"


def test_a_held_lock_refuses_the_run_with_exit_2(tmp_path: Path, small_task: Path) -> None:
    target = tmp_path / "run"
    lock = os.open(tmp_path / ".run.lock", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)  # as a writer of the same folder does
        result = invoke(["run", str(small_task), "--out", str(target), "--quiet"])
    finally:
        os.close(lock)
    assert clean_error(result.exit_code, result.stderr) == []
    assert f"{target} is being written by another process" in result.stderr
    assert not target.exists()


def test_markup_in_user_text_is_printed_verbatim(tmp_path: Path, small_task: Path) -> None:
    task = tmp_path / "markup.yaml"
    task.write_text(small_task.read_text().replace("name: small\n", 'name: small\n"[bold]x[/] [/]": 1\n'))
    result = invoke(["run", str(task), "--quiet"])
    assert clean_error(result.exit_code, result.stderr) == []
    assert "unknown key '[bold]x[/] [/]'" in result.stderr
    target = tmp_path / ("odd[/]name-" + "x" * 90)  # longer than the 80-column terminal: printed on one line
    result = invoke(["run", str(small_task), "--out", str(target), "--quiet"])
    assert result.exit_code == 0, result.exception
    assert f"wrote {target}/" in result.stdout and complete_run_problems(target) == []


@pytest.mark.parametrize("round_", range(2))
def test_two_writers_of_one_folder_one_completes_one_refuses(tmp_path: Path, small_task: Path, round_: int) -> None:
    target = tmp_path / "shared"
    args = ["run", str(small_task), "--out", str(target), "--quiet"]
    writers = [start_plan(args), start_plan(args)]
    errors = [writer.communicate(timeout=120)[1] for writer in writers]
    codes = [writer.returncode for writer in writers]
    assert sorted(codes) == [0, 2], errors
    loser = errors[codes.index(2)]
    assert clean_error(2, loser) == []
    # It met the winner's lock, or (starting later) the winner's finished folder.
    assert "is being written by another process" in loser or "already exists" in loser
    assert complete_run_problems(target) == []
    assert _leftovers(tmp_path) == []
    before = digests(target)
    refused = run_plan(args)  # a third writer after both: the folder exists
    assert clean_error(refused.returncode, refused.stderr) == []
    assert digests(target) == before
