"""Robot models, chosen by name through a small registry."""

from __future__ import annotations

from pipeline.exceptions import UnknownNameError
from pipeline.robots.iiwa import IIWA7, IIWA14
from pipeline.robots.model import MassSet, SerialArm, Tool

ROBOTS: dict[str, SerialArm] = {robot.name: robot for robot in (IIWA14, IIWA7)}


def get_robot(name: str) -> SerialArm:
    """The SRS arm registered as ``name``; lists the valid names when unknown."""
    try:
        return ROBOTS[name]
    except KeyError:
        raise UnknownNameError("robot", name, sorted(ROBOTS)) from None


__all__ = ["ROBOTS", "MassSet", "SerialArm", "Tool", "get_robot"]
