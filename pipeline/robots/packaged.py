"""The URDF files shipped in ``pipeline/robots/data``: one per registered robot.

Each is :func:`pipeline.robots.urdf.arm_urdf` of the robot with its default mass set
and no tool. Regenerate them after changing a model with
``python -m pipeline.robots.packaged``.
"""

from __future__ import annotations

from pathlib import Path

from pipeline.exceptions import UnknownNameError
from pipeline.robots import ROBOTS
from pipeline.robots.urdf import arm_urdf

DATA_DIR = Path(__file__).resolve().parent / "data"


def packaged_urdf(name: str) -> Path:
    """Path of the shipped URDF of the robot registered as ``name``."""
    if name not in ROBOTS:
        raise UnknownNameError("robot", name, sorted(ROBOTS))
    return DATA_DIR / f"{name}.urdf"


def write_packaged_urdfs(directory: Path = DATA_DIR) -> list[Path]:
    """Write every registered robot's URDF into ``directory``; returns the paths written."""
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, robot in sorted(ROBOTS.items()):
        path = directory / f"{name}.urdf"
        path.write_text(arm_urdf(robot), encoding="utf-8")
        written.append(path)
    return written


if __name__ == "__main__":
    for written_path in write_packaged_urdfs():
        print(written_path)
