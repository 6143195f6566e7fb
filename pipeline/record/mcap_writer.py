"""A chunked MCAP writer for archives of many small messages, with zstd compression in a worker thread.

The file is the one ``mcap.writer.Writer(stream, compression=CompressionType.ZSTD,
enable_data_crcs=True)`` of mcap 1.6 writes for the same calls, byte for byte (1 MiB
chunks, zstd level 3, every index, the statistics, the summary offsets, all CRCs):
``tests/record/test_mcap_writer.py`` compares the two. Two things differ in how it gets
there:

- a message costs one ``struct.pack`` of its record header and a few list appends
  (``mcap``'s writer builds a ``Message`` object and writes its fields one by one);
- a full chunk is compressed (and its CRC taken) by a worker thread while the next
  chunk is filled: ``zstandard`` and ``zlib`` release the GIL, so on a second core the
  compression no longer adds to the writing time. Chunks are written to the stream in
  order as soon as they are compressed; at most :data:`PENDING_CHUNKS` wait at once.

The records other than messages, chunks and message indexes are written with
``mcap.records``.
"""

from __future__ import annotations

import struct
import zlib
from collections import deque
from concurrent.futures import Future, ThreadPoolExecutor
from typing import BinaryIO

import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    McapRecord,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

MAGIC = b"\x89MCAP0\r\n"
CHUNK_BYTES = 1 << 20  # a chunk is closed once its records pass this size (mcap's default)
ZSTD_LEVEL = 3  # zstandard.compress's default, which mcap's writer uses
COMPRESSION = "zstd"
PENDING_CHUNKS = 4  # compressed chunks held before the writer waits for the oldest (4 MiB uncompressed)
_MESSAGE_HEAD = struct.Struct("<BQHIQQ")  # opcode, record length, channel, sequence, log time, publish time
_MESSAGE_FIELDS = 2 + 4 + 8 + 8
_RECORD_HEAD = 1 + 8  # opcode and record length


def _record(record: McapRecord) -> bytes:
    builder = RecordBuilder()
    record.write(builder)
    data: bytes = builder.end()
    return data


def _compressed(data: bytes) -> tuple[bytes, int]:
    """``data`` compressed as one zstd frame, and the CRC-32 of ``data`` (in the worker thread)."""
    return zstandard.ZstdCompressor(level=ZSTD_LEVEL).compress(data), zlib.crc32(data)


class _OpenChunk:
    """The records of the chunk being filled, with each channel's message index."""

    def __init__(self) -> None:
        self.parts: list[bytes] = []
        self.size = 0
        self.messages = 0
        self.start_time = 0
        self.end_time = 0
        self.indexes: dict[int, list[int]] = {}  # channel -> flat (log time, offset in the chunk) pairs


class _ClosedChunk:
    """A chunk handed to the worker: its compression, times and message indexes."""

    def __init__(self, chunk: _OpenChunk, data: bytes, compressed: Future[tuple[bytes, int]]) -> None:
        self.compressed = compressed
        self.start_time, self.end_time = chunk.start_time, chunk.end_time
        self.uncompressed_size = len(data)
        self.indexes = chunk.indexes


class ArchiveWriter:
    """Writes an MCAP file to ``stream``, from its current position (offsets in the file count from there).

    Call :meth:`start`, register schemas and channels, add messages and metadata, then
    :meth:`finish`; :meth:`close` (or the ``with`` block) stops the worker thread, also
    when writing failed. Exceptions of the worker (an out-of-memory compression) and of
    the stream (a full disk) are raised from the call that meets them.
    """

    def __init__(self, stream: BinaryIO, chunk_size: int = CHUNK_BYTES) -> None:
        self._stream = stream
        self._chunk_size = chunk_size
        self._data_crc = 0
        self._offset = 0  # bytes written so far (the stream's tell() would flush it at every chunk)
        self._chunk = _OpenChunk()
        self._pending: deque[_ClosedChunk] = deque()
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="mcap-zstd")
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._message_counts: dict[int, int] = {}
        self._message_count = 0
        self._start_time = 0
        self._end_time = 0
        self._chunk_count = 0

    def __enter__(self) -> ArchiveWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Stop the worker thread (pending compressions are dropped when the archive was not finished)."""
        self._worker.shutdown(wait=True, cancel_futures=True)

    def _write(self, data: bytes, *, data_section: bool = True) -> None:
        """Write ``data``; in the data section its CRC is taken."""
        if data_section:
            self._data_crc = zlib.crc32(data, self._data_crc)
        self._stream.write(data)
        self._offset += len(data)

    def start(self, profile: str, library: str) -> None:
        """The magic and the header record."""
        self._write(MAGIC + _record(Header(profile, library)))

    def _add_to_chunk(self, record: bytes) -> None:
        self._chunk.parts.append(record)
        self._chunk.size += len(record)
        self._close_chunk_if_full()

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Register a schema (written into the open chunk); its id (1, 2, …)."""
        schema = Schema(id=len(self._schemas) + 1, data=data, encoding=encoding, name=name)
        self._schemas.append(schema)
        self._add_to_chunk(_record(schema))
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int) -> int:
        """Register a channel without metadata (written into the open chunk); its id (1, 2, …)."""
        channel = Channel(
            id=len(self._channels) + 1, topic=topic, message_encoding=message_encoding, schema_id=schema_id, metadata={}
        )
        self._channels.append(channel)
        self._add_to_chunk(_record(channel))
        return channel.id

    def add_message(self, channel_id: int, sequence: int, log_time: int, data: bytes) -> None:
        """Add a message stamped ``log_time`` (ns; also its publish time) to the open chunk."""
        chunk = self._chunk
        if chunk.messages == 0:
            chunk.start_time = chunk.end_time = log_time
        elif log_time < chunk.start_time:
            chunk.start_time = log_time
        elif log_time > chunk.end_time:
            chunk.end_time = log_time
        index = chunk.indexes.get(channel_id)
        if index is None:
            index = chunk.indexes[channel_id] = []
        index += (log_time, chunk.size)
        chunk.parts += (_MESSAGE_HEAD.pack(Opcode.MESSAGE, _MESSAGE_FIELDS + len(data), channel_id, sequence,
                                           log_time, log_time), data)  # fmt: skip
        chunk.size += _RECORD_HEAD + _MESSAGE_FIELDS + len(data)
        chunk.messages += 1
        if self._message_count == 0:
            self._start_time = self._end_time = log_time
        elif log_time < self._start_time:
            self._start_time = log_time
        elif log_time > self._end_time:
            self._end_time = log_time
        self._message_count += 1
        self._message_counts[channel_id] = self._message_counts.get(channel_id, 0) + 1
        if chunk.size > self._chunk_size:
            self._close_chunk()

    def _close_chunk_if_full(self) -> None:
        if self._chunk.size > self._chunk_size:
            self._close_chunk()

    def _close_chunk(self) -> None:
        """Hand the open chunk to the worker (nothing when it holds no message) and write what is compressed."""
        chunk = self._chunk
        if chunk.messages == 0:
            return
        data = b"".join(chunk.parts)
        self._pending.append(_ClosedChunk(chunk, data, self._worker.submit(_compressed, data)))
        self._chunk = _OpenChunk()
        self._chunk_count += 1
        while self._pending and (len(self._pending) > PENDING_CHUNKS or self._pending[0].compressed.done()):
            self._write_chunk(self._pending.popleft())

    def _drain(self) -> None:
        while self._pending:
            self._write_chunk(self._pending.popleft())

    def _write_chunk(self, chunk: _ClosedChunk) -> None:
        """The chunk record, then its message indexes, and its entry of the chunk index."""
        compressed, crc = chunk.compressed.result()
        start = self._offset
        name = COMPRESSION.encode()
        head = struct.pack(
            f"<BQQQQII{len(name)}sQ",
            Opcode.CHUNK,
            8 + 8 + 8 + 4 + 4 + len(name) + 8 + len(compressed),
            chunk.start_time,
            chunk.end_time,
            chunk.uncompressed_size,
            crc,
            len(name),
            name,
            len(compressed),
        )
        self._write(head)
        self._write(compressed)
        indexes_start = start + len(head) + len(compressed)
        offsets: dict[int, int] = {}
        records: list[bytes] = []
        written = 0
        for channel_id, pairs in chunk.indexes.items():
            offsets[channel_id] = indexes_start + written
            body = struct.pack(f"<HI{len(pairs)}Q", channel_id, 8 * len(pairs), *pairs)
            records.append(struct.pack("<BQ", Opcode.MESSAGE_INDEX, len(body)) + body)
            written += _RECORD_HEAD + len(body)
        self._write(b"".join(records))
        self._chunk_indexes.append(
            ChunkIndex(
                message_start_time=chunk.start_time,
                message_end_time=chunk.end_time,
                chunk_start_offset=start,
                chunk_length=len(head) + len(compressed),
                message_index_offsets=offsets,
                message_index_length=written,
                compression=COMPRESSION,
                compressed_size=len(compressed),
                uncompressed_size=chunk.uncompressed_size,
            )
        )

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """A metadata record, written after the chunks closed so far (the open one stays open)."""
        self._drain()
        offset = self._offset
        record = _record(Metadata(name=name, metadata=data))
        self._write(record)
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=len(record), name=name))

    def finish(self) -> None:
        """Close the last chunk, write the data end, the summary, the footer and the closing magic."""
        self._close_chunk()
        self._drain()
        self._write(_record(DataEnd(self._data_crc)))
        summary_start = self._offset
        statistics = Statistics(
            attachment_count=0,
            channel_count=len(self._channels),
            channel_message_counts=self._message_counts,
            chunk_count=self._chunk_count,
            message_count=self._message_count,
            message_end_time=self._end_time,
            message_start_time=self._start_time,
            metadata_count=len(self._metadata_indexes),
            schema_count=len(self._schemas),
        )
        groups: list[tuple[Opcode, list[McapRecord]]] = [
            (Opcode.SCHEMA, list(self._schemas)),
            (Opcode.CHANNEL, list(self._channels)),
            (Opcode.STATISTICS, [statistics]),
            (Opcode.CHUNK_INDEX, list(self._chunk_indexes)),
            (Opcode.ATTACHMENT_INDEX, []),
            (Opcode.METADATA_INDEX, list(self._metadata_indexes)),
        ]
        summary = bytearray()
        offsets = []
        for opcode, records in groups:
            group = b"".join(_record(record) for record in records)
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + len(summary),
                                         group_length=len(group)))  # fmt: skip
            summary += group
        summary_offset_start = summary_start + len(summary)
        summary += b"".join(_record(offset) for offset in offsets)
        footer_head = struct.pack("<BQQQ", Opcode.FOOTER, 8 + 8 + 4, summary_start, summary_offset_start)
        summary_crc = zlib.crc32(footer_head, zlib.crc32(summary))
        self._write(bytes(summary), data_section=False)
        self._write(_record(Footer(summary_start, summary_offset_start, summary_crc)) + MAGIC, data_section=False)
