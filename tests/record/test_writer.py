"""write_run: the three files of a run appear together in their folder, or not at all."""

from __future__ import annotations

import json
from datetime import UTC, datetime
from pathlib import Path

import pytest

from pipeline.exceptions import OutputError
from pipeline.record import writer
from pipeline.record.json_codec import canonical_bytes
from pipeline.record.mcap_archive import read_plan_poses, write_archive
from pipeline.record.run_record import RunRecord
from pipeline.record.summary import summary_bytes, write_ready_summary
from pipeline.record.writer import write_run

pytestmark = pytest.mark.filterwarnings("error")


def test_a_run_writes_three_files_in_its_timestamped_folder(record: RunRecord, tmp_path: Path) -> None:
    moment = datetime(2025, 6, 1, 12, 0, 0, 5, tzinfo=UTC)
    files = write_run(record, outputs_root=tmp_path, now=moment)
    assert files.folder == tmp_path / "drill_plate_A" / "20250601T120000.000005Z"
    assert sorted(p.name for p in files.folder.iterdir()) == [".plan-run", "plan.mcap", "plan.rrd", "summary.json"]
    assert sorted(p.name for p in files.folder.parent.iterdir()) == [files.folder.name]
    assert files.summary.read_bytes() == summary_bytes(record.summary)
    assert read_plan_poses(files.mcap) == json.loads(files.summary.read_text())["poses"]


def test_the_same_plan_twice_gives_identical_summary_and_archive(record: RunRecord, tmp_path: Path) -> None:
    first = write_run(record, tmp_path / "one")
    second = write_run(record, tmp_path / "two")
    assert first.summary.read_bytes() == second.summary.read_bytes()
    assert first.mcap.read_bytes() == second.mcap.read_bytes()


def test_the_files_written_from_one_row_table_equal_those_written_alone(record: RunRecord, tmp_path: Path) -> None:
    # summary.json and /plan/poses share the pose rows' texts in write_run; alone, each writes its own
    files = write_run(record, tmp_path / "run")
    assert files.summary.read_bytes() == canonical_bytes(record.json_summary, indent=2)
    assert files.summary.read_bytes() == write_ready_summary(tmp_path / "alone.json", record).read_bytes()
    assert files.mcap.read_bytes() == write_archive(tmp_path / "alone.mcap", record).read_bytes()


def test_an_existing_out_folder_is_refused_unless_forced(record: RunRecord, tmp_path: Path) -> None:
    out = tmp_path / "run"
    write_run(record, out)
    before = (out / "plan.mcap").read_bytes()
    with pytest.raises(OutputError, match=r"run already exists"):
        write_run(record, out)
    assert (out / "plan.mcap").read_bytes() == before
    write_run(record, out, force=True)
    assert sorted(p.name for p in out.iterdir()) == [".plan-run", "plan.mcap", "plan.rrd", "summary.json"]


def test_a_failure_while_recording_leaves_no_trace(
    record: RunRecord, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    earlier = write_run(record, tmp_path / "earlier")

    def broken(*args: object, **kwargs: object) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(writer, "write_recording", broken)
    with pytest.raises(OutputError, match=r"cannot write .*/later: No space left on device"):
        write_run(record, tmp_path / "later")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["earlier"]
    assert sorted(p.name for p in earlier.folder.iterdir()) == [".plan-run", "plan.mcap", "plan.rrd", "summary.json"]


def test_an_unwritable_out_folder_is_an_output_error(record: RunRecord, tmp_path: Path) -> None:
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match=r"file is a file, not a folder"):
        write_run(record, tmp_path / "file" / "run")
