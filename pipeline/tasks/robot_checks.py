"""What a task needs from its robot: the robot by name, its masses and tool, and the
checks that depend on the arm (planar poses, joint stiffness, modes that hold β or E1)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from pipeline.exceptions import InputError, UnknownNameError
from pipeline.robots import ROBOTS, get_robot
from pipeline.robots.model import MassSet, SerialArm, Tool, tcp_from_offset_tilt
from pipeline.robots.planar3 import PLANAR3, PlanarArm
from pipeline.tasks.cell import tool_mesh
from pipeline.tasks.documents import TaskDocument, TcpDesignModel
from pipeline.tasks.locate import Locator, field_path
from pipeline.tasks.model import Objective, ObjectiveKind, PoseKind, Robot, TaskPose, WrenchFrame
from pipeline.tasks.poses import unit_vector
from pipeline.tasks.safe_yaml import YamlPath

# Robots that pipeline.robots.get_robot does not know, resolved by name here. The
# planar arm of seed 001 Fig. 3 is not an SRS arm, so it is kept out of that registry
# until the sampler handles it; remove an entry once get_robot returns it.
PLANAR_ROBOTS: dict[str, PlanarArm] = {PLANAR3.name: PLANAR3}

# Planar poses: how far (m, unit vectors) they may leave the plane z = 0.
PLANE_TOLERANCE = 1e-9
# Farthest TCP from the flange (m): far beyond any end-effector of these arms, and it
# keeps Jacobians finite (an offset of 1e308 m overflows them).
MAX_TCP_DISTANCE_M = 10.0


def resolve_robot(name: str, locate: Locator) -> Robot:
    """The robot called ``name`` (7-DOF arms and the planar arms of :data:`PLANAR_ROBOTS`)."""
    try:
        return get_robot(name)
    except UnknownNameError as error:
        if name in PLANAR_ROBOTS:
            return PLANAR_ROBOTS[name]
        valid = sorted(set(ROBOTS) | set(PLANAR_ROBOTS))
        raise locate.relocate(UnknownNameError(error.kind, name, valid), ("robot",)) from None


def serial_setup(model: TaskDocument, robot: SerialArm, locate: Locator) -> tuple[MassSet, Tool]:
    """The mass set and the tool (TCP within :data:`MAX_TCP_DISTANCE_M` of the flange) of a 7-DOF arm."""
    try:
        masses = robot.mass_set(model.mass_set)
    except UnknownNameError as error:
        raise locate.relocate(error, ("mass_set",)) from None
    spec = model.tool
    if spec is None:
        return masses, Tool()
    if isinstance(spec.tcp, TcpDesignModel):
        design = spec.tcp
        tcp = tcp_from_offset_tilt(design.offset_m, math.radians(design.tilt_deg), design.length_m)
    else:
        matrix = np.eye(4)
        matrix[:3, :3] = spec.tcp.rotation()
        matrix[:3, 3] = spec.tcp.position_m
        tcp = tuple(tuple(float(v) for v in row) for row in matrix)
    distance = math.hypot(*(row[3] for row in tcp[:3]))  # no overflow, unlike a sum of squares
    if not distance <= MAX_TCP_DISTANCE_M:
        raise locate.error(f"the TCP is {distance:.4g} m from the flange, more than {MAX_TCP_DISTANCE_M} m",
                         ("tool", "tcp"))  # fmt: skip
    tool = Tool(
        name=spec.name,
        mass_kg=spec.mass_kg,
        com_m=_triple(spec.com_m),
        tcp=tcp,
        inertia_kgm2=_triple(spec.inertia_kgm2),
        collision_radius_m=spec.collision_radius_m,
        collision_mesh=tool_mesh(spec.collision, locate),
    )
    return masses, tool


def planar_setup(
    model: TaskDocument, robot: PlanarArm, poses: Sequence[TaskPose], entries: Sequence[YamlPath], locate: Locator
) -> tuple[MassSet, Tool]:
    """The masses of a planar arm (no tool: its TCP ends the last link); every pose must lie in z = 0."""
    if model.mass_set is not None:
        raise locate.error(f"{robot.name} has a single set of masses ({robot.source}): remove mass_set",
                         ("mass_set",))  # fmt: skip
    if model.tool is not None:
        raise locate.error(f"{robot.name}'s TCP is the end of its last link: remove tool", ("tool",))
    for index, pose in enumerate(poses):
        off_plane = (
            abs(pose.position_m[2]) > PLANE_TOLERANCE
            or np.abs(pose.rotation[:, 2] - (0.0, 0.0, 1.0)).max() > PLANE_TOLERANCE
            or abs(pose.wrench[2]) > PLANE_TOLERANCE
            or np.abs(pose.wrench[3:]).max() > PLANE_TOLERANCE
        )
        if off_plane:
            raise InputError(
                f"{robot.name} works in the plane z = 0: the position needs z = 0, the TCP z axis "
                "[0, 0, 1] (an orientation about z only), the force no z component and no moment",
                file=locate.doc.source, line=pose.line, pose=pose.name, field=field_path(entries[index]),
            )  # fmt: skip
    lengths = robot.lengths_m
    masses = MassSet(
        name=robot.name,
        source=robot.source,
        mass_kg=tuple(robot.masses_kg),
        com_m=tuple((f * length, 0.0, 0.0) for f, length in zip(robot.com_fractions, lengths, strict=True)),
        inertia_kgm2=tuple((0.0, 0.0, 0.0) for _ in lengths),
    )
    return masses, Tool()


def objective_of(model: TaskDocument, robot: Robot, locate: Locator) -> Objective:
    """The objective; a stiffness objective or bound needs the robot's joint stiffness."""
    spec = model.objective
    kind = ObjectiveKind(spec.maximise or spec.minimise)
    needs_stiffness = kind is ObjectiveKind.STIFFNESS or spec.stiffness_min_n_per_m is not None
    if needs_stiffness and getattr(robot, "joint_stiffness_nm_per_rad", None) is None:
        field = "maximise" if kind is ObjectiveKind.STIFFNESS else "stiffness_min_n_per_m"
        raise locate.error(
            f"{robot.name} has no identified joint stiffness, so its Cartesian stiffness is unknown",
            ("objective", field),
        )
    return Objective(
        kind=kind,
        stiffness_direction=unit_vector(spec.stiffness_direction),
        lambda_sat_min=spec.lambda_sat_min,
        condition_number_max=spec.condition_number_max,
        stiffness_min_n_per_m=spec.stiffness_min_n_per_m,
    )


def check_mode(model: TaskDocument, planar: bool, locate: Locator) -> None:
    """Planar arms plan with mode varying; constant-beta and constant-e1 need their parameterisation."""
    parameterisation = model.redundancy.parameterisation
    if planar and model.mode != "varying":
        raise locate.error(f"{model.robot} has no swivel angle or E1 to hold: use mode varying", ("mode",))
    needed = {"constant-beta": "swivel", "constant-e1": "e1"}.get(model.mode)
    if needed is not None and parameterisation != needed:
        raise locate.error(
            f"mode {model.mode} holds {'β' if needed == 'swivel' else 'E1'} constant, so it needs "
            f"redundancy.parameterisation {needed} (got {parameterisation})",
            ("mode",),
        )


def tool_rotation_matters(tool: Tool, poses: Sequence[TaskPose]) -> str | None:
    """Why turning the TCP about its z axis changes more than joint A7 (``None``: it does not).

    It changes nothing else when the TCP lies on the flange axis with its z axis along
    it, the tool's centre of mass is on that axis and no drill pose has a wrench with
    components across the TCP z axis written in the TCP frame.
    """
    tcp = np.asarray(tool.tcp, dtype=float)
    if np.abs(tcp[:2, 3]).max() > PLANE_TOLERANCE or np.abs(tcp[:3, 2] - (0.0, 0.0, 1.0)).max() > PLANE_TOLERANCE:
        return "the TCP is not on the flange axis, pointing along it"
    if tool.mass_kg > 0 and max(abs(tool.com_m[0]), abs(tool.com_m[1])) > PLANE_TOLERANCE:
        return "the tool's centre of mass is off the flange axis"
    for pose in poses:
        across = np.abs(pose.wrench[[0, 1, 3, 4]]).max() > 0
        if pose.kind is PoseKind.DRILL and pose.wrench_frame is WrenchFrame.TCP and across:
            return f"pose {pose.name!r} has a wrench across the TCP z axis in the tcp frame"
    return None


def _triple(values: Sequence[float]) -> tuple[float, float, float]:
    return (float(values[0]), float(values[1]), float(values[2]))
