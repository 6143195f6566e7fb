"""``plan replay`` on hostile archives exits 2 with a message naming the problem.

Truncated, corrupted, re-schemaed, doctored and foreign files all go through the
command itself (typer's runner in this process, and the real console script for a
few), never reaching a traceback.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ..record.archive_edit import MessageEdit, rewrite
from .conftest import RRD_MAGIC, clean_error, invoke, run_plan

SEED = 31


def _replay(archive: Path, out: Path) -> tuple[int, str]:
    result = invoke(["replay", str(archive), "--out", str(out)])
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    return result.exit_code, result.stderr


def _fails_cleanly(archive: Path, out: Path, pattern: str) -> str:
    code, stderr = _replay(archive, out)
    assert clean_error(code, stderr) == []
    assert stderr.startswith(f"error: {archive}"), stderr  # the message names the archive first
    assert pattern in stderr, stderr
    assert not out.exists()
    return stderr


def test_the_good_archive_replays(good: Path, tmp_path: Path) -> None:
    out = tmp_path / "again.rrd"
    code, stderr = _replay(good, out)
    assert code == 0, stderr
    assert out.read_bytes()[:4] == RRD_MAGIC


def test_truncated_archives_exit_2(good: Path, tmp_path: Path) -> None:
    data = good.read_bytes()
    for cut in sorted({0, 1, 7, 8, 9, 64, len(data) // 3, len(data) // 2, len(data) - 9, len(data) - 1}):
        archive = tmp_path / f"cut-{cut}.mcap"
        archive.write_bytes(data[:cut])
        _fails_cleanly(archive, tmp_path / "out.rrd", "MCAP")


def test_corrupted_archives_exit_2(good: Path, tmp_path: Path) -> None:
    data = good.read_bytes()
    rng = np.random.default_rng(SEED)
    offsets = sorted({*rng.integers(0, len(data), 24).tolist(), 0, 4, 20, len(data) - 4})
    for offset in offsets:
        corrupted = bytearray(data)
        corrupted[offset] ^= int(rng.integers(1, 256))
        archive = tmp_path / f"flip-{offset}.mcap"
        archive.write_bytes(bytes(corrupted))
        code, stderr = _replay(archive, tmp_path / "out.rrd")
        assert clean_error(code, stderr) == [], offset
        assert stderr.startswith(f"error: {archive}"), stderr


def _drop_field(field: str) -> MessageEdit:
    def edit(topic: str, sequence: int, message: dict[str, Any]) -> dict[str, Any]:
        if topic == "/plan/poses" and sequence == 1:
            message.pop(field)
        return message

    return edit


def _text_for_q(topic: str, sequence: int, message: dict[str, Any]) -> dict[str, Any]:
    if topic == "/robot/joint_states" and sequence == 0:
        message["position"] = ["a"] * 7
    return message


@pytest.mark.parametrize(
    ("changes", "pattern"),
    [
        ({"schema_names": {"/plan/poses": "pipeline.Other"}}, "channel /plan/poses has schema 'pipeline.Other'"),
        ({"drop_topics": ("/tf",)}, "missing channel /tf"),
        ({"metadata": {"schema_version": "99"}}, "archive schema_version 99 is newer than"),
        ({"metadata": {"schema_version": "one"}}, "metadata schema_version 'one' is not a whole number"),
        ({"metadata": {"pose_count": "5"}}, "channel /plan/poses has 2 messages (sequences [0, 1]); expected 5"),
        ({"edit": _drop_field("q_rad")}, "channel /plan/poses message 1 does not match schema 'pipeline.PoseRow'"),
        ({"edit": _text_for_q}, "channel /robot/joint_states message 0 does not match schema"),
        ({"edit": lambda t, s, m: None if t == "/plan/poses" and s == 0 else m}, "channel /plan/poses has 1 messages"),
    ],
)
def test_wrong_schema_and_doctored_archives_exit_2(
    good: Path, tmp_path: Path, changes: dict[str, Any], pattern: str
) -> None:
    archive = rewrite(good, tmp_path / "doctored.mcap", **changes)
    _fails_cleanly(archive, tmp_path / "out.rrd", pattern)


def test_files_that_are_not_archives_exit_2(tmp_path: Path, small_task: Path) -> None:
    out = tmp_path / "out.rrd"
    _fails_cleanly(small_task, out, "not a valid MCAP file")
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    _fails_cleanly(empty, out, "MCAP")
    _fails_cleanly(tmp_path / "missing.mcap", out, "cannot read the archive: No such file or directory")
    folder = tmp_path / "folder.mcap"
    folder.mkdir()
    _fails_cleanly(folder, out, "the archive is a folder, not a regular file")


def test_an_unwritable_recording_and_a_missing_out_exit_2(good: Path, tmp_path: Path) -> None:
    blocker = tmp_path / "notes.txt"
    blocker.write_text("x")
    code, stderr = _replay(good, blocker / "plan.rrd")
    assert clean_error(code, stderr) == []
    assert f"{blocker} is a file, not a folder" in stderr
    result = invoke(["replay", str(good)])
    assert clean_error(result.exit_code, result.stderr) == []
    assert "give --out FILE.rrd, --spawn or --connect" in result.stderr


def test_the_real_command_on_hostile_archives(good: Path, tmp_path: Path) -> None:
    data = good.read_bytes()
    truncated = tmp_path / "truncated.mcap"
    truncated.write_bytes(data[: len(data) // 2])
    doctored = rewrite(good, tmp_path / "doctored.mcap", schema_names={"/tf": "foxglove.Nonsense"})
    for archive, pattern in ((truncated, "truncated or corrupted MCAP archive"), (doctored, "channel /tf has schema")):
        result = run_plan(["replay", str(archive), "--out", str(tmp_path / "out.rrd")])
        assert clean_error(result.returncode, result.stderr) == []
        assert pattern in result.stderr
