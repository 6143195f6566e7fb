"""Task files of any length for the long-path benchmarks and tests: rasters at millimetre spacing.

A user's path is a raster: passes of a ``line`` (or ``arc``) generator, serpentine, so
that every step of the whole path, the turn from one pass into the next included, is
``spacing_m`` long. :func:`path_task` writes such a task for a path of exactly
``poses`` poses in one of the :data:`KINDS`, with the parameterisation, grid step,
objective and mode asked for.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

SPACING_M = 0.001
POSES_PER_PASS = 400


@dataclass(frozen=True)
class PathKind:
    """Where the path lies, which tool it holds and what the tool does there (base frame)."""

    kind: str  # the pose kind of the task file
    generator: str  # line, arc (concentric half-turns about base z) or holes
    start_m: tuple[float, float, float]  # first pose; the arcs' centre
    along: tuple[float, float, float]  # unit direction of the first pass
    across: tuple[float, float, float]  # unit direction from one pass to the next
    spacing_m: float
    orientation: dict[str, Any]
    wrench: dict[str, Any]
    tool: dict[str, Any]
    per_pass: int = POSES_PER_PASS  # poses of a whole pass


_PROBE = {
    "name": "probe",
    "mass_kg": 0.5,
    "com_m": [0.0, 0.0, 0.04],
    "tcp": {"position_m": [0.0, 0.0, 0.10], "quaternion_wxyz": [1.0, 0.0, 0.0, 0.0]},
}
_SPINDLE = {
    "name": "spindle",
    "mass_kg": 2.5,
    "com_m": [0.0, 0.0, 0.06],
    "tcp": {"position_m": [0.0, 0.0, 0.12], "quaternion_wxyz": [1.0, 0.0, 0.0, 0.0]},
}
_DRILL = {
    "name": "drill",
    "mass_kg": 5.0,
    "com_m": [0.0, 0.02, 0.08],
    "tcp": {"offset_m": 0.05, "tilt_deg": 20.0, "length_m": 0.20},
}

KINDS = {
    # tasks/contact.yaml's pressing pass, continued as a raster
    "contact": PathKind(
        "contact", "line", (0.55, -0.20, 0.30), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0), SPACING_M,
        {"quaternion_wxyz": [0.0, 1.0, 0.0, 0.0]}, {"force_n": [0.0, 0.0, -40.0], "frame": "base"}, _PROBE,
    ),
    # tasks/milling.yaml's pass, continued as a raster
    "mill": PathKind(
        "mill", "line", (-0.20, 0.50, 0.975), (1.0, 0.0, 0.0), (0.0, 0.0, -1.0), SPACING_M,
        {"euler_deg": {"convention": "ZYX", "angles": [0.0, 90.0, -90.0]}},
        {"force_n": [30.0, 50.0, 0.0], "moment_nm": [0.0, 0.5, 0.0], "frame": "base"}, _SPINDLE,
    ),
    # tasks/holes.yaml's plate, drilled as a raster of 10 mm pitch: passes of 40 holes along y, towards the base
    "drill": PathKind(
        "drill", "holes", (0.58, -0.20, 0.74), (0.0, 1.0, 0.0), (-1.0, 0.0, 0.0), 0.01,
        {"euler_deg": {"convention": "XYZ", "angles": [0.0, 0.0, -46.7132]}},
        {"force_n": [0.0, 0.0, 200.0], "frame": "tcp"}, _DRILL, 40,
    ),
    # the contact probe on concentric arcs about (0.55, 0, 0.30), from 0.10 m radius outwards
    "arc": PathKind(
        "contact", "arc", (0.55, 0.0, 0.30), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0), SPACING_M,
        {"quaternion_wxyz": [0.0, 1.0, 0.0, 0.0]}, {"force_n": [0.0, 0.0, -40.0], "frame": "base"}, _PROBE,
    ),
}  # fmt: skip
ARC_RADIUS_M = 0.10


def _point(
    start: tuple[float, ...], along: tuple[float, ...], across: tuple[float, ...], s: float, t: float
) -> list[float]:
    return [round(a + s * u + t * v, 9) for a, u, v in zip(start, along, across, strict=True)]


def raster_entries(kind: PathKind, poses: int, name: str) -> list[dict[str, Any]]:
    """``poses`` poses in serpentine passes of at most ``kind.per_pass``, every step ``spacing_m``."""
    entries: list[dict[str, Any]] = []
    across_norm = math.sqrt(sum(c * c for c in kind.across))
    across = tuple(c / across_norm for c in kind.across)
    done, index = 0, 0
    while done < poses:
        count = min(kind.per_pass, poses - done)
        forward = index % 2 == 0
        length = (count - 1) * kind.spacing_m
        s0, s1 = (
            (0.0, length)
            if forward
            else ((kind.per_pass - 1) * kind.spacing_m, (kind.per_pass - 1) * kind.spacing_m - length)
        )
        t = index * kind.spacing_m
        first = _point(kind.start_m, kind.along, across, s0, t)
        common = {"name": f"{name}{index + 1:02d}", "kind": kind.kind, "wrench": kind.wrench, **kind.orientation}
        if kind.generator == "arc":
            entries.append(_arc_entry(kind, index, count, common))
        elif count == 1:
            entries.append({"position_m": first, **common})
        elif kind.generator == "holes":
            pitch = [round(c * (s1 - s0) / (count - 1), 12) for c in kind.along]
            entries.append({"generate": {"holes": {"first_m": first, "pitch_m": pitch, "count": count}}, **common})
        else:
            end = _point(kind.start_m, kind.along, across, s1, t)
            # a spacing a hair above length / steps, so that ceil() gives exactly count − 1 steps
            spacing = length / (count - 1) * (1.0 + 1e-9)
            entries.append({"generate": {"line": {"start_m": first, "end_m": end, "spacing_m": spacing}}, **common})
        done += count
        index += 1
    return entries


def _arc_entry(kind: PathKind, index: int, count: int, common: dict[str, Any]) -> dict[str, Any]:
    """Pass ``index``: an arc of radius ``ARC_RADIUS_M + index · spacing`` about base z, serpentine.

    Steps are ``spacing_m`` on the first arc and grow with the radius (1.24 mm on the 25th).
    """
    radius = ARC_RADIUS_M + index * kind.spacing_m
    full = (kind.per_pass - 1) * kind.spacing_m / ARC_RADIUS_M  # rad swept by a whole pass of the first arc
    start_angle = 0.0 if index % 2 == 0 else full
    cx, cy, cz = kind.start_m
    start = [round(cx + radius * math.cos(start_angle), 12), round(cy + radius * math.sin(start_angle), 12), cz]
    if count == 1:
        return {"position_m": start, **common}
    # every pass sweeps the angle of a whole first pass (a shorter last one: its share), so that the passes
    # join; the arc length of a step grows with the radius, and the spacing is a hair above it so that ceil()
    # gives count − 1 steps
    angle = full * (count - 1) / (kind.per_pass - 1) * (1 if index % 2 == 0 else -1)
    spacing = abs(angle) * radius / (count - 1) * (1.0 + 1e-9)
    arc = {"centre_m": list(kind.start_m), "start_m": start, "axis": [0.0, 0.0, 1.0], "angle_deg": math.degrees(angle),
           "spacing_m": spacing}  # fmt: skip
    return {"generate": {"arc": arc}, **common}


def path_task(
    folder: Path,
    kind: str,
    poses: int,
    *,
    parameterisation: str = "swivel",
    step_deg: float = 1.0,
    rotation_step_deg: float = 30.0,
    objective: str = "lambda_sat",
    mode: str = "varying",
    fixed_deg: float = 0.0,
    environment: bool = False,
) -> Path:
    """Write a task of exactly ``poses`` poses to ``folder`` and return its path.

    ``objective`` is an index name (``lambda_sat``, ``stiffness``, ``condition_number``,
    ``clearance``); ``environment`` adds a table top at z = 0 (needed by clearance).
    """
    path_kind = KINDS[kind]
    document: dict[str, Any] = {
        "name": f"{kind}-{poses}",
        "robot": "iiwa14",
        "tool": path_kind.tool,
        "redundancy": {"parameterisation": parameterisation, "step_deg": step_deg},
        "objective": {"minimise": objective} if objective == "condition_number" else {"maximise": objective},
        "limits": {"max_parameter_step_deg": 10, "max_joint_step_deg": 10, "allow_branch_change": False},
        "mode": mode,
        "fixed_deg": fixed_deg,
        "poses": raster_entries(path_kind, poses, "pass"),
    }
    if kind == "drill":
        document["redundancy"]["tool_rotation"] = {
            "min_deg": -180,
            "max_deg": 180 - rotation_step_deg,
            "step_deg": rotation_step_deg,
        }
        document["limits"]["max_tool_rotation_step_deg"] = 30
        document["limits"]["max_joint_step_deg"] = 25
        document["limits"]["max_parameter_step_deg"] = 15
    if environment or objective == "clearance":
        document["environment"] = [{"name": "table", "halfspace": {}, "allowed_contacts": ["link_0"]}]
    path = folder / f"{kind}-{poses}-{parameterisation}-{objective}-{mode}.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path
