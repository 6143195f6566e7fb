"""Run folders: atomic publication, no overwrite without force, locking, unwritable places."""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pytest

from pipeline.exceptions import OutputError
from pipeline.record import output_dir
from pipeline.record.output_dir import (
    MARKER_NAME,
    atomic_write_bytes,
    default_run_dir,
    folder_name,
    run_directory,
)


def _visible(folder: Path) -> list[str]:
    """The entries of ``folder`` but the run marker (checked on its own where it matters)."""
    return sorted(entry.name for entry in folder.iterdir() if entry.name != MARKER_NAME)


def test_default_run_dir_is_task_then_utc_timestamp() -> None:
    moment = datetime(2025, 1, 2, 3, 4, 5, 678901, tzinfo=UTC)
    assert default_run_dir("drill plate/A", Path("outputs"), moment) == Path(
        "outputs/drill_plate_A/20250102T030405.678901Z"
    )
    assert folder_name("../..") == "task"
    assert folder_name("milling-01.v2") == "milling-01.v2"


def test_a_run_appears_only_when_complete(tmp_path: Path) -> None:
    final = tmp_path / "task" / "run"
    with run_directory(final) as staging:
        (staging / "a.txt").write_text("a")
        assert not final.exists()
        assert staging.parent == final.parent and staging.name.startswith(".run.tmp-")
    assert _visible(final) == ["a.txt"]
    assert json.loads((final / MARKER_NAME).read_text()) == {"files": {"a.txt": 1}, "kind": "plan run folder"}
    assert _visible(final.parent) == ["run"]  # no staging folder, no lock file left


def test_failure_mid_write_leaves_nothing_and_earlier_runs_untouched(tmp_path: Path) -> None:
    earlier = tmp_path / "run1"
    with run_directory(earlier) as staging:
        (staging / "summary.json").write_text("{}")
    with pytest.raises(RuntimeError, match="planner crashed"), run_directory(tmp_path / "run2") as staging:
        (staging / "summary.json").write_text("{")
        raise RuntimeError("planner crashed")
    assert _visible(tmp_path) == ["run1"]
    assert (earlier / "summary.json").read_text() == "{}"


def test_an_existing_run_is_kept_unless_forced(tmp_path: Path) -> None:
    final = tmp_path / "run"
    with run_directory(final) as staging:
        (staging / "old.txt").write_text("old")
    with (
        pytest.raises(OutputError, match="already exists; choose another folder or pass --force"),
        run_directory(final),
    ):
        pass
    assert _visible(final) == ["old.txt"]
    with run_directory(final, force=True) as staging:
        (staging / "new.txt").write_text("new")
    assert _visible(final) == ["new.txt"]
    assert _visible(tmp_path) == ["run"]


def test_a_second_writer_of_the_same_folder_is_refused(tmp_path: Path) -> None:
    final = tmp_path / "run"
    with run_directory(final) as staging:
        (staging / "a.txt").write_text("first")
        refused = r"run is being written by another process \(lock .*\.run\.lock is held\)"
        with pytest.raises(OutputError, match=refused), run_directory(final):
            pass
    assert (final / "a.txt").read_text() == "first"


def _holder(final: Path, marker: Path, seconds: float) -> subprocess.Popen[bytes]:
    code = textwrap.dedent(
        f"""
        import time
        from pathlib import Path
        from pipeline.record.output_dir import run_directory
        with run_directory(Path({str(final)!r})) as staging:
            (staging / "part.txt").write_text("half")
            Path({str(marker)!r}).write_text("in")
            time.sleep({seconds})
        """
    )
    return subprocess.Popen([sys.executable, "-c", code], cwd=Path(__file__).parents[2])


def _wait_for(marker: Path) -> None:
    deadline = time.monotonic() + 30.0
    while not marker.exists():
        if time.monotonic() > deadline:
            raise TimeoutError(f"{marker} never appeared")
        time.sleep(0.02)


def test_another_process_holding_the_lock_refuses_us(tmp_path: Path) -> None:
    final, marker = tmp_path / "run", tmp_path / "marker"
    holder = _holder(final, marker, 30.0)
    try:
        _wait_for(marker)
        with pytest.raises(OutputError, match="being written by another process"), run_directory(final):
            pass
    finally:
        holder.kill()
        holder.wait()


def test_sigkill_mid_write_leaves_nothing_and_the_next_run_cleans_up(tmp_path: Path) -> None:
    final, marker = tmp_path / "run", tmp_path / "marker"
    holder = _holder(final, marker, 30.0)
    _wait_for(marker)
    os.kill(holder.pid, signal.SIGKILL)
    holder.wait()
    marker.unlink()
    leftovers = _visible(tmp_path)
    assert "run" not in leftovers
    assert any(name.startswith(".run.tmp-") for name in leftovers)
    with run_directory(tmp_path / "other") as staging:
        (staging / "b.txt").write_text("b")
    assert _visible(tmp_path) == ["other"]  # the killed run's staging folder and lock are gone
    with run_directory(final) as staging:
        (staging / "c.txt").write_text("c")
    assert _visible(final) == ["c.txt"]


def test_a_set_aside_run_whose_replacement_never_arrived_is_restored(tmp_path: Path) -> None:
    (tmp_path / ".run.old-0123abcd").mkdir()
    (tmp_path / ".run.old-0123abcd" / "kept.txt").write_text("kept")
    with run_directory(tmp_path / "other"):
        pass
    assert _visible(tmp_path) == ["other", "run"]
    assert (tmp_path / "run" / "kept.txt").read_text() == "kept"


def test_a_file_where_a_folder_should_be_is_an_output_error(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with (
        pytest.raises(OutputError, match=r"cannot write .*/file/run: .*/file is a file, not a folder"),
        run_directory(blocker / "run"),
    ):
        pass
    with (
        pytest.raises(OutputError, match=r"cannot write /dev/null/x/run: /dev/null is a file, not a folder"),
        run_directory(Path("/dev/null/x/run")),
    ):
        pass
    with pytest.raises(OutputError, match=r"cannot write .*file/summary.json"):
        atomic_write_bytes(blocker / "summary.json", b"{}")


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores permission bits")
def test_a_read_only_folder_is_an_output_error(tmp_path: Path) -> None:
    tmp_path.chmod(0o500)
    try:
        with pytest.raises(OutputError, match="Permission denied"), run_directory(tmp_path / "run"):
            pass
    finally:
        tmp_path.chmod(0o700)


def test_a_full_disk_is_an_output_error_and_leaves_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def full(fd: int) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    final = tmp_path / "run"
    monkeypatch.setattr(output_dir.os, "fsync", full)
    with (
        pytest.raises(OutputError, match=r"cannot write .*run.*No space left on device"),
        run_directory(final) as staging,
    ):
        atomic_write_bytes(staging / "summary.json", b"{}")
    monkeypatch.undo()
    assert _visible(tmp_path) == []


def test_atomic_write_replaces_and_leaves_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "summary.json"
    atomic_write_bytes(target, b"one")
    atomic_write_bytes(target, b"two")
    assert target.read_bytes() == b"two"
    assert _visible(tmp_path) == ["summary.json"]


def test_a_signal_just_after_the_staging_folder_is_made_leaves_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """SIGTERM handled the moment the staging folder exists (the CLI's handler raises SystemExit
    there): the folder and the lock are gone, nothing is published."""
    real = Path.mkdir

    def mkdir_then_signal(self: Path, *args: Any, **kwargs: Any) -> None:
        real(self, *args, **kwargs)
        if ".tmp-" in self.name:
            raise SystemExit(143)

    monkeypatch.setattr(Path, "mkdir", mkdir_then_signal)
    with pytest.raises(SystemExit), run_directory(tmp_path / "run"):
        pass
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_a_signal_another_thread_takes_while_publishing_waits_for_the_publish(tmp_path: Path) -> None:
    """SIGTERM sent to the process while the run is published, with a second thread running (which
    the kernel may hand a process-directed signal to): the handler runs only once the run is
    complete at its place."""
    import threading

    received: list[int] = []

    def handler(number: int, _frame: object) -> None:
        received.append(number)
        raise SystemExit(143)

    seen_at_publish: list[bool] = []

    def publish(final: Path) -> None:
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.05)  # a handler that could run would run here
        seen_at_publish.append((final / "a").exists())

    stop = threading.Event()
    worker = threading.Thread(target=stop.wait)
    previous = signal.signal(signal.SIGTERM, handler)
    worker.start()
    try:
        with pytest.raises(SystemExit), run_directory(tmp_path / "run", on_publish=publish) as staging:
            (staging / "a").write_text("x")
    finally:
        stop.set()
        worker.join()
        signal.signal(signal.SIGTERM, previous)
    assert seen_at_publish == [True]
    assert received == [signal.SIGTERM]
    assert (tmp_path / "run" / "a").read_text() == "x"
    assert _visible(tmp_path) == ["run"]
