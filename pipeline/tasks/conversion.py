"""Unit conversion: the degrees of a task document as the radians of a :class:`~pipeline.tasks.model.Task`.

Angles are degrees only in keys named ``*_deg``; everything here turns them into rad and
warns when a ``*_deg`` key holds numbers that look like radians (:mod:`pipeline.tasks.units`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from pipeline.robots.model import Tool
from pipeline.run_warnings import RunWarning
from pipeline.tasks.documents import TaskDocument
from pipeline.tasks.environment import Environment
from pipeline.tasks.locate import Locator
from pipeline.tasks.model import (
    Objective,
    ObjectiveKind,
    Parameterisation,
    PathLimits,
    PoseKind,
    RedundancySampling,
    TaskPose,
)
from pipeline.tasks.robot_checks import tool_rotation_matters
from pipeline.tasks.units import WARNING_CODE, radian_like_fields, radians_hint


def redundancy_sampling(
    model: TaskDocument, planar: bool, poses: Sequence[TaskPose], tool: Tool, locate: Locator
) -> RedundancySampling:
    """The redundancy sampling in rad; a 7-DOF arm needs a parameterisation and step, drill poses a
    tool rotation range unless turning the tool changes nothing but A7."""
    spec = model.redundancy
    path = ("redundancy",)
    if planar:
        for name in ("parameterisation", "step_deg"):
            if getattr(spec, name) is not None:
                raise locate.error(
                    f"{model.robot} has no swivel angle or E1: its only redundancy is the pointing "
                    f"angle θ, given as redundancy.tool_rotation; remove {name}",
                    path + (name,),
                )
        parameterisation, step_rad = Parameterisation.NONE, 2 * math.pi
    else:
        for name in ("parameterisation", "step_deg"):
            if getattr(spec, name) is None:
                message = f"is required for {model.robot}, a 7-DOF arm"
                raise locate.error(message, path + (name,), line_path=path, key=True)
        parameterisation = Parameterisation(spec.parameterisation)
        step_rad = math.radians(spec.step_deg)  # type: ignore[arg-type]
    line = locate.doc.line_of(path + ("step_deg",), key=True)
    rotation = spec.tool_rotation
    drill = next((p for p in poses if p.kind is PoseKind.DRILL), None)
    if rotation is None:
        reason = None if drill is None else "planar" if planar else tool_rotation_matters(tool, poses)
        if reason is not None and drill is not None:
            why = (
                "the pointing angle θ of a planar arm"
                if planar
                else f"it matters because {reason}; a straight drill on the flange axis needs no grid"
            )
            raise locate.error(
                f"drill poses (the first is {drill.name!r}, line {drill.line}) leave the rotation about the "
                f"tool z axis free: give its grid {{min_deg, max_deg, step_deg}} ({why})",
                path + ("tool_rotation",),
                line_path=path,
                key=True,
            )
        return RedundancySampling(parameterisation, step_rad, 0.0, 0.0, 0.0, spec.swivel_reference, line)
    return RedundancySampling(
        parameterisation,
        step_rad,
        math.radians(rotation.min_deg),
        math.radians(rotation.max_deg),
        math.radians(rotation.step_deg),
        spec.swivel_reference,
        line,
    )


def path_limits(
    model: TaskDocument, objective: Objective, environment: Environment | None, locate: Locator
) -> PathLimits:
    """The path limits in rad; a clearance limit or objective needs the cell, which sets a 0 m limit by default."""
    limits = model.limits
    min_clearance = limits.min_clearance_m
    if environment is None and (min_clearance is not None or objective.kind is ObjectiveKind.CLEARANCE):
        field = ("limits", "min_clearance_m") if min_clearance is not None else ("objective", "maximise")
        raise locate.error("clearance needs the cell: add an environment section (an empty list checks "
                           "self-collision only)", field)  # fmt: skip
    if environment is not None and min_clearance is None:
        min_clearance = 0.0
    return PathLimits(
        max_parameter_step_rad=math.radians(limits.max_parameter_step_deg),
        max_tool_rotation_step_rad=math.radians(limits.max_tool_rotation_step_deg),
        max_joint_step_rad=math.radians(limits.max_joint_step_deg),
        allow_branch_change=limits.allow_branch_change,
        min_clearance_m=min_clearance,
    )


def unit_warnings(locate: Locator) -> list[RunWarning]:
    """A warning for every ``*_deg`` key whose angles look like radians (:mod:`pipeline.tasks.units`)."""
    out = []
    for path, numbers in radian_like_fields(locate.doc.data):
        message = (
            f"every angle here is a small non-round number ({radians_hint(numbers)}): "
            f"{path[-1]} takes degrees; if these are radians, convert them"
        )
        located = locate.error(message, path, line_path=path, key=True)
        pose = None if located.pose is None or located.pose.endswith("-*") else located.pose
        out.append(RunWarning(WARNING_CODE, located.describe(), pose))
    return out
