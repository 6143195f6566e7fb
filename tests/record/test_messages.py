"""The archive's messages: written as their channel models dump them, byte for byte."""

from __future__ import annotations

import base64
import dataclasses
import json
import struct

import numpy as np
import pytest

from pipeline.geometry import quaternions_xyzw
from pipeline.record.channels import (
    CHANNELS_BY_TOPIC,
    Grid,
    PackedElementField,
    Pose,
    Quaternion,
    Time,
    Vector2,
    Vector3,
)
from pipeline.record.heatmap_grid import grid_messages
from pipeline.record.json_codec import canonical_bytes
from pipeline.record.messages import encoded_messages
from pipeline.record.run_record import HeatMap, RunRecord
from pipeline.record.urdf_frames import joint_transforms, parse_joints
from tests.record.conftest import build_record


def _model_bytes(heatmap: HeatMap, p: int) -> bytes:
    """Pose ``p``'s heat-map message built as its model (the definition the fast bytes must match)."""
    column = heatmap.values[p]
    branches = column.shape[1]
    grid = Grid(
        timestamp=Time(sec=p, nsec=0),
        frame_id="heatmap",
        pose=Pose(position=Vector3(x=0.0, y=0.0, z=0.0), orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)),
        column_count=branches,
        cell_size=Vector2(x=1.0, y=1.0),
        row_stride=8 * branches,
        cell_stride=8,
        fields=[PackedElementField(name=heatmap.index_name, offset=0, type=8)],
        data=base64.b64encode(struct.pack(f"<{column.size}d", *column.ravel().tolist())).decode("ascii"),
    )
    return canonical_bytes(grid.json_object())


def _with_cells(record: RunRecord) -> RunRecord:
    """``record`` with a heat map holding NaN, ±inf, ±0.0, repeated values and tiny and huge floats."""
    assert record.heatmap is not None
    values = record.heatmap.values.copy()
    values[0, 0, :4] = [np.nan, np.inf, -np.inf, -0.0]
    values[1, :, :] = 0.0
    values[1, 0, 0] = -0.0
    values[2, :, :] = values[2, 0, 0]  # one value everywhere
    values[3, 0, :3] = [1e-300, 1.5e300, 5e-324]
    values[4, :, :] = np.nan  # a pose with no feasible state
    return dataclasses.replace(record, heatmap=dataclasses.replace(record.heatmap, values=values))


def _decoded(data: bytes) -> np.ndarray:
    """A grid message's cells decoded with the standard library alone, as docs/mcap.md shows."""
    grid = json.loads(data)
    raw = base64.b64decode(grid["data"])
    cells = struct.unpack(f"<{len(raw) // 8}d", raw)
    return np.array(cells).reshape(-1, grid["column_count"])


def test_heat_map_messages_equal_their_models_byte_for_byte() -> None:
    record = _with_cells(build_record(seed=3, poses=5))
    assert record.heatmap is not None
    got = [data for topic, _, data in encoded_messages(record) if topic == "/plan/heatmap"]
    assert got == [_model_bytes(record.heatmap, p) for p in range(record.pose_count)]


@pytest.mark.parametrize(("rows", "branches"), [(1, 1), (2, 1), (1, 2), (3, 8), (180, 8), (37, 5)])
def test_heat_map_messages_of_any_size_equal_their_models(rows: int, branches: int) -> None:
    # 8 rows branches bytes of cells: every remainder modulo 3, so every base64 padding
    rng = np.random.default_rng(rows * 10 + branches)
    values = rng.normal(size=(300, rows, branches))
    values[rng.random(values.shape) < 0.2] = np.nan
    heatmap = HeatMap(
        index_name="lambda_sat",
        values=values,
        parameter_rad=np.linspace(-np.pi, np.pi, rows, endpoint=False),
        path_parameter_index=rng.integers(0, rows, 300),
        path_branch=rng.integers(0, branches, 300),
    )
    message = grid_messages(heatmap)
    assert [message(p) for p in range(300)] == [_model_bytes(heatmap, p) for p in range(300)]


def test_heat_map_cells_decode_to_the_record_values_bit_for_bit() -> None:
    record = _with_cells(build_record(seed=3, poses=5))
    assert record.heatmap is not None
    got = [_decoded(data) for topic, _, data in encoded_messages(record) if topic == "/plan/heatmap"]
    values = record.heatmap.values
    np.testing.assert_array_equal(np.stack(got), values)  # NaN where NaN, ±inf where ±inf
    assert np.signbit(got[1][0, 0]) and not np.signbit(got[1][0, 1])  # -0.0 stays apart from 0.0
    assert got[3][0, 2] == 5e-324 and got[3][0, 1] == 1.5e300
    assert np.isnan(got[4]).all()
    finite = np.isfinite(values)
    assert np.stack(got)[finite].view(np.int64).tolist() == values[finite].view(np.int64).tolist()


def test_a_nan_with_a_payload_is_written_as_the_quiet_nan() -> None:
    record = build_record(seed=3, poses=2)
    assert record.heatmap is not None
    values = record.heatmap.values.copy()
    values[0, 0, 0] = np.array([0x7FF0000000000001], dtype=np.int64).view(np.float64)[0]  # a signalling NaN
    values[0, 0, 1] = -np.nan
    record = dataclasses.replace(record, heatmap=dataclasses.replace(record.heatmap, values=values))
    first = next(data for topic, _, data in encoded_messages(record) if topic == "/plan/heatmap")
    bits = np.frombuffer(base64.b64decode(json.loads(first)["data"]), dtype="<i8")
    assert bits[:2].tolist() == [0x7FF8000000000000, 0x7FF8000000000000]


def test_every_message_fits_its_channel_model() -> None:
    record = build_record(seed=5, poses=4, with_clearance_heatmap=True)
    topics = []
    for topic, sequence, data in encoded_messages(record):
        CHANNELS_BY_TOPIC[topic].model.model_validate_json(data)
        topics.append((topic, sequence))
    per_pose = [topic for topic, sequence in topics if sequence == 3]
    assert per_pose == [
        "/plan/poses",
        "/plan/tcp",
        "/plan/heatmap",
        "/plan/clearance_heatmap",
        "/robot/joint_states",
        "/tf",
        "/joint_states",
    ]


def test_non_finite_torques_are_refused_before_any_message() -> None:
    record = build_record(poses=3)
    torques = record.joint_torques_nm.copy()
    torques[1, 2] = np.nan
    with pytest.raises(ValueError, match="joint_torques_nm holds non-finite values"):
        next(encoded_messages(dataclasses.replace(record, joint_torques_nm=torques)))


def _reference(record: RunRecord, topic: str, p: int) -> bytes:
    """Pose ``p``'s message of ``topic`` built as a whole object and encoded (what the templates must give)."""
    stamp = {"sec": p, "nsec": 0}
    q, torques = record.q_rad[p].tolist(), record.joint_torques_nm[p].tolist()
    names = list(record.joint_names)
    if topic == "/plan/tcp":
        wrench = record.wrench_base[p].tolist()
        tcp = {"pose_index": p, "frame_id": "link_0", "matrix": record.tcp_poses[p].tolist()}
        return canonical_bytes({**tcp, "force_n": wrench[:3], "moment_nm": wrench[3:]})
    if topic == "/robot/joint_states":
        return canonical_bytes({"timestamp": stamp, "name": names, "position": q, "effort": torques})
    if topic == "/joint_states":
        joints = [{"name": n, "position": a, "effort": t} for n, a, t in zip(names, q, torques, strict=True)]
        return canonical_bytes({"timestamp": stamp, "joints": joints})
    assert topic == "/tf"
    joints_ = parse_joints(record.urdf)
    transforms = joint_transforms(joints_, record.joint_names, record.q_rad[p : p + 1])[0]
    quats = quaternions_xyzw(transforms[:, :3, :3]).tolist()
    entries = [
        {
            "timestamp": stamp,
            "parent_frame_id": joint.parent,
            "child_frame_id": joint.child,
            "translation": dict(zip("xyz", transform[:3, 3].tolist(), strict=True)),
            "rotation": dict(zip("xyzw", quat, strict=True)),
        }
        for joint, transform, quat in zip(joints_, transforms, quats, strict=True)
    ]
    return canonical_bytes({"transforms": entries})


@pytest.mark.parametrize("poses", [1, 4])
def test_templated_messages_equal_the_whole_objects_encoded(poses: int) -> None:
    record = build_record(seed=8, poses=poses)
    torques = record.joint_torques_nm.copy()
    torques[:, 6] = -0.0  # a constant column, written into the template
    torques[0, 5] = 5e-324
    record = dataclasses.replace(record, joint_torques_nm=torques)
    topics = ("/plan/tcp", "/robot/joint_states", "/joint_states", "/tf")
    got = [(topic, p, data) for topic, p, data in encoded_messages(record) if topic in topics]
    assert len(got) == len(topics) * poses
    for topic, p, data in got:
        assert data == _reference(record, topic, p), (topic, p)
