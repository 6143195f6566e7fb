"""The task as the record writes it: JSON-ready documents of the task, its tool, limits and cell.

SI units throughout (rad, m, N, N·m); poses and obstacle poses in the robot's base frame.
``/task`` in the archive carries :func:`task_document`; the summary repeats the tool and
the limits.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pipeline.record.summary import Limits, ToolRow
from pipeline.tasks.task import Task
from pipeline.types import FloatArray


def task_document(task: Task) -> dict[str, Any]:
    """The task as loaded, JSON-ready, SI units (rad, m, N, N·m)."""
    red, obj = task.redundancy, task.objective

    def vector(value: FloatArray | None) -> list[float] | None:
        return None if value is None else np.asarray(value, dtype=float).ravel().tolist()

    return {
        "name": task.name,
        "robot": task.robot.name,
        "mass_set": task.masses.name,
        "tool": tool_row(task).json_object(),
        "redundancy": {
            "parameterisation": red.parameterisation.value,
            "step_rad": red.step_rad,
            "tool_rotation_min_rad": red.tool_rotation_min_rad,
            "tool_rotation_max_rad": red.tool_rotation_max_rad,
            "tool_rotation_step_rad": red.tool_rotation_step_rad,
            "swivel_reference": red.swivel_reference,
        },
        "objective": {
            "kind": obj.kind.value,
            "stiffness_direction": vector(obj.stiffness_direction),
            "lambda_sat_min": obj.lambda_sat_min,
            "condition_number_max": obj.condition_number_max,
            "stiffness_min_n_per_m": obj.stiffness_min_n_per_m,
        },
        "limits": limits_row(task).json_object(),
        "mode": task.mode.value,
        "fixed_value_rad": task.fixed_value_rad,
        **({} if task.environment is None else {"environment": environment_document(task)}),
        "poses": [
            {
                "name": pose.name,
                "position_m": vector(pose.position_m),
                "rotation": np.asarray(pose.rotation, dtype=float).tolist(),
                "kind": pose.kind.value,
                "wrench": vector(pose.wrench),
                "wrench_frame": pose.wrench_frame.value,
                "stiffness_direction": vector(pose.stiffness_direction),
                "segment_break": pose.segment_break,
            }
            for pose in task.poses
        ],
    }


def tool_row(task: Task) -> ToolRow:
    """The tool: name, mass (kg), centre of mass and TCP in the flange frame (m)."""
    tool = task.tool
    return ToolRow(name=tool.name, mass_kg=tool.mass_kg, com_m=list(tool.com_m), tcp=[list(row) for row in tool.tcp])


def limits_row(task: Task) -> Limits:
    """The path limits (rad), the branch rule and, with an environment, the clearance limit (m)."""
    lim = task.limits
    row = Limits(
        max_parameter_step_rad=lim.max_parameter_step_rad,
        max_tool_rotation_step_rad=lim.max_tool_rotation_step_rad,
        max_joint_step_rad=lim.max_joint_step_rad,
        allow_branch_change=lim.allow_branch_change,
    )
    if lim.min_clearance_m is None:
        return row
    return row.model_copy(update={"min_clearance_m": lim.min_clearance_m})


def environment_document(task: Task) -> list[dict[str, Any]] | None:
    """The obstacles (pose in the base frame, sizes in m), or ``None`` when the cell is not modelled."""
    if task.environment is None:
        return None
    return [
        {
            "name": o.name,
            "kind": o.kind.value,
            "pose": [[float(v) for v in row] for row in o.pose],
            "size_m": [float(v) for v in o.size_m],
            "allowed_contacts": sorted(o.allowed),
            "mesh_file": o.mesh_file,
            **(
                {}
                if o.vertices_m is None
                else {"vertices_m": np.asarray(o.vertices_m).tolist(), "triangles": np.asarray(o.triangles).tolist()}
            ),
        }
        for o in task.environment.obstacles
    ]
