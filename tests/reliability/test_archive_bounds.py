"""``plan replay`` and the task loader read with bounds: no hang, no unbounded memory,
no recursion, whatever file they are given.

- a FIFO, a device or a folder given as a task file or an archive is exit 2 at once;
- a large file that is not an MCAP archive (zeros) is refused within a second, from its
  first and last bytes, before any record is read;
- a CRC-valid archive whose JSON nests 10⁵ levels deep is exit 2, not a ``RecursionError``.
"""

from __future__ import annotations

import os
import resource
import subprocess
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from pipeline.exceptions import InputError
from pipeline.record import json_codec, read_archive

from .conftest import PLAN, clean_error, invoke


def _plan(args: list[str], memory_bytes: int = 3 << 30) -> subprocess.CompletedProcess[str]:
    """``plan ARGS`` in a subprocess with an address-space limit and a timeout, so that
    an unbounded read fails the test instead of the machine."""

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))

    try:
        return subprocess.run(
            [str(PLAN), *args], preexec_fn=limit, capture_output=True, text=True, timeout=120, check=False
        )
    except subprocess.TimeoutExpired as error:
        pytest.fail(f"plan {' '.join(args)} hung: {error}")


def test_a_fifo_as_task_file_or_archive_is_exit_2(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    for args in (
        ["run", str(fifo), "--out", str(tmp_path / "run")],
        ["replay", str(fifo), "--out", str(tmp_path / "x.rrd")],
    ):
        result = _plan(args)
        assert clean_error(result.returncode, result.stderr) == [], args
        assert "is a FIFO (named pipe), not a regular file" in result.stderr


def test_a_device_as_archive_is_exit_2() -> None:
    result = _plan(["replay", "/dev/zero", "--out", "/dev/null/x.rrd"])
    assert clean_error(result.returncode, result.stderr) == []
    assert "/dev/zero: the archive is a character device, not a regular file" in result.stderr


def test_a_folder_as_task_file_is_exit_2(tmp_path: Path) -> None:
    result = invoke(["run", str(tmp_path), "--out", str(tmp_path / "run")])
    assert clean_error(result.exit_code, result.stderr) == []
    assert "is a folder, not a regular file" in result.stderr


def test_a_symlink_to_a_fifo_is_refused_in_process(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    link = tmp_path / "plan.mcap"
    link.symlink_to(fifo)
    with pytest.raises(InputError, match="is a FIFO"):
        read_archive(link)


def test_a_large_file_of_zeros_is_refused_within_a_second(tmp_path: Path) -> None:
    zeros = tmp_path / "zeros.mcap"
    with open(zeros, "wb") as stream:
        stream.truncate(200 * 1024 * 1024)  # sparse: 200 MB of zeros without writing them
    start = time.perf_counter()
    with pytest.raises(
        InputError, match="not a valid MCAP file, invalid magic: the file does not start with the MCAP magic"
    ):
        read_archive(zeros)
    assert time.perf_counter() - start < 1.0


def test_an_mcap_magic_on_a_mountain_of_zeros_is_refused_within_a_second(tmp_path: Path, good: Path) -> None:
    fake = tmp_path / "fake.mcap"
    with open(fake, "wb") as stream:
        stream.write(good.read_bytes()[:8])
        stream.truncate(200 * 1024 * 1024)
    start = time.perf_counter()
    with pytest.raises(InputError, match="no footer record and closing magic at the end"):
        read_archive(fake)
    assert time.perf_counter() - start < 1.0


def _with_raw_message(source: Path, target: Path, topic: str, data: bytes) -> Path:
    """A CRC-valid copy of ``source`` whose first ``topic`` message is ``data``."""
    with open(source, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None
        records = list(reader.iter_messages(log_time_order=False))
        documents = [(m.name, dict(m.metadata)) for m in reader.iter_metadata()]
    with open(target, "wb") as out:
        writer = Writer(out, compression=CompressionType.ZSTD, enable_data_crcs=True)
        writer.start()
        ids = {}
        for channel in summary.channels.values():
            schema = summary.schemas[channel.schema_id]
            schema_id = writer.register_schema(schema.name, schema.encoding, schema.data)
            ids[channel.id] = writer.register_channel(channel.topic, channel.message_encoding, schema_id)
        for _, channel, message in records:
            body = data if channel.topic == topic and message.sequence == 0 else message.data
            writer.add_message(ids[channel.id], message.log_time, body, message.publish_time, message.sequence)
        for name, values in documents:
            writer.add_metadata(name, values)
        writer.finish()
    return target


@pytest.mark.parametrize("topic", ["/task", "/plan/poses", "/plan/config"])
def test_deeply_nested_json_in_a_valid_archive_is_exit_2(topic: str, tmp_path: Path, good: Path) -> None:
    deep = b'{"name": ' + b"[" * 100_000 + b"]" * 100_000 + b"}"
    archive = _with_raw_message(good, tmp_path / "deep.mcap", topic, deep)
    out = tmp_path / "deep.rrd"
    result = invoke(["replay", str(archive), "--out", str(out)])
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    assert clean_error(result.exit_code, result.stderr) == []
    assert f"channel {topic} message 0 is not valid JSON" in result.stderr and "nests deeper" in result.stderr
    assert not out.exists()


def test_moderately_nested_json_is_refused_by_the_depth_bound() -> None:
    with pytest.raises(ValueError, match="nests deeper than the limit of 32 levels"):
        json_codec.decode(b"[" * 40 + b"]" * 40)
    assert json_codec.decode(b"[" * 30 + b"]" * 30) is not None
