"""The Foxglove channels of the archive against foxglove-sdk's own message definitions.

foxglove-sdk ships no JSON Schema files; its message classes are generated from the
same definitions as Foxglove's published JSON schemas and refuse unknown fields and
wrong types. (Foxglove's published ``foxglove.Grid`` JSON schema writes ``bytes`` as a
base64 string, ``contentEncoding: base64``, and a field's ``type`` as the integer of
``foxglove.NumericType``, 8 for FLOAT64.) Every message of a Foxglove channel must build the SDK's message, and
the committed JSON schema must name exactly the fields the SDK documents (those we
write) with the types it takes.
"""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path
from typing import Any

import foxglove.messages as fox
import jsonschema
import pytest
from mcap.reader import make_reader

from pipeline.record.channels import CHANNELS_BY_TOPIC
from pipeline.record.mcap_archive import JsonDecoderFactory, write_archive

from .conftest import build_record

SCHEMAS = Path(__file__).resolve().parents[2] / "schemas" / "mcap"
FOXGLOVE_TOPICS = ("/tf", "/plan/tcp_path", "/joint_states", "/plan/heatmap", "/plan/clearance_heatmap")
_NUMERIC = fox.PackedElementFieldNumericType
NUMERIC_TYPES = {
    member.value: member
    for member in (_NUMERIC.Unknown, _NUMERIC.Uint8, _NUMERIC.Int8, _NUMERIC.Uint16, _NUMERIC.Int16)
    + (_NUMERIC.Uint32, _NUMERIC.Int32, _NUMERIC.Float32, _NUMERIC.Float64)
}


def _time(value: dict[str, int]) -> fox.Timestamp:
    return fox.Timestamp(sec=value["sec"], nsec=value["nsec"])


def _vector(value: dict[str, float]) -> fox.Vector3:
    return fox.Vector3(**value)


def _quaternion(value: dict[str, float]) -> fox.Quaternion:
    return fox.Quaternion(**value)


def _build(schema: str, message: dict[str, Any]) -> object:
    """The foxglove-sdk message of ``message``; TypeError on any unknown field or wrong type."""
    if schema == "foxglove.FrameTransforms":
        return fox.FrameTransforms(
            transforms=[
                fox.FrameTransform(
                    **{
                        **t,
                        "timestamp": _time(t["timestamp"]),
                        "translation": _vector(t["translation"]),
                        "rotation": _quaternion(t["rotation"]),
                    }
                )
                for t in message["transforms"]
            ]
        )
    if schema == "foxglove.PosesInFrame":
        poses = [
            fox.Pose(position=_vector(p["position"]), orientation=_quaternion(p["orientation"]))
            for p in message["poses"]
        ]
        return fox.PosesInFrame(timestamp=_time(message["timestamp"]), frame_id=message["frame_id"], poses=poses)
    if schema == "foxglove.Grid":
        return fox.Grid(
            timestamp=_time(message["timestamp"]),
            frame_id=message["frame_id"],
            pose=fox.Pose(
                position=_vector(message["pose"]["position"]), orientation=_quaternion(message["pose"]["orientation"])
            ),
            column_count=message["column_count"],
            cell_size=fox.Vector2(**message["cell_size"]),
            row_stride=message["row_stride"],
            cell_stride=message["cell_stride"],
            fields=[
                fox.PackedElementField(name=field["name"], offset=field["offset"], type=NUMERIC_TYPES[field["type"]])
                for field in message["fields"]
            ],
            data=base64.b64decode(message["data"], validate=True),
        )
    assert schema == "foxglove.JointStates"
    return fox.JointStates(
        timestamp=_time(message["timestamp"]), joints=[fox.JointState(**joint) for joint in message["joints"]]
    )


@pytest.fixture(scope="module")
def foxglove_messages(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[str, list[dict[str, Any]]]]:
    path = write_archive(tmp_path_factory.mktemp("fox") / "plan.mcap", build_record(with_clearance_heatmap=True))
    out: dict[str, tuple[str, list[dict[str, Any]]]] = {}
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[JsonDecoderFactory()])
        for schema, channel, _, decoded in reader.iter_decoded_messages(topics=list(FOXGLOVE_TOPICS)):
            out.setdefault(channel.topic, (schema.name, []))[1].append(decoded)
    return out


@pytest.mark.parametrize("topic", FOXGLOVE_TOPICS)
def test_every_foxglove_message_builds_the_sdk_message(
    foxglove_messages: dict[str, tuple[str, list[dict[str, Any]]]], topic: str
) -> None:
    schema, messages = foxglove_messages[topic]
    assert schema == CHANNELS_BY_TOPIC[topic].schema_name
    committed = json.loads((SCHEMAS / f"{schema}.schema.json").read_text())
    for message in messages:
        jsonschema.validate(message, committed)
        built = _build(schema, message)
        assert type(built).__name__ == schema.removeprefix("foxglove.")
        encoded = built.encode()  # the SDK serialises it: every value has the type it needs
        assert encoded
        if schema == "foxglove.Grid":  # the cells reach the SDK's message as the bytes written
            assert base64.b64decode(message["data"]) in encoded
            assert NUMERIC_TYPES[message["fields"][0]["type"]] is fox.PackedElementFieldNumericType.Float64


def _documented_fields(cls: type) -> set[str]:
    return set(re.findall(r":param (\w+):", cls.__doc__ or ""))


@pytest.mark.parametrize(
    ("schema", "path", "cls"),
    [
        ("foxglove.JointStates", (), fox.JointStates),
        ("foxglove.JointStates", ("joints", "items"), fox.JointState),
        ("foxglove.FrameTransforms", ("transforms", "items"), fox.FrameTransform),
        ("foxglove.PosesInFrame", (), fox.PosesInFrame),
        ("foxglove.PosesInFrame", ("poses", "items"), fox.Pose),
        ("foxglove.Grid", (), fox.Grid),
        ("foxglove.Grid", ("fields", "items"), fox.PackedElementField),
        ("foxglove.Grid", ("cell_size",), fox.Vector2),
        ("foxglove.Grid", ("pose",), fox.Pose),
    ],
)
def test_committed_schemas_use_the_sdk_field_names(schema: str, path: tuple[str, ...], cls: type) -> None:
    node = json.loads((SCHEMAS / f"{schema}.schema.json").read_text())
    for key in path:
        node = node["properties"][key] if key != "items" else node["items"]
    fields = set(node["properties"])
    documented = _documented_fields(cls)
    assert fields <= documented, fields - documented
    if cls is fox.JointState:  # the optional velocity and acceleration are not written: the arm is at rest
        assert documented - fields == {"velocity", "acceleration"}
    else:
        assert fields == documented
