"""Task-file loading: a YAML task file as the :class:`~pipeline.tasks.model.Task` the planner reads.

:func:`load_task` and :func:`parse_task` read a YAML task file (format:
``docs/task-format.md``; schema: ``schemas/task.schema.json``). Every problem a
person can cause raises :class:`~pipeline.exceptions.InputError` (or a subclass)
naming the file, the line, the pose and the field path, e.g.
``tasks/holes.yaml:61, pose 'hole-*', field 'poses[0].wrench.force_n[2]': must be a
finite number ...`` (``hole-*``: the poses a ``generate:`` entry makes).
Reachability is not checked here; the sampler reports it using :attr:`TaskPose.line`.

Loading runs in stages, one module each: the document models validate the file
(:mod:`~pipeline.tasks.documents`), problems are located by :mod:`~pipeline.tasks.locate`,
poses are expanded by :mod:`~pipeline.tasks.poses`, the robot is resolved and checked by
:mod:`~pipeline.tasks.robot_checks`, the cell is read by :mod:`~pipeline.tasks.cell`
and degrees become radians in :mod:`~pipeline.tasks.conversion`. This module also
names the task stage's public types (``__all__``), defined in :mod:`~pipeline.tasks.model`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

from pydantic import ValidationError

from pipeline.robots.planar3 import PlanarArm
from pipeline.tasks.cell import environment_of
from pipeline.tasks.conversion import path_limits, redundancy_sampling, unit_warnings
from pipeline.tasks.documents import TaskDocument
from pipeline.tasks.files import read_limited
from pipeline.tasks.frames import resolve_frames
from pipeline.tasks.locate import Locator, TaskValidationError, field_path
from pipeline.tasks.model import (
    Objective,
    ObjectiveKind,
    Parameterisation,
    PathLimits,
    PlanMode,
    PoseKind,
    RedundancySampling,
    Robot,
    Task,
    TaskPose,
    WrenchFrame,
)
from pipeline.tasks.poses import expand_poses
from pipeline.tasks.robot_checks import (
    MAX_TCP_DISTANCE_M,
    PLANAR_ROBOTS,
    check_mode,
    objective_of,
    planar_setup,
    resolve_robot,
    serial_setup,
)
from pipeline.tasks.safe_yaml import YamlDocument, document_from_data, load_yaml

__all__ = [
    "MAX_TCP_DISTANCE_M",
    "PLANAR_ROBOTS",
    "Objective",
    "ObjectiveKind",
    "Parameterisation",
    "PathLimits",
    "PlanMode",
    "PoseKind",
    "RedundancySampling",
    "Robot",
    "Task",
    "TaskPose",
    "TaskValidationError",
    "WrenchFrame",
    "build_task",
    "field_path",
    "load_task",
    "parse_task",
    "task_from_dict",
]


def load_task(path: str | Path) -> Task:
    """Read, validate and convert the task file at ``path`` (see the module doc)."""
    return build_task(load_yaml(read_limited(path), str(path)))


def parse_task(text: str, source: str = "<memory>") -> Task:
    """Validate and convert the task file content ``text``; ``source`` names it in errors."""
    return build_task(load_yaml(text, source))


def task_from_dict(data: Mapping[str, object], source: str = "<dict>") -> Task:
    """Validate and convert a task given as Python data shaped like a task file
    (degrees in ``*_deg`` keys, lists for vectors); errors name ``source`` and the field."""
    return build_task(document_from_data(data, source))


def build_task(document: YamlDocument) -> Task:
    """The :class:`Task` of a parsed task document; raises :class:`InputError` on any problem."""
    locate = Locator(document)
    if not isinstance(document.data, dict):
        raise locate.error("the top level must be a mapping of task fields (name, robot, ...)", ())
    try:
        model = TaskDocument.model_validate(document.data)
    except ValidationError as failure:
        problems = [locate.problem(e) for e in failure.errors(include_url=False)]
        problems.sort(key=lambda p: p.line or 0)
        raise (problems[0] if len(problems) == 1 else TaskValidationError(problems)) from None
    robot = resolve_robot(model.robot, locate)
    planar = isinstance(robot, PlanarArm)
    frames = resolve_frames(model.frames, locate.relocate)
    poses, entries = expand_poses(model, frames, locate)
    if isinstance(robot, PlanarArm):
        masses, tool = planar_setup(model, robot, poses, entries, locate)
    else:
        masses, tool = serial_setup(model, robot, locate)
    redundancy = redundancy_sampling(model, planar, poses, tool, locate)
    objective = objective_of(model, robot, locate)
    check_mode(model, planar, locate)
    environment = environment_of(model, planar, frames, locate)
    return Task(
        name=model.name,
        source=document.source,
        robot=robot,
        masses=masses,
        tool=tool,
        redundancy=redundancy,
        objective=objective,
        limits=path_limits(model, objective, environment, locate),
        mode=PlanMode(model.mode),
        fixed_value_rad=math.radians(model.fixed_deg),
        poses=tuple(poses),
        frames=frames,
        environment=environment,
        warnings=tuple(unit_warnings(locate)),
    )
