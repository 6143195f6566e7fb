"""Reading input files: the size limit, missing files and what is not a regular file."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from pipeline.exceptions import InputError
from pipeline.tasks.files import MAX_BYTES, read_limited


def test_size_limit_of_files(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_text("a: " + "x" * MAX_BYTES + "\n", encoding="utf-8")
    with pytest.raises(InputError, match=f"big.yaml: the file is larger than the limit of {MAX_BYTES} bytes"):
        read_limited(path)
    small = tmp_path / "small.yaml"
    small.write_bytes(b"a: 1\n")
    assert read_limited(small) == b"a: 1\n"
    assert read_limited(small, limit=5) == b"a: 1\n"  # exactly at the limit is allowed


def test_unreadable_file_is_an_input_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"missing\.yaml: cannot read the file"):
        read_limited(tmp_path / "missing.yaml")
    with pytest.raises(InputError, match="the file is a folder, not a regular file"):
        read_limited(tmp_path)


def test_a_fifo_is_refused_without_blocking(tmp_path: Path) -> None:
    fifo = tmp_path / "task.yaml"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match=r"the file is a FIFO \(named pipe\), not a regular file"):
        read_limited(fifo)
