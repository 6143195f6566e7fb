"""The archive's messages: written as their channel models dump them, byte for byte."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pipeline.record.channels import CHANNELS_BY_TOPIC, HeatMapRow
from pipeline.record.json_codec import Nulled, canonical_bytes
from pipeline.record.messages import encoded_messages
from pipeline.record.run_record import HeatMap, RunRecord
from tests.record.conftest import build_record


def _model_bytes(heatmap: HeatMap, p: int) -> bytes:
    """Pose ``p``'s heat-map message built as its model (the definition the fast text must match)."""
    column = heatmap.values[p]
    cells = column.astype(object)
    cells[~np.isfinite(column)] = None
    nulls = Nulled()
    for b, k in np.argwhere(np.isinf(column)):
        nulls.number(f"values/{b}/{k}", float(column[b, k]))
    row = HeatMapRow(
        pose_index=p,
        index_name=heatmap.index_name,
        parameter_rad=heatmap.parameter_rad.tolist(),
        values=cells.tolist(),
        path_parameter_index=int(heatmap.path_parameter_index[p]),
        path_branch=int(heatmap.path_branch[p]),
        null_reasons=nulls.reasons,
    )
    return canonical_bytes(row.json_object())


def _with_cells(record: RunRecord) -> RunRecord:
    """``record`` with a heat map holding NaN, ±inf, ±0.0, repeated values and tiny and huge floats."""
    assert record.heatmap is not None
    values = record.heatmap.values.copy()
    values[0, 0, :4] = [np.nan, np.inf, -np.inf, -0.0]
    values[1, :, :] = 0.0
    values[1, 0, 0] = -0.0
    values[2, :, :] = values[2, 0, 0]  # one value everywhere
    values[3, 0, :3] = [1e-300, 1.5e300, 5e-324]
    return dataclasses.replace(record, heatmap=dataclasses.replace(record.heatmap, values=values))


def test_heat_map_messages_equal_their_models_byte_for_byte() -> None:
    record = _with_cells(build_record(seed=3, poses=5))
    assert record.heatmap is not None
    got = [data for topic, _, data in encoded_messages(record) if topic == "/plan/heatmap"]
    assert got == [_model_bytes(record.heatmap, p) for p in range(record.pose_count)]
    assert b'"null_reasons":{"values/0/1":"inf","values/0/2":"-inf"}' in got[0]
    assert b"-0.0" in got[1] and b"5e-324" in got[3]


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
