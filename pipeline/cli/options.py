"""Typer argument and option types shared by several commands, and their checks."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from pipeline.exceptions import InputError

TaskPath = Annotated[Path, typer.Argument(help="Task file (YAML); degrees at this edge, see docs/task-format.md.")]
QuietOption = Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")]
SpeedOption = Annotated[
    float,
    typer.Option(help="Fraction of the joint velocity and acceleration limits the ros2 trajectory is timed at."),
]


def check_speed(speed: float) -> None:
    """Raise :class:`InputError` unless ``speed`` (a fraction of the joint limits) is in (0, 1]."""
    if not (math.isfinite(speed) and 0.0 < speed <= 1.0):
        raise InputError(f"speed must be a fraction in (0, 1], got {speed}", field="--speed")


def memory_limit_bytes(gib: float | None) -> int | None:
    """``--max-memory-gib`` in bytes (``None``: the memory available); raises :class:`InputError` unless positive."""
    if gib is None:
        return None
    if not (math.isfinite(gib) and gib > 0.0):
        raise InputError(f"the memory limit must be a positive number of GiB, got {gib}", field="--max-memory-gib")
    return int(gib * 2**30)
