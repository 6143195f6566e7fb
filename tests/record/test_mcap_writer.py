"""ArchiveWriter: the bytes of mcap's own Writer for the same calls, whatever the messages and chunking."""

from __future__ import annotations

import io
import threading
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.writer import CompressionType, Writer

from pipeline.record.channels import CHANNELS_BY_TOPIC, POSE_PERIOD_NS, schema_bytes
from pipeline.record.mcap_archive import METADATA_NAME, archive_metadata, read_archive, write_archive
from pipeline.record.mcap_writer import ArchiveWriter
from pipeline.record.messages import archive_topics, encoded_messages
from pipeline.record.run_record import RunRecord
from tests.record.conftest import build_record

_MESSAGES = st.lists(
    st.tuples(
        st.integers(0, 2),  # channel (of three)
        st.integers(0, 2**32 - 1),  # sequence
        st.integers(0, 2**40),  # log time, in any order
        st.binary(max_size=300),
    ),
    max_size=60,
)


def _both(messages: list[tuple[int, int, int, bytes]], chunk_size: int, metadata_at: int) -> tuple[bytes, bytes]:
    """The file of mcap's Writer and of ArchiveWriter for the same schema, channels, messages and metadata."""
    reference, ours = io.BytesIO(), io.BytesIO()
    mcap_writer = Writer(reference, chunk_size=chunk_size, compression=CompressionType.ZSTD, enable_data_crcs=True)
    with ArchiveWriter(ours, chunk_size=chunk_size) as writer:
        for target in (mcap_writer, writer):
            target.start(profile="", library="plan test")
            schema = target.register_schema(name="pipeline.Test", encoding="jsonschema", data=b'{"type":"object"}')
            channels = [target.register_channel(topic=f"/t{i}", message_encoding="json", schema_id=schema)
                        for i in range(3)]  # fmt: skip
            for number, (channel, sequence, time_ns, data) in enumerate(messages):
                if number == metadata_at:
                    target.add_metadata("plan", {"a": "1", "é": "ü"})
                if target is writer:
                    writer.add_message(channels[channel], sequence, time_ns, data)
                else:
                    mcap_writer.add_message(channels[channel], time_ns, data, time_ns, sequence)
            if metadata_at >= len(messages):
                target.add_metadata("plan", {"a": "1"})
            target.finish()
    return reference.getvalue(), ours.getvalue()


@settings(max_examples=60, deadline=None)
@given(messages=_MESSAGES, chunk_size=st.sampled_from([1, 200, 1000, 1 << 20]), metadata_at=st.integers(0, 70))
def test_the_file_is_mcaps_byte_for_byte(
    messages: list[tuple[int, int, int, bytes]], chunk_size: int, metadata_at: int
) -> None:
    reference, ours = _both(messages, chunk_size, metadata_at)
    assert ours == reference


def test_many_chunks_pending_compression_are_written_in_order() -> None:
    # 2,000 messages in chunks of about 1 kB: far more chunks than the writer keeps pending
    messages = [(i % 3, i, i * 1000, (b'{"pose":%d,"x":' % i) + bytes(400) + b"}") for i in range(2000)]
    reference, ours = _both(messages, 1000, 1000)
    assert ours == reference


def _reference_archive(record: RunRecord) -> bytes:
    """The archive as mcap's Writer writes the same schemas, channels, messages and metadata."""
    out = io.BytesIO()
    writer = Writer(out, compression=CompressionType.ZSTD, enable_data_crcs=True)
    writer.start(profile="", library=f"plan {record.software_version}")
    schema_ids: dict[str, int] = {}
    channel_ids: dict[str, int] = {}
    for topic in archive_topics(record):
        spec = CHANNELS_BY_TOPIC[topic]
        if spec.schema_name not in schema_ids:
            schema_ids[spec.schema_name] = writer.register_schema(
                name=spec.schema_name, encoding="jsonschema", data=schema_bytes(spec.model)
            )
        channel_ids[topic] = writer.register_channel(
            topic=topic, message_encoding="json", schema_id=schema_ids[spec.schema_name]
        )
    for topic, index, data in encoded_messages(record):
        time_ns = index * POSE_PERIOD_NS
        writer.add_message(
            channel_id=channel_ids[topic], log_time=time_ns, publish_time=time_ns, sequence=index, data=data
        )
    writer.add_metadata(METADATA_NAME, archive_metadata(record))
    writer.finish()
    return out.getvalue()


@pytest.mark.parametrize("clearance", [False, True])
def test_a_run_archive_is_mcaps_byte_for_byte(clearance: bool, tmp_path: Path) -> None:
    record = build_record(poses=300, with_clearance_heatmap=clearance)  # several chunks
    path = write_archive(tmp_path / "plan.mcap", record)
    assert path.read_bytes() == _reference_archive(record)
    assert read_archive(path).pose_count == record.pose_count


class _FailingStream(io.BytesIO):
    def __init__(self, after: int) -> None:
        super().__init__()
        self.after = after

    def write(self, data: bytes) -> int:  # type: ignore[override]
        if self.tell() + len(data) > self.after:
            raise OSError(28, "No space left on device")
        return super().write(data)


def test_a_stream_error_is_raised_and_stops_the_worker() -> None:
    stream = _FailingStream(after=5000)
    with pytest.raises(OSError, match="No space left"), ArchiveWriter(stream, chunk_size=500) as writer:
        writer.start(profile="", library="plan test")
        channel = writer.register_channel(topic="/t", message_encoding="json", schema_id=0)
        for i in range(1000):
            writer.add_message(channel, i, i, bytes(range(256)))
        writer.finish()
    assert not [thread for thread in threading.enumerate() if thread.name.startswith("mcap-zstd")]
