"""The committed schemas/mcap files are exactly what the channel models generate."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from pipeline.record.channels import CHANNELS, CHANNELS_BY_TOPIC, json_schema
from pipeline.record.schemas import main, schema_files, stale_files

REPO = Path(__file__).parents[2]
COMMITTED = REPO / "schemas" / "mcap"


def test_committed_schema_files_equal_the_generated_ones() -> None:
    assert stale_files(COMMITTED) == []
    committed = sorted(path.name for path in COMMITTED.glob("*.schema.json"))
    assert committed == sorted(schema_files())


def test_the_module_entry_point_checks_the_committed_files() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "pipeline.record.schemas", "--check", str(COMMITTED)],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=False,
    )
    assert (done.returncode, done.stderr) == (0, "")


def test_writing_then_checking_and_detecting_a_stale_file(tmp_path: Path) -> None:
    assert main([str(tmp_path)]) == 0
    assert stale_files(tmp_path) == []
    target = tmp_path / "pipeline.PoseRow.schema.json"
    target.write_text(target.read_text().replace("Swivel", "Elbow"))
    assert main(["--check", str(tmp_path)]) == 1
    assert stale_files(tmp_path) == ["pipeline.PoseRow.schema.json"]


def test_schemas_are_self_contained_and_titled_by_schema_name() -> None:
    for spec in CHANNELS:
        schema = json_schema(spec.model)
        text = json.dumps(schema)
        assert "$ref" not in text and "$defs" not in text
        assert schema["title"] == spec.schema_name
    frames = json_schema(CHANNELS_BY_TOPIC["/tf"].model)
    item = frames["properties"]["transforms"]["items"]
    assert item["title"] == "foxglove.FrameTransform"
    assert set(item["required"]) == {"timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"}
    assert set(item["properties"]["timestamp"]["properties"]) == {"sec", "nsec"}
