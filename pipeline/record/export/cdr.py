"""CDR serialisation of the two ROS 2 messages the ``ros2`` export writes.

Little-endian plain CDR (XCDR1, encapsulation ``CDR_LE``: the 4 bytes ``00 01 00 00``),
as rosbag2 and ``mcap-ros2-support`` write it: every primitive aligned to its own size,
counted from the end of the encapsulation header; a string is its ``uint32`` length
including the terminating NUL, its UTF-8 bytes and the NUL; a sequence is its ``uint32``
length and its elements. The messages are ``sensor_msgs/msg/JointState`` and
``trajectory_msgs/msg/JointTrajectory`` (definitions in :mod:`pipeline.record.export.ros2`);
times are ``(sec, nanosec)`` pairs, angles rad, velocities rad/s, accelerations rad/s²,
efforts N·m. Arrays are written as whole ``float64`` blocks, not value by value.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

import numpy as np

from pipeline.types import FloatArray

_ENCAPSULATION = b"\x00\x01\x00\x00"
_UINT32 = struct.Struct("<I")
_TIME = struct.Struct("<iI")


class CdrBuffer:
    """The bytes of one CDR message, built field by field."""

    def __init__(self) -> None:
        self._parts: list[bytes] = [_ENCAPSULATION]
        self._size = 0  # bytes after the encapsulation header

    def _put(self, data: bytes) -> None:
        self._parts.append(data)
        self._size += len(data)

    def _align(self, size: int) -> None:
        padding = -self._size % size
        if padding:
            self._put(b"\0" * padding)

    def uint32(self, value: int) -> None:
        """A ``uint32`` (a sequence length)."""
        self._align(4)
        self._put(_UINT32.pack(value))

    def time(self, sec: int, nanosec: int) -> None:
        """A ``builtin_interfaces/Time`` or ``Duration``: ``int32 sec``, ``uint32 nanosec``."""
        self._align(4)
        self._put(_TIME.pack(sec, nanosec))

    def string(self, text: str) -> None:
        """A ``string``."""
        data = text.encode("utf-8")
        self.uint32(len(data) + 1)
        self._put(data + b"\0")

    def strings(self, texts: Sequence[str]) -> None:
        """A ``string[]``."""
        self.uint32(len(texts))
        for text in texts:
            self.string(text)

    def float64s(self, data: bytes) -> None:
        """A ``float64[]`` given as its little-endian bytes (8 per value)."""
        self.uint32(len(data) // 8)
        if data:
            self._align(8)
            self._put(data)

    def header(self, sec: int, nanosec: int, frame_id: str) -> None:
        """A ``std_msgs/Header``: stamp and frame."""
        self.time(sec, nanosec)
        self.string(frame_id)

    def data(self) -> bytes:
        """The message's bytes, encapsulation header first."""
        return b"".join(self._parts)


def _rows(values: FloatArray) -> list[bytes]:
    """Each row of ``values`` (N, n) as little-endian ``float64`` bytes."""
    block = np.ascontiguousarray(values, dtype="<f8").tobytes()
    width = 8 * values.shape[1]
    if width == 0:
        return [b""] * values.shape[0]
    return [block[i : i + width] for i in range(0, len(block), width)]


def joint_states(
    stamps: Sequence[tuple[int, int]],
    frame_id: str,
    names: Sequence[str],
    position_rad: FloatArray,
    velocity_rad_s: FloatArray,
    effort_nm: FloatArray,
) -> list[bytes]:
    """One ``sensor_msgs/msg/JointState`` per row of the ``(P, n)`` arrays, stamped ``stamps[p]``."""
    rows = zip(stamps, _rows(position_rad), _rows(velocity_rad_s), _rows(effort_nm), strict=True)
    out = []
    for (sec, nanosec), position, velocity, effort in rows:
        buffer = CdrBuffer()
        buffer.header(sec, nanosec, frame_id)
        buffer.strings(names)
        buffer.float64s(position)
        buffer.float64s(velocity)
        buffer.float64s(effort)
        out.append(buffer.data())
    return out


def joint_trajectory(
    stamp: tuple[int, int],
    frame_id: str,
    names: Sequence[str],
    position_rad: FloatArray,
    velocity_rad_s: FloatArray,
    acceleration_rad_s2: FloatArray,
    time_from_start: Sequence[tuple[int, int]],
) -> bytes:
    """A ``trajectory_msgs/msg/JointTrajectory`` of the ``(N, n)`` points, no efforts."""
    buffer = CdrBuffer()
    buffer.header(*stamp, frame_id)
    buffer.strings(names)
    buffer.uint32(len(time_from_start))
    points = zip(_rows(position_rad), _rows(velocity_rad_s), _rows(acceleration_rad_s2), time_from_start, strict=True)
    for position, velocity, acceleration, (sec, nanosec) in points:
        buffer.float64s(position)
        buffer.float64s(velocity)
        buffer.float64s(acceleration)
        buffer.float64s(b"")  # effort
        buffer.time(sec, nanosec)
    return buffer.data()
