"""The MCAP archive: round trip with summary.json and the RunRecord, determinism, Foxglove frames."""

from __future__ import annotations

import base64
import dataclasses
import json
from pathlib import Path

import numpy as np
from mcap.reader import make_reader

from pipeline.record.channels import (
    CHANNELS,
    POSE_PERIOD_NS,
    SCHEMA_VERSION,
    schema_bytes,
)
from pipeline.record.json_codec import decode
from pipeline.record.mcap_archive import (
    JsonDecoderFactory,
    read_archive,
    read_plan_poses,
    write_archive,
)
from pipeline.record.run_record import RunRecord
from pipeline.record.summary import write_summary

from .conftest import build_record


def _messages(path: Path) -> dict[str, list[tuple[int, int, dict]]]:
    """(log time, sequence, decoded message) per topic, read with the plain mcap reader."""
    out: dict[str, list[tuple[int, int, dict]]] = {}
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[JsonDecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            out.setdefault(channel.topic, []).append((message.log_time, message.sequence, decoded))
    return out


def test_every_summary_value_equals_the_archive_message(record: RunRecord, tmp_path: Path) -> None:
    summary = json.loads(write_summary(tmp_path / "summary.json", record.summary).read_text())
    messages = _messages(write_archive(tmp_path / "plan.mcap", record))
    poses = messages["/plan/poses"]
    assert [m for _, _, m in poses] == summary["poses"]
    assert [(t, s) for t, s, _ in poses] == [(i * POSE_PERIOD_NS, i) for i in range(record.pose_count)]
    assert [m for _, _, m in messages["/plan/baselines"]] == [summary["baselines"]]
    config = messages["/plan/config"][0][2]
    assert {key: summary[key] for key in ("objective", "limits", "tool", "warnings")} == config
    assert set(summary) == {"poses", "baselines", "objective", "limits", "tool", "warnings"}


def test_the_archive_rebuilds_the_run_record_exactly(record: RunRecord, tmp_path: Path) -> None:
    back = read_archive(write_archive(tmp_path / "plan.mcap", record))
    scalars = ("task_name", "task_file_sha256", "task_document", "robot_name", "urdf", "settings", "software_version")
    for name in scalars:
        assert getattr(back, name) == getattr(record, name), name
    assert back.joint_names == record.joint_names
    for name in ("joint_torques_nm", "tau_max_nm", "tcp_poses", "wrench_base"):
        np.testing.assert_array_equal(getattr(back, name), getattr(record, name))  # JSON floats round-trip exactly
    assert back.summary == json.loads(json.dumps(back.summary))
    assert back.heatmap is not None and record.heatmap is not None
    np.testing.assert_array_equal(back.heatmap.values, record.heatmap.values)  # NaN and +inf cells included
    assert np.isposinf(back.heatmap.values[0, 0, 0])
    np.testing.assert_array_equal(back.heatmap.parameter_rad, record.heatmap.parameter_rad)
    np.testing.assert_array_equal(back.heatmap.path_parameter_index, record.heatmap.path_parameter_index)
    np.testing.assert_array_equal(back.heatmap.path_branch, record.heatmap.path_branch)


def test_the_archive_keeps_every_heat_map_cell_bit_for_bit(tmp_path: Path) -> None:
    record = build_record(seed=4, poses=4, with_clearance_heatmap=True)
    assert record.heatmap is not None and record.clearance_heatmap is not None
    values = record.heatmap.values.copy()
    values[0, 0, :6] = [np.nan, np.inf, -np.inf, -0.0, 0.0, 5e-324]
    values[1] = np.nan  # no feasible state at this pose
    values[2, 3, :2] = [1.5e300, -1e-300]
    gap = record.clearance_heatmap.values.copy()
    gap[3, :, 0] = -np.inf
    record = dataclasses.replace(
        record,
        heatmap=dataclasses.replace(record.heatmap, values=values),
        clearance_heatmap=dataclasses.replace(record.clearance_heatmap, values=gap),
    )
    back = read_archive(write_archive(tmp_path / "plan.mcap", record))
    for got, expected in ((back.heatmap, record.heatmap), (back.clearance_heatmap, record.clearance_heatmap)):
        assert got is not None and got.index_name == expected.index_name
        assert got.values.shape == expected.values.shape
        assert (np.isnan(got.values) == np.isnan(expected.values)).all()
        same = ~np.isnan(expected.values)
        assert got.values[same].view(np.int64).tolist() == expected.values[same].view(np.int64).tolist()
        np.testing.assert_array_equal(got.path_parameter_index, expected.path_parameter_index)
        np.testing.assert_array_equal(got.path_branch, expected.path_branch)
    assert back.clearance_heatmap is not None and np.isneginf(back.clearance_heatmap.values[3, :, 0]).all()


def test_the_grid_cells_decode_as_docs_mcap_md_shows(tmp_path: Path) -> None:
    record = build_record(seed=6, poses=3)
    assert record.heatmap is not None
    messages = _messages(write_archive(tmp_path / "plan.mcap", record))
    (axes,) = [m for _, _, m in messages["/plan/heatmap_axes"]]
    assert axes["index_name"] == "lambda_sat" and axes["path_branch"] == record.heatmap.path_branch.tolist()
    for pose, (_, _, grid) in enumerate(messages["/plan/heatmap"]):
        cells = np.frombuffer(base64.b64decode(grid["data"]), dtype="<f8").reshape(-1, grid["column_count"])
        np.testing.assert_array_equal(cells, record.heatmap.values[pose])
        assert cells.shape == (len(axes["parameter_rad"]), axes["branch_count"])
        assert grid["fields"] == [{"name": "lambda_sat", "offset": 0, "type": 8}]


def test_an_archive_without_heat_map_round_trips(tmp_path: Path) -> None:
    record = build_record(with_heatmap=False)
    path = write_archive(tmp_path / "plan.mcap", record)
    assert not {"/plan/heatmap", "/plan/heatmap_axes"} & set(_messages(path))
    assert read_archive(path).heatmap is None


def test_the_same_record_gives_the_same_bytes(tmp_path: Path) -> None:
    first = write_archive(tmp_path / "a.mcap", build_record(seed=9)).read_bytes()
    second = write_archive(tmp_path / "b.mcap", build_record(seed=9)).read_bytes()
    assert first == second
    poses_a = _messages(tmp_path / "a.mcap")["/plan/poses"]
    other = write_archive(tmp_path / "c.mcap", build_record(seed=10))
    assert poses_a != _messages(other)["/plan/poses"]


def test_metadata_schemas_and_channels(tmp_path: Path) -> None:
    record = build_record(with_clearance_heatmap=True)
    path = write_archive(tmp_path / "plan.mcap", record)
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        summary = reader.get_summary()
    assert summary is not None
    plan = metadata["plan"]
    assert plan["schema_version"] == str(SCHEMA_VERSION)
    assert plan["task_file_sha256"] == record.task_file_sha256 and plan["robot_model"] == "iiwa14"
    assert decode(plan["settings"].encode()) == record.settings
    assert all(isinstance(value, str) for value in plan.values())
    topics = {channel.topic: summary.schemas[channel.schema_id] for channel in summary.channels.values()}
    assert set(topics) == {spec.topic for spec in CHANNELS}
    for spec in CHANNELS:
        schema = topics[spec.topic]
        assert (schema.name, schema.encoding, schema.data) == (spec.schema_name, "jsonschema", schema_bytes(spec.model))
    assert topics["/tf"].name == "foxglove.FrameTransforms"
    assert topics["/plan/tcp_path"].name == "foxglove.PosesInFrame"


def _transform(entry: dict) -> np.ndarray:
    x, y, z, w = (entry["rotation"][k] for k in "xyzw")
    rotation = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = [entry["translation"][k] for k in "xyz"]
    return out


def test_foxglove_frames_chain_from_the_base_to_the_planned_tcp(record: RunRecord, tmp_path: Path) -> None:
    messages = _messages(write_archive(tmp_path / "plan.mcap", record))
    for p, (time_ns, _, message) in enumerate(messages["/tf"]):
        frames = {"link_0": np.eye(4)}
        for entry in message["transforms"]:
            assert entry["timestamp"] == {"sec": time_ns // 1_000_000_000, "nsec": time_ns % 1_000_000_000}
            frames[entry["child_frame_id"]] = frames[entry["parent_frame_id"]] @ _transform(entry)
        # Tolerance: ten quaternion-to-matrix products of unit-scale data, round-off ~1e-15.
        np.testing.assert_allclose(frames["tcp"], record.tcp_poses[p], atol=1e-12)
    path_poses = messages["/plan/tcp_path"][0][2]
    assert path_poses["frame_id"] == "link_0" and len(path_poses["poses"]) == record.pose_count
    states = [m for _, _, m in messages["/robot/joint_states"]]
    np.testing.assert_array_equal([s["effort"] for s in states], record.joint_torques_nm)
    np.testing.assert_array_equal([s["position"] for s in states], record.q_rad)


def test_read_plan_poses_gives_the_summary_rows(record: RunRecord, tmp_path: Path) -> None:
    summary = json.loads(write_summary(tmp_path / "summary.json", record.summary).read_text())
    assert read_plan_poses(write_archive(tmp_path / "plan.mcap", record)) == summary["poses"]


def test_writing_leaves_no_temporary_file(record: RunRecord, tmp_path: Path) -> None:
    write_archive(tmp_path / "plan.mcap", record)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.mcap"]
