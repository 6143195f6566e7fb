"""Build doctored (but well-formed) archives from a good one, for the hostile-archive tests."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

MessageEdit = Callable[[str, int, dict[str, Any]], dict[str, Any] | None]  # None: drop the message


def rewrite(
    source: Path,
    target: Path,
    *,
    drop_topics: tuple[str, ...] = (),
    schema_names: dict[str, str] | None = None,
    message_encoding: dict[str, str] | None = None,
    metadata: dict[str, str | None] | None = None,
    edit: MessageEdit | None = None,
    drop_sequences: dict[str, int] | None = None,
) -> Path:
    """Copy ``source`` to ``target`` with topics dropped, schemas renamed (by topic),
    channel encodings changed, metadata keys set or removed (``None``), messages
    edited ``(topic, sequence, message) -> message`` (``None`` drops the message) or one
    sequence of a topic dropped."""
    with open(source, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None  # the source is a good archive written by the project
        plan_metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        records = list(reader.iter_messages(log_time_order=False))
    with open(target, "wb") as out:
        writer = Writer(out, compression=CompressionType.ZSTD)
        writer.start()
        ids: dict[int, int] = {}
        for channel in summary.channels.values():
            if channel.topic in drop_topics:
                continue
            schema = summary.schemas[channel.schema_id]
            name = (schema_names or {}).get(channel.topic, schema.name)
            schema_id = writer.register_schema(name=name, encoding=schema.encoding, data=schema.data)
            encoding = (message_encoding or {}).get(channel.topic, channel.message_encoding)
            ids[channel.id] = writer.register_channel(channel.topic, encoding, schema_id)
        for _, channel, message in records:
            if channel.id not in ids or (drop_sequences or {}).get(channel.topic) == message.sequence:
                continue
            data = message.data
            if edit is not None:
                edited = edit(channel.topic, message.sequence, json.loads(data))
                if edited is None:
                    continue
                data = json.dumps(edited).encode()
            writer.add_message(ids[channel.id], message.log_time, data, message.publish_time, message.sequence)
        for name, values in plan_metadata.items():
            for key, value in (metadata or {}).items():
                if value is None:
                    values.pop(key, None)
                else:
                    values[key] = value
            writer.add_metadata(name, values)
        writer.finish()
    return target
