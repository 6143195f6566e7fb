"""Pose expansion: the ``poses`` list of a validated task document as base-frame TCP poses.

A ``poses`` entry is one pose or a ``generate:`` block (a hole row, a hole pattern, a
line or an arc of positions sharing one orientation and wrench); every position is
placed in its entry's frame and then expressed in the robot's base frame (m). Pose
names are unique; a generated pose is ``name-01``, ``name-02``, …
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from pipeline.exceptions import InputError
from pipeline.tasks.documents import GenerateModel, GeneratorModel, PoseModel, TaskDocument, WrenchModel
from pipeline.tasks.frames import frame_pose
from pipeline.tasks.generators import MAX_POINTS, arc_points, hole_pattern, hole_row, line_points
from pipeline.tasks.locate import Locator
from pipeline.tasks.model import PoseKind, TaskPose, WrenchFrame
from pipeline.tasks.safe_yaml import YamlPath
from pipeline.types import FloatArray


def expand_poses(
    model: TaskDocument, frames: Mapping[str, FloatArray], locate: Locator
) -> tuple[list[TaskPose], list[YamlPath]]:
    """Every pose of ``model`` in path order, and the ``poses`` entry each comes from."""
    poses: list[TaskPose] = []
    entries: list[YamlPath] = []
    first_line: dict[str, int | None] = {}
    for index, entry in enumerate(model.poses):
        path: YamlPath = ("poses", index)
        line = locate.doc.line_of(path)
        frame = frame_pose(frames, entry.frame, path + ("frame",), locate.relocate)
        if isinstance(entry, GenerateModel):
            made = _generated(entry, path, line, frame, locate)
        else:
            made = [task_pose(entry.name, np.asarray(entry.position_m), entry, line, entry.segment_break, frame)]
        name_field = path + ("name",)
        for pose in made:
            if pose.name in first_line:
                raise locate.error(
                    f"duplicate pose name {pose.name!r} (first on line {first_line[pose.name]})",
                    name_field,
                    pose=pose.name,
                )
            first_line[pose.name] = pose.line
            entries.append(path)
        poses.extend(made)
        if len(poses) > MAX_POINTS:
            raise locate.error(f"the task has more than {MAX_POINTS} poses", path)
    return poses, entries


def _generated(
    spec: GenerateModel, path: YamlPath, line: int | None, frame: FloatArray, locate: Locator
) -> list[TaskPose]:
    form = spec.generate
    try:
        points = _generator_points(form)
    except InputError as error:
        raise locate.relocate(error, path + ("generate", _form_name(form)), pose=f"{spec.name}-*") from None
    width = len(str(len(points)))
    return [
        task_pose(
            f"{spec.name}-{k + 1:0{width}d}",
            point,
            spec,
            line,
            spec.segment_break if k == 0 else spec.segment_break_between,
            frame,
        )
        for k, point in enumerate(points)
    ]


def _form_name(form: object) -> str:
    """The generator key (holes, grid, line or arc) set in a validated ``generate:`` block."""
    return next(name for name in ("holes", "grid", "line", "arc") if getattr(form, name) is not None)


def _generator_points(form: GeneratorModel) -> FloatArray:
    """Positions ``(n, 3)`` made by a validated ``generate:`` block."""
    if form.holes is not None:
        return hole_row(np.asarray(form.holes.first_m), np.asarray(form.holes.pitch_m), form.holes.count)
    if form.grid is not None:
        pattern = form.grid
        counts = (pattern.count[0], pattern.count[1])
        return hole_pattern(np.asarray(pattern.first_m), np.asarray(pattern.pitch_m), counts, pattern.serpentine)
    if form.line is not None:
        return line_points(np.asarray(form.line.start_m), np.asarray(form.line.end_m), form.line.spacing_m)
    arc = form.arc
    if arc is None:
        raise ValueError("a validated generate: block has exactly one generator")
    return arc_points(
        np.asarray(arc.centre_m), np.asarray(arc.start_m), np.asarray(arc.axis), math.radians(arc.angle_deg),
        arc.spacing_m,
    )  # fmt: skip


def unit_vector(vector: Sequence[float] | None) -> FloatArray | None:
    """``vector`` scaled to length 1, read-only (``None`` stays ``None``)."""
    if vector is None:
        return None
    out = np.asarray(vector, dtype=float)
    return frozen(out / np.linalg.norm(out))


def frozen(array: FloatArray) -> FloatArray:
    """``array``, made read-only (task arrays are shared and never changed)."""
    array.flags.writeable = False
    return array


def task_pose(
    name: str,
    position: FloatArray,
    spec: PoseModel | GenerateModel,
    line: int | None,
    segment_break: bool,
    frame: FloatArray,
) -> TaskPose:
    """The pose of ``spec`` at ``position`` (m, in the 4×4 ``frame`` given in the base frame), in the base frame."""
    wrench_spec = spec.wrench if spec.wrench is not None else WrenchModel(frame="tcp")
    wrench = np.concatenate([np.asarray(wrench_spec.force_n, float), np.asarray(wrench_spec.moment_nm, float)])
    return TaskPose(
        name=name,
        position_m=frozen(frame[:3, :3] @ np.asarray(position, dtype=float) + frame[:3, 3]),
        rotation=frozen(frame[:3, :3] @ spec.rotation()),
        kind=PoseKind(spec.kind),
        wrench=frozen(wrench),
        wrench_frame=WrenchFrame(wrench_spec.frame),
        stiffness_direction=unit_vector(spec.stiffness_direction),
        segment_break=segment_break,
        line=line,
        orientation_field=next((k for k in spec.orientation_keys if getattr(spec, k) is not None), "orientation"),
    )
