"""The MCAP archive of a run: writer, strict reader and ``/plan/poses`` helper.

Over 400 lines on purpose: the writer and the strict reader of one file format are kept side
by side so that every channel written is checked on reading in the same place. The messages
themselves are built in :mod:`pipeline.record.messages`.

The archive holds everything a :class:`~pipeline.record.run_record.RunRecord` holds,
so :func:`read_archive` rebuilds the record and replay needs nothing else. Channels
and their models are listed in :mod:`pipeline.record.channels`; the file-level
metadata record ``plan`` carries ``schema_version``, ``software_version``,
``task_name``, ``task_file_sha256``, ``robot_model``, ``settings`` (compact JSON),
``pose_count`` and ``heatmap`` (``present``/``absent``), all strings.

Writing is deterministic: log times come from the pose index, JSON is canonical
(:mod:`pipeline.record.json_codec`) and nothing depends on the clock, so the same
record gives the same bytes. The file is written to a temporary sibling and renamed
into place when complete. Chunk, data-section and summary CRCs are all written, and
the reader checks every one of them, so truncated, corrupted, wrong-schema or
incomplete archives raise :class:`~pipeline.exceptions.InputError` naming the file
and the record or channel at fault.
"""

from __future__ import annotations

import os
import struct
import zlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
import zstandard
from mcap.decoder import DecoderFactory
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from pydantic import BaseModel, ValidationError

from pipeline.exceptions import InputError
from pipeline.record import json_codec
from pipeline.record.channels import (
    BASE_FRAME,
    CHANNELS,
    CHANNELS_BY_TOPIC,
    POSE_PERIOD_NS,
    SCHEMA_VERSION,
    ChannelSpec,
    schema_bytes,
)
from pipeline.record.heatmap_grid import grid_column
from pipeline.record.json_rows import RowTable
from pipeline.record.mcap_writer import ArchiveWriter
from pipeline.record.messages import archive_topics, encoded_messages
from pipeline.record.output_dir import atomic_path
from pipeline.record.run_record import HeatMap, RunRecord
from pipeline.tasks.files import open_regular

METADATA_NAME = "plan"
MCAP_MAGIC = b"\x89MCAP0\r\n"
MAX_ARCHIVE_BYTES = 1 << 30  # an archive of 10,000 poses with its heat map is far below 1 GiB
MAX_DECOMPRESSED_BYTES = 4 << 30  # all chunks of one archive, uncompressed
SUPPORTED_SCHEMA_VERSIONS = (SCHEMA_VERSION,)  # 6 changed the heat maps to foxglove.Grid; earlier ones are refused
_FOOTER_TAIL = 4 + 8  # summary_crc field and closing magic: outside the summary CRC
_PARSE_ERRORS = (
    McapError,
    ValueError,
    struct.error,
    EOFError,
    KeyError,
    IndexError,
    OverflowError,
    MemoryError,
    zstandard.ZstdError,
)


class JsonDecoderFactory(DecoderFactory):
    """Lets an ``mcap`` reader decode ``json`` messages (``iter_decoded_messages``)."""

    def decoder_for(self, message_encoding: str, schema: Schema | None) -> Callable[[bytes], Any] | None:
        """The JSON decoder for ``json`` channels, ``None`` for any other encoding."""
        return json_codec.decode if message_encoding == "json" else None


def archive_metadata(record: RunRecord) -> dict[str, str]:
    """The ``plan`` metadata record (every value a string)."""
    return {
        "schema_version": str(SCHEMA_VERSION),
        "software_version": record.software_version,
        "task_name": record.task_name,
        "task_file_sha256": record.task_file_sha256,
        "robot_model": record.robot_name,
        "settings": json_codec.canonical_bytes(json_codec.json_ready(record.settings)).decode("utf-8"),
        "pose_count": str(record.pose_count),
        "heatmap": "absent" if record.heatmap is None else "present",
        "clearance_heatmap": "absent" if record.clearance_heatmap is None else "present",
    }


def write_archive(path: Path, record: RunRecord, pose_rows: RowTable | None = None) -> Path:
    """Write the MCAP archive of ``record`` at ``path`` (atomically); returns ``path``.

    ``pose_rows``: the :class:`~pipeline.record.json_rows.RowTable` of the summary's pose rows
    when ``summary.json`` was written from it (its texts are shared). Raises
    :class:`~pipeline.exceptions.OutputError` when ``path`` cannot be written.
    """
    messages = encoded_messages(record, pose_rows)
    topics = archive_topics(record)
    with atomic_path(Path(path)) as temporary, open(temporary, "wb") as stream, ArchiveWriter(stream) as writer:
        writer.start(profile="", library=f"plan {record.software_version}")
        schema_ids: dict[str, int] = {}
        channel_ids: dict[str, int] = {}
        for topic in topics:
            spec = CHANNELS_BY_TOPIC[topic]
            if spec.schema_name not in schema_ids:
                schema_ids[spec.schema_name] = writer.register_schema(
                    name=spec.schema_name, encoding="jsonschema", data=schema_bytes(spec.model)
                )
            channel_ids[topic] = writer.register_channel(
                topic=topic, message_encoding="json", schema_id=schema_ids[spec.schema_name]
            )
        add = writer.add_message
        for topic, index, data in messages:  # singles at t = 0 first, then pose by pose
            add(channel_ids[topic], index, index * POSE_PERIOD_NS, data)
        writer.add_metadata(METADATA_NAME, archive_metadata(record))
        writer.finish()
    return Path(path)


@dataclass(frozen=True)
class _Scan:
    """The records of an archive whose structure and checksums have been verified."""

    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    messages: list[Message]
    metadata: dict[str, str]


def _records(stream: BinaryIO, size: int) -> Iterator[Any]:
    """Every record in file order, chunk and data-section CRCs checked.

    Chunks are opened here, not by the ``mcap`` reader, so that a chunk claiming more
    than what is left of :data:`MAX_DECOMPRESSED_BYTES` for the whole archive is refused
    before anything is decompressed (a compression bomb cannot exhaust memory).
    """
    budget = MAX_DECOMPRESSED_BYTES
    reader = StreamReader(stream, emit_chunks=True, validate_crcs=True, record_size_limit=size)
    for record in reader.records:
        if isinstance(record, Chunk):
            if record.uncompressed_size > budget:
                raise ValueError(
                    f"a chunk claims {record.uncompressed_size} bytes uncompressed, more than the "
                    f"{MAX_DECOMPRESSED_BYTES} bytes an archive of this project may hold"
                )
            budget -= record.uncompressed_size
            yield from breakup_chunk(record, validate_crc=True)
        else:
            yield record


def _check_framing(stream: BinaryIO, size: int, where: str) -> None:
    """Refuse at once what is not an MCAP file: the magic at both ends and a footer record
    of the right length just before the closing magic (no record is read before that)."""
    footer_length = 1 + 8 + 8 + 8 + 4  # opcode, length, summary_start, summary_offset_start, summary_crc
    if size < 2 * len(MCAP_MAGIC) + footer_length:
        raise InputError(
            f"truncated or not a valid MCAP file: {size} bytes is too short for an MCAP archive", file=where
        )
    if size > MAX_ARCHIVE_BYTES:
        raise InputError(f"the archive is {size} bytes, larger than the limit of {MAX_ARCHIVE_BYTES} bytes", file=where)
    head = stream.read(len(MCAP_MAGIC))
    stream.seek(size - len(MCAP_MAGIC) - footer_length)
    footer = stream.read(footer_length)
    tail = stream.read(len(MCAP_MAGIC))
    stream.seek(0)
    if head != MCAP_MAGIC:
        raise InputError(
            "not a valid MCAP file, invalid magic: the file does not start with the MCAP magic bytes", file=where
        )
    if tail != MCAP_MAGIC or footer[0] != Opcode.FOOTER or struct.unpack_from("<Q", footer, 1)[0] != 20:
        raise InputError(
            "truncated or corrupted MCAP archive: no footer record and closing magic at the end", file=where
        )


def _summary_crc_ok(stream: BinaryIO, size: int, footer: Footer) -> bool:
    """Whether the summary section (summary start to the footer's CRC field) matches its CRC."""
    start = footer.summary_start or size - _FOOTER_TAIL - (1 + 8 + 8 + 8)
    if not 0 <= start <= size - _FOOTER_TAIL:
        return False
    stream.seek(start)
    crc, left = 0, size - _FOOTER_TAIL - start
    while left > 0:
        block = stream.read(min(left, 1 << 20))
        if not block:
            return False
        crc, left = zlib.crc32(block, crc), left - len(block)
    return crc == footer.summary_crc


def _scan(path: Path) -> _Scan:
    """Read every record of ``path``, checking framing and every CRC, streaming from the file."""
    where = str(path)
    with open_regular(path, "archive") as stream:
        size = os.fstat(stream.fileno()).st_size
        _check_framing(stream, size, where)
        return _scan_stream(stream, size, where)


def _scan_stream(stream: BinaryIO, size: int, where: str) -> _Scan:
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    messages: list[Message] = []
    metadata: dict[str, str] | None = None
    kinds: list[type] = []
    footer: Footer | None = None
    try:
        for record in _records(stream, size):
            kinds.append(type(record))
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
            elif isinstance(record, Message):
                messages.append(record)
            elif isinstance(record, Metadata) and record.name == METADATA_NAME:
                metadata = dict(record.metadata)
            elif isinstance(record, Footer):
                footer = record
    except _PARSE_ERRORS as error:
        last = kinds[-1].__name__ if kinds else "the header"
        raise InputError(
            f"truncated or corrupted MCAP archive ({error}) after record {len(kinds)} ({last})", file=where
        ) from error
    except OSError as error:
        raise InputError(f"cannot read the archive: {error.strerror or error}", file=where) from error
    if not kinds or kinds[0] is not Header or DataEnd not in kinds or footer is None:
        raise InputError("truncated MCAP archive: header, data end or footer record missing", file=where)
    if footer.summary_crc != 0 and not _summary_crc_ok(stream, size, footer):
        raise InputError("corrupted MCAP archive: the summary section fails its CRC", file=where)
    if metadata is None:
        raise InputError(f"not a plan archive: no {METADATA_NAME!r} metadata record", file=where, field=METADATA_NAME)
    return _Scan(schemas=schemas, channels=channels, messages=messages, metadata=metadata)


def _schema_version(scan: _Scan, where: str) -> int:
    text = scan.metadata.get("schema_version", "")
    if not (text.isascii() and text.isdigit()):
        raise InputError(f"metadata schema_version {text!r} is not a whole number", file=where, field="schema_version")
    version = int(text)
    if version not in SUPPORTED_SCHEMA_VERSIONS:
        relation = "newer than" if version > max(SUPPORTED_SCHEMA_VERSIONS) else "older than"
        change = " (its heat maps are JSON text; version 6 writes them as foxglove.Grid cells)" if version < 6 else ""
        raise InputError(
            f"archive schema_version {version} is {relation} what this version of plan reads "
            f"(schema_version {', '.join(map(str, SUPPORTED_SCHEMA_VERSIONS))}){change}; "
            f"open it with a plan release that writes schema_version {version}",
            file=where,
            field="schema_version",
        )
    return version


def _pose_count(scan: _Scan, where: str) -> int:
    text = scan.metadata.get("pose_count", "")
    if not (text.isascii() and text.isdigit()) or int(text) < 1:
        raise InputError(f"metadata pose_count {text!r} is not a positive whole number", file=where, field="pose_count")
    return int(text)


def _channel_messages(scan: _Scan, spec: ChannelSpec, pose_count: int, where: str) -> list[dict[str, Any]]:
    """The validated messages of ``spec``'s channel, in sequence order."""
    matching = [channel for channel in scan.channels.values() if channel.topic == spec.topic]
    if not matching:
        raise InputError(f"missing channel {spec.topic}", file=where, field=spec.topic)
    if len(matching) > 1:
        raise InputError(f"channel {spec.topic} appears {len(matching)} times", file=where, field=spec.topic)
    channel = matching[0]
    schema = scan.schemas.get(channel.schema_id)
    if schema is None or schema.encoding != "jsonschema" or schema.name != spec.schema_name:
        found = "no schema" if schema is None else f"schema {schema.name!r} ({schema.encoding or 'no encoding'})"
        raise InputError(
            f"channel {spec.topic} has {found}; expected jsonschema {spec.schema_name!r}", file=where, field=spec.topic
        )
    decoder = JsonDecoderFactory().decoder_for(channel.message_encoding, schema)
    if decoder is None:
        raise InputError(
            f"channel {spec.topic} has message encoding {channel.message_encoding!r}; expected 'json'",
            file=where,
            field=spec.topic,
        )
    records = sorted((m for m in scan.messages if m.channel_id == channel.id), key=lambda m: m.sequence)
    expected = pose_count if spec.per_pose else 1
    if len(records) != expected or any(m.sequence != i for i, m in enumerate(records)):
        raise InputError(
            f"channel {spec.topic} has {len(records)} messages (sequences {[m.sequence for m in records][:10]}); "
            f"expected {expected} numbered 0..{expected - 1}",
            file=where,
            field=spec.topic,
        )
    out = []
    for message in records:
        if message.log_time != message.sequence * POSE_PERIOD_NS:
            raise InputError(
                f"channel {spec.topic} message {message.sequence} has log time {message.log_time} ns; "
                f"expected {message.sequence * POSE_PERIOD_NS} ns",
                file=where,
                field=spec.topic,
            )
        try:
            decoded = decoder(message.data)
        except ValueError as error:
            raise InputError(
                f"channel {spec.topic} message {message.sequence} is not valid JSON: {error}",
                file=where,
                field=spec.topic,
            ) from error
        out.append(_validated(spec.model, decoded, spec.topic, message.sequence, where))
    return out


def _validated(model: type[BaseModel], decoded: Any, topic: str, sequence: int, where: str) -> dict[str, Any]:
    try:
        model.model_validate(decoded)
    except ValidationError as error:
        first = error.errors()[0]
        location = "/".join(str(part) for part in first["loc"]) or "<message>"
        raise InputError(
            f"channel {topic} message {sequence} does not match schema {model.model_config['title']!r}: "
            f"{location}: {first['msg']} ({error.error_count()} error(s))",
            file=where,
            field=topic,
        ) from error
    result: dict[str, Any] = decoded
    return result


def _heatmap(grids: list[dict[str, Any]], axes: dict[str, Any], where: str, topic: str) -> HeatMap:
    """The heat map of ``topic``'s ``foxglove.Grid`` messages and its axes message."""
    rows, branches = len(axes["parameter_rad"]), axes["branch_count"]
    columns = []
    for pose, message in enumerate(grids):
        try:
            columns.append(grid_column(message, axes["index_name"], rows, branches))
        except ValueError as error:
            raise InputError(f"channel {topic} message {pose}: {error}", file=where, field=topic) from error
    values = np.stack(columns) if columns else np.empty((0, rows, branches))
    try:
        return HeatMap(
            index_name=axes["index_name"],
            values=values,
            parameter_rad=np.array(axes["parameter_rad"], dtype=float).reshape(rows),
            path_parameter_index=np.array(axes["path_parameter_index"], dtype=np.int64),
            path_branch=np.array(axes["path_branch"], dtype=np.int64),
        )
    except ValueError as error:
        raise InputError(f"channel {topic}_axes is inconsistent: {error}", file=where, field=f"{topic}_axes") from error


def read_archive(path: Path) -> RunRecord:
    """Rebuild the :class:`RunRecord` stored in the archive at ``path``.

    Raises :class:`~pipeline.exceptions.InputError` (file, and the channel in
    ``field``) when the file is truncated or corrupted, a channel is missing or has
    the wrong schema, a message does not match its model, or the archive's
    ``schema_version`` is one this version cannot read.
    """
    where = str(path)
    scan = _scan(Path(path))
    _schema_version(scan, where)
    count = _pose_count(scan, where)
    heatmap_state = scan.metadata.get("heatmap")
    if heatmap_state not in ("present", "absent"):
        raise InputError(
            f"metadata heatmap {heatmap_state!r} is not 'present' or 'absent'", file=where, field="heatmap"
        )
    # Archives written before the clearance heat map have no such key: absent.
    clearance_state = scan.metadata.get("clearance_heatmap", "absent")
    if clearance_state not in ("present", "absent"):
        raise InputError(
            f"metadata clearance_heatmap {clearance_state!r} is not 'present' or 'absent'",
            file=where,
            field="clearance_heatmap",
        )
    present = {
        "/plan/heatmap": heatmap_state == "present",
        "/plan/heatmap_axes": heatmap_state == "present",
        "/plan/clearance_heatmap": clearance_state == "present",
        "/plan/clearance_heatmap_axes": clearance_state == "present",
    }
    got = {
        spec.topic: _channel_messages(scan, spec, count, where)
        for spec in CHANNELS
        if spec.required or present.get(spec.topic, False)
    }
    singles = ("/task", "/robot/urdf", "/plan/config", "/plan/baselines")
    (task,), (robot,), (config,), (baselines,) = (got[topic] for topic in singles)
    positions = [state["position"] for state in got["/robot/joint_states"]]
    if positions != [row["q_rad"] for row in got["/plan/poses"]]:
        raise InputError(
            "channel /robot/joint_states disagrees with /plan/poses q_rad", file=where, field="/robot/joint_states"
        )
    foxglove = [[joint["position"] for joint in state["joints"]] for state in got["/joint_states"]]
    if foxglove != positions:
        raise InputError("channel /joint_states disagrees with /robot/joint_states", file=where, field="/joint_states")
    for index, message in enumerate(got["/plan/tcp"]):
        if message["pose_index"] != index or message["frame_id"] != BASE_FRAME:
            raise InputError(
                f"channel /plan/tcp message {index} has pose_index {message['pose_index']} in frame "
                f"{message['frame_id']!r}; expected {index} in {BASE_FRAME!r}",
                file=where,
                field="/plan/tcp",
            )
    try:
        settings = json_codec.decode(scan.metadata.get("settings", "").encode("utf-8"))
    except ValueError as error:
        raise InputError(f"metadata settings is not JSON: {error}", file=where, field="settings") from error
    summary = {"poses": got["/plan/poses"], "baselines": baselines, **config}
    try:
        return RunRecord(
            task_name=task["name"],
            task_file_sha256=task["file_sha256"],
            task_document=task["document"],
            robot_name=robot["name"],
            urdf=robot["urdf"],
            settings=settings,
            software_version=scan.metadata.get("software_version", ""),
            summary=summary,
            heatmap=_heatmap(got["/plan/heatmap"], got["/plan/heatmap_axes"][0], where, "/plan/heatmap")
            if present["/plan/heatmap"]
            else None,
            joint_torques_nm=np.array([state["effort"] for state in got["/robot/joint_states"]], dtype=float),
            tau_max_nm=np.array(robot["tau_max_nm"], dtype=float),
            tcp_poses=np.array([message["matrix"] for message in got["/plan/tcp"]], dtype=float),
            wrench_base=np.array(
                [message["force_n"] + message["moment_nm"] for message in got["/plan/tcp"]], dtype=float
            ),
            joint_names=tuple(robot["joint_names"]),
            clearance_heatmap=_heatmap(
                got["/plan/clearance_heatmap"], got["/plan/clearance_heatmap_axes"][0], where, "/plan/clearance_heatmap"
            )
            if present["/plan/clearance_heatmap"]
            else None,
        )
    except ValueError as error:
        raise InputError(f"archive contents are inconsistent: {error}", file=where) from error


def read_plan_poses(path: Path) -> list[dict[str, Any]]:
    """The ``/plan/poses`` messages of the archive at ``path``, in path order.

    The file's framing and checksums are verified first, then the messages are
    decoded with :class:`JsonDecoderFactory` and checked against
    :class:`~pipeline.record.summary.PoseRow`; the other channels are not needed.
    Raises
    :class:`~pipeline.exceptions.InputError` as :func:`read_archive` does.
    """
    where = str(path)
    scan = _scan(Path(path))
    _schema_version(scan, where)
    count = _pose_count(scan, where)
    return _channel_messages(scan, CHANNELS_BY_TOPIC["/plan/poses"], count, where)
