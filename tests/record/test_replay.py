"""Replay: the archive alone re-creates the recording, entity for entity and value for value."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.exceptions import InputError, OutputError
from pipeline.record.mcap_archive import write_archive
from pipeline.record.replay import replay_archive
from pipeline.record.rerun_recording import write_recording
from pipeline.record.run_record import RunRecord

from .conftest import build_record
from .rrd_content import entity_rows

pytestmark = pytest.mark.filterwarnings("error")


@pytest.mark.parametrize("with_heatmap", [True, False])
def test_replay_re_creates_the_same_recording(tmp_path: Path, with_heatmap: bool) -> None:
    record = build_record(seed=21, with_heatmap=with_heatmap)
    direct = write_recording(record, tmp_path / "direct.rrd")
    archive = write_archive(tmp_path / "plan.mcap", record)
    replayed = replay_archive(archive, tmp_path / "replayed.rrd")
    assert direct is not None and replayed == tmp_path / "replayed.rrd"
    original, again = entity_rows(direct), entity_rows(replayed)
    assert set(again) == set(original)
    for entity in original:
        assert again[entity] == original[entity], entity


def test_replay_of_a_damaged_archive_is_an_input_error(record: RunRecord, tmp_path: Path) -> None:
    archive = write_archive(tmp_path / "plan.mcap", record)
    archive.write_bytes(archive.read_bytes()[:-100])
    with pytest.raises(InputError, match=r"plan\.mcap: truncated or corrupted MCAP archive"):
        replay_archive(archive, tmp_path / "replayed.rrd")
    assert not (tmp_path / "replayed.rrd").exists()


def test_replay_to_an_unwritable_place_is_an_output_error(record: RunRecord, tmp_path: Path) -> None:
    archive = write_archive(tmp_path / "plan.mcap", record)
    with pytest.raises(OutputError, match=r"cannot write /dev/null/replayed.rrd: /dev/null is a file, not a folder"):
        replay_archive(archive, Path("/dev/null/replayed.rrd"))
