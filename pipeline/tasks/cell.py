"""The cell of a task file and the tool's collision mesh: obstacles and meshes read from files.

Obstacle poses are placed in their frame and expressed in the robot's base frame (m);
mesh files are found relative to the task file (the working folder for in-memory tasks).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from pipeline.robots.model import ToolMesh
from pipeline.tasks.documents import MeshShapeModel, ObstacleModel, TaskDocument
from pipeline.tasks.environment import Environment, Obstacle, ObstacleKind, load_mesh
from pipeline.tasks.frames import frame_pose
from pipeline.tasks.locate import Locator, field_path
from pipeline.tasks.poses import frozen
from pipeline.tasks.safe_yaml import YamlPath
from pipeline.types import FloatArray


def environment_of(
    model: TaskDocument, planar: bool, frames: Mapping[str, FloatArray], locate: Locator
) -> Environment | None:
    """The cell of the ``environment`` section (obstacle poses in the base frame), ``None`` without one."""
    if model.environment is None:
        return None
    if planar:
        raise locate.error(f"{model.robot} has no collision model: remove environment", ("environment",))
    obstacles: list[Obstacle] = []
    first_line: dict[str, int | None] = {}
    for index, spec in enumerate(model.environment):
        path: YamlPath = ("environment", index)
        line = locate.doc.line_of(path)
        if spec.name in first_line:
            raise locate.error(f"duplicate obstacle name {spec.name!r} (first on line {first_line[spec.name]})",
                             path + ("name",))  # fmt: skip
        first_line[spec.name] = line
        frame = frame_pose(frames, spec.frame, path + ("frame",), locate.relocate)
        obstacles.append(_obstacle(spec, path, line, frame, locate))
    return Environment(tuple(obstacles))


def _obstacle(spec: ObstacleModel, path: YamlPath, line: int | None, frame: FloatArray, locate: Locator) -> Obstacle:
    local = np.eye(4)
    local[:3, :3] = spec.rotation()
    local[:3, 3] = spec.position_m
    pose = frame @ local
    allowed = frozenset(spec.allowed_contacts) | ({"tool"} if spec.workpiece else frozenset())
    obstacle = functools.partial(Obstacle, name=spec.name, pose=frozen(pose), allowed=allowed, line=line)
    if spec.box is not None:
        return obstacle(kind=ObstacleKind.BOX, size_m=tuple(spec.box.size_m))
    if spec.cylinder is not None:
        return obstacle(kind=ObstacleKind.CYLINDER, size_m=(spec.cylinder.radius_m, spec.cylinder.length_m))
    if spec.sphere is not None:
        return obstacle(kind=ObstacleKind.SPHERE, size_m=(spec.sphere.radius_m,))
    if spec.halfspace is not None:
        return obstacle(kind=ObstacleKind.HALFSPACE, size_m=())
    mesh = spec.mesh
    if mesh is None:
        raise ValueError("a validated obstacle has exactly one shape")
    base = Path(locate.doc.source).parent if locate.doc.source != "<memory>" else Path.cwd()
    file = base / mesh.file
    field = field_path(path + ("mesh", "file"))
    vertices, triangles = load_mesh(file, mesh.scale, locate.doc.source, locate.doc.line_of(path + ("mesh", "file")),
                                    field)  # fmt: skip
    return obstacle(
        kind=ObstacleKind.MESH, size_m=(), vertices_m=frozen(vertices), triangles=triangles, mesh_file=str(file)
    )


def tool_mesh(mesh: MeshShapeModel | None, locate: Locator) -> ToolMesh | None:
    """The tool's collision mesh read from its file (relative to the task file), or ``None``."""
    if mesh is None:
        return None
    base = Path(locate.doc.source).parent if locate.doc.source != "<memory>" else Path.cwd()
    file = base / mesh.file
    path = ("tool", "collision", "file")
    vertices, triangles = load_mesh(file, mesh.scale, locate.doc.source, locate.doc.line_of(path), field_path(path))
    return ToolMesh(
        vertices_m=tuple((float(x), float(y), float(z)) for x, y, z in vertices),
        triangles=tuple((int(i), int(j), int(k)) for i, j, k in triangles),
        file=str(file),
    )
