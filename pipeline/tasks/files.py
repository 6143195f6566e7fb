"""Reading input files safely: regular files only, never more than a limit.

:func:`open_regular` refuses FIFOs, sockets, devices and folders before reading (a FIFO
without a writer cannot hang the reader); :func:`read_limited` reads at most a limit of
bytes. Every problem raises :class:`~pipeline.exceptions.InputError` naming the file.
Task and study files and MCAP archives are read through these.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import BinaryIO

from pipeline.exceptions import InputError

MAX_BYTES = 1_048_576  # a task file of 10,000 poses is about 1 MB


def open_regular(path: str | Path, what: str = "file") -> BinaryIO:
    """``path`` opened for binary reading, refusing anything but a regular file.

    Symbolic links are followed; a FIFO, socket, device or folder raises
    :class:`InputError` at once (it is opened non-blocking and checked with ``fstat``
    on the open descriptor, so a FIFO without a writer cannot hang the reader and
    nothing can be swapped in between the check and the read).
    """
    source = str(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as error:
        raise InputError(f"cannot read the {what}: {error.strerror or error}", file=source) from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode):
        os.close(fd)
        kind = _FILE_KINDS.get(stat.S_IFMT(info.st_mode), "not a regular file")
        raise InputError(f"the {what} is {kind}, not a regular file; give the path of a file", file=source)
    os.set_blocking(fd, True)
    return os.fdopen(fd, "rb")


_FILE_KINDS = {
    stat.S_IFIFO: "a FIFO (named pipe)",
    stat.S_IFCHR: "a character device",
    stat.S_IFBLK: "a block device",
    stat.S_IFSOCK: "a socket",
    stat.S_IFDIR: "a folder",
}


def read_limited(path: str | Path, limit: int = MAX_BYTES, what: str = "file") -> bytes:
    """The bytes of the regular file at ``path`` (see :func:`open_regular`); raises
    :class:`InputError` if it is not one, unreadable or larger than ``limit`` bytes."""
    source = str(path)
    with open_regular(path, what) as stream:
        try:
            raw = stream.read(limit + 1)
        except OSError as error:
            raise InputError(f"cannot read the {what}: {error.strerror or error}", file=source) from None
    if len(raw) > limit:
        raise InputError(f"the {what} is larger than the limit of {limit} bytes", file=source)
    return raw
