"""Truncated, corrupted, wrong-schema, incomplete and foreign-version archives give InputError."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pipeline.exceptions import InputError
from pipeline.record.channels import SCHEMA_VERSION
from pipeline.record.mcap_archive import read_archive, read_plan_poses, write_archive

from .archive_edit import rewrite
from .conftest import build_record


@pytest.fixture(scope="module")
def good(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A valid three-pose archive."""
    return write_archive(tmp_path_factory.mktemp("good") / "plan.mcap", build_record(seed=2, poses=3))


def _bad(tmp_path: Path, data: bytes) -> Path:
    path = tmp_path / "bad.mcap"
    path.write_bytes(data)
    return path


def test_the_good_archive_reads(good: Path) -> None:
    assert read_archive(good).pose_count == 3


def test_truncation_at_any_length_is_an_input_error_naming_the_file(good: Path, tmp_path: Path) -> None:
    data = good.read_bytes()
    cuts = sorted({0, 1, 7, 8, 9, 20, len(data) - 1, len(data) - 8, len(data) - 9, *range(0, len(data), 97)})
    for cut in cuts:
        path = _bad(tmp_path, data[:cut])
        for reader in (read_archive, read_plan_poses):
            with pytest.raises(InputError, match=r"truncated|corrupted|not a valid MCAP") as caught:
                reader(path)
            assert caught.value.file == str(path), cut


def test_flipped_bytes_anywhere_are_input_errors(good: Path, tmp_path: Path) -> None:
    data = good.read_bytes()
    rng = np.random.default_rng(13)
    offsets = sorted({*rng.integers(0, len(data), 400).tolist(), *range(0, 40), *range(len(data) - 60, len(data))})
    for offset in offsets:
        corrupted = bytearray(data)
        corrupted[offset] ^= 0xFF
        with pytest.raises(InputError, match=r"corrupted|truncated|not a valid MCAP|metadata") as caught:
            read_archive(_bad(tmp_path, bytes(corrupted)))
        assert caught.value.file is not None, offset


@pytest.mark.slow
def test_every_single_byte_flip_is_detected(good: Path, tmp_path: Path) -> None:
    data = good.read_bytes()
    for offset in range(len(data)):
        corrupted = bytearray(data)
        corrupted[offset] ^= 0x01
        with pytest.raises(InputError):
            read_archive(_bad(tmp_path, bytes(corrupted)))


def test_a_file_that_is_not_an_archive(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="not a valid MCAP file, invalid magic"):
        read_archive(_bad(tmp_path, b'{"poses": []}\n' * 10))
    with pytest.raises(InputError, match="cannot read the archive: No such file"):
        read_archive(tmp_path / "missing.mcap")


def _edit_pose(field: str, value: Any) -> Callable[[str, int, dict[str, Any]], dict[str, Any]]:
    def edit(topic: str, sequence: int, message: dict[str, Any]) -> dict[str, Any]:
        if topic == "/plan/poses" and sequence == 1:
            message[field] = value
        return message

    return edit


def _edit_grid(
    change: Callable[[dict[str, Any]], dict[str, Any]],
) -> Callable[[str, int, dict[str, Any]], dict[str, Any]]:
    def edit(topic: str, sequence: int, message: dict[str, Any]) -> dict[str, Any]:
        return change(message) if topic == "/plan/heatmap" and sequence == 1 else message

    return edit


@pytest.mark.parametrize(
    ("changes", "channel", "message"),
    [
        ({"drop_topics": ("/tf",)}, "/tf", r"missing channel /tf"),
        ({"drop_topics": ("/plan/heatmap",)}, "/plan/heatmap", r"missing channel /plan/heatmap"),
        ({"drop_topics": ("/plan/heatmap_axes",)}, "/plan/heatmap_axes", r"missing channel /plan/heatmap_axes"),
        (
            {"edit": _edit_grid(lambda grid: {**grid, "data": "not*base64"})},
            "/plan/heatmap",
            r"channel /plan/heatmap message 1: grid data is not base64",
        ),
        (
            {"edit": _edit_grid(lambda grid: {**grid, "data": grid["data"][:-16]})},
            "/plan/heatmap",
            r"message 1: grid data holds 1524 bytes; 24 rows x 8 columns of float64 need 1536",
        ),
        (
            {"edit": _edit_grid(lambda grid: {**grid, "fields": [{**grid["fields"][0], "type": 7}]})},
            "/plan/heatmap",
            r"message 1: grid layout \(fields, column_count, cell_stride, row_stride\) .* is not the heat map's",
        ),
        (
            {"edit": _edit_grid(lambda grid: {**grid, "column_count": 4, "row_stride": 32})},
            "/plan/heatmap",
            r"message 1: grid layout",
        ),
        (
            {"edit": lambda t, s, m: {**m, "path_branch": m["path_branch"][:2]} if t == "/plan/heatmap_axes" else m},
            "/plan/heatmap_axes",
            r"channel /plan/heatmap_axes is inconsistent: RunRecord.heatmap.path_branch must have shape \(3,\)",
        ),
        (
            {"edit": lambda t, s, m: {**m, "path_branch": [9, 0, 0]} if t == "/plan/heatmap_axes" else m},
            "/plan/heatmap_axes",
            r"channel /plan/heatmap_axes is inconsistent: .* path indices fall outside the heat map",
        ),
        (
            {"schema_names": {"/plan/poses": "pipeline.Pose"}},
            "/plan/poses",
            r"channel /plan/poses has schema 'pipeline.Pose' \(jsonschema\); expected jsonschema 'pipeline.PoseRow'",
        ),
        (
            {"message_encoding": {"/robot/joint_states": "cbor"}},
            "/robot/joint_states",
            r"message encoding 'cbor'; expected 'json'",
        ),
        (
            {"edit": _edit_pose("lambda_sat", "big")},
            "/plan/poses",
            r"channel /plan/poses message 1 does not match schema 'pipeline.PoseRow': lambda_sat: Input should be",
        ),
        (
            {"edit": _edit_pose("surprise", 1)},
            "/plan/poses",
            r"message 1 does not match schema 'pipeline.PoseRow': surprise: Extra inputs are not permitted",
        ),
        (
            {"drop_sequences": {"/plan/tcp": 2}},
            "/plan/tcp",
            r"channel /plan/tcp has 2 messages \(sequences \[0, 1\]\); expected 3 numbered 0..2",
        ),
        (
            {"edit": lambda t, s, m: {**m, "position": [0.0] * 7} if t == "/robot/joint_states" else m},
            "/robot/joint_states",
            r"/robot/joint_states disagrees with /plan/poses q_rad",
        ),
    ],
)
def test_doctored_archives_name_the_channel(
    good: Path, tmp_path: Path, changes: dict[str, Any], channel: str, message: str
) -> None:
    path = rewrite(good, tmp_path / "doctored.mcap", **changes)
    with pytest.raises(InputError, match=message) as caught:
        read_archive(path)
    assert (caught.value.file, caught.value.field) == (str(path), channel)


def test_invalid_json_in_a_message_is_named(good: Path, tmp_path: Path) -> None:
    path = rewrite(good, tmp_path / "nan.mcap", edit=_edit_pose("beta_rad", float("nan")))
    message = r"channel /plan/poses message 1 is not valid JSON: non-standard JSON number NaN"
    with pytest.raises(InputError, match=message):
        read_plan_poses(path)


@pytest.mark.parametrize(
    ("metadata", "field", "message"),
    [
        (
            {"schema_version": str(SCHEMA_VERSION + 1)},
            "schema_version",
            rf"schema_version {SCHEMA_VERSION + 1} is newer than what this version of plan reads",
        ),
        ({"schema_version": "0"}, "schema_version", r"schema_version 0 is older than .* plan release that writes"),
        ({"schema_version": "one"}, "schema_version", r"schema_version 'one' is not a whole number"),
        ({"schema_version": None}, "schema_version", r"schema_version '' is not a whole number"),
        ({"pose_count": "4"}, "/task", r"channel /plan/poses has 3 messages .* expected 4"),
        ({"heatmap": "maybe"}, "heatmap", r"metadata heatmap 'maybe' is not 'present' or 'absent'"),
        ({"settings": "{"}, "settings", r"metadata settings is not JSON"),
    ],
)
def test_bad_metadata_is_named(
    good: Path, tmp_path: Path, metadata: dict[str, str | None], field: str, message: str
) -> None:
    path = rewrite(good, tmp_path / "meta.mcap", metadata=metadata)
    with pytest.raises(InputError, match=message) as caught:
        read_archive(path)
    if field != "/task":
        assert caught.value.field == field


def test_an_archive_from_a_newer_schema_version_says_what_it_needs(good: Path, tmp_path: Path) -> None:
    path = rewrite(good, tmp_path / "v7.mcap", metadata={"schema_version": "7"})
    with pytest.raises(InputError, match=r"open it with a plan release that writes schema_version 7"):
        read_plan_poses(path)


def test_a_rewritten_but_faithful_archive_still_reads(good: Path, tmp_path: Path) -> None:
    path = rewrite(good, tmp_path / "copy.mcap")
    assert read_archive(path).summary == read_archive(good).summary


@pytest.mark.parametrize("version", ["4", "5"])
def test_an_archive_with_json_heat_maps_is_refused_naming_its_version(good: Path, tmp_path: Path, version: str) -> None:
    path = rewrite(good, tmp_path / f"v{version}.mcap", metadata={"schema_version": version})
    message = (
        rf"archive schema_version {version} is older than what this version of plan reads \(schema_version 6\) "
        rf"\(its heat maps are JSON text; version 6 writes them as foxglove.Grid cells\); "
        rf"open it with a plan release that writes schema_version {version}"
    )
    for reader in (read_archive, read_plan_poses):
        with pytest.raises(InputError, match=message) as caught:
            reader(path)
        assert (caught.value.file, caught.value.field) == (str(path), "schema_version")


def _edit_config(topic: str, sequence: int, message: dict[str, Any]) -> dict[str, Any]:
    if topic == "/plan/config":
        message["limits"]["max_joint_step_deg"] = 25
    return message


def test_an_unknown_key_in_the_plan_limits_is_named(good: Path, tmp_path: Path) -> None:
    path = rewrite(good, tmp_path / "limits.mcap", edit=_edit_config)
    with pytest.raises(InputError, match=r"limits/max_joint_step_deg: Extra inputs are not permitted") as caught:
        read_archive(path)
    assert caught.value.field == "/plan/config"
