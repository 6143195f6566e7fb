"""Task models and task-file loading: what the planner reads.

A :class:`Task` is the validated, SI-unit form of a task file. Every pose is the TCP
pose in the robot's base frame (m, rotation matrix); every wrench is the force and
moment the tool applies to the environment (N, N·m), expressed in the frame named by
``wrench_frame`` ("tcp" or "base"), the moment taken about the TCP point. For drill
poses the sampler turns the TCP about its own z axis: the pose at tool rotation
``a`` is ``matrix @ Rz(a)``.

:func:`load_task` and :func:`parse_task` read a YAML task file (format:
``docs/task-format.md``; schema: ``schemas/task.schema.json``). Every problem a
person can cause raises :class:`~pipeline.exceptions.InputError` (or a subclass)
naming the file, the line, the pose and the field path, e.g.
``tasks/holes.yaml:61, pose 'hole-*', field 'poses[0].wrench.force_n[2]': must be a
finite number ...`` (``hole-*``: the poses a ``generate:`` entry makes).
Reachability is not checked here; the sampler reports it using :attr:`TaskPose.line`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path

import numpy as np
from pydantic import ValidationError
from pydantic_core import ErrorDetails

from pipeline.exceptions import InputError, UnknownNameError
from pipeline.robots import ROBOTS, get_robot
from pipeline.robots.model import MassSet, SerialArm, Tool, ToolMesh, tcp_from_offset_tilt
from pipeline.robots.planar3 import PLANAR3, PlanarArm
from pipeline.run_warnings import RunWarning
from pipeline.tasks.documents import (
    GenerateModel,
    GeneratorModel,
    MeshShapeModel,
    ObstacleModel,
    PoseModel,
    TaskDocument,
    TcpDesignModel,
    WrenchModel,
    located_problem,
)
from pipeline.tasks.environment import Environment, Obstacle, ObstacleKind, load_mesh
from pipeline.tasks.frames import frame_pose, resolve_frames
from pipeline.tasks.generators import (
    MAX_POINTS,
    arc_points,
    hole_pattern,
    hole_row,
    line_points,
)
from pipeline.tasks.safe_yaml import YamlDocument, YamlPath, document_from_data, load_yaml, read_limited
from pipeline.tasks.units import WARNING_CODE, radian_like_fields, radians_hint
from pipeline.types import FloatArray

# Robots that pipeline.robots.get_robot does not know, resolved by name here. The
# planar arm of seed 001 Fig. 3 is not an SRS arm, so it is kept out of that registry
# until the sampler handles it; remove an entry once get_robot returns it.
PLANAR_ROBOTS: dict[str, PlanarArm] = {PLANAR3.name: PLANAR3}

Robot = SerialArm | PlanarArm

# How many problems of one file an error message lists.
_MAX_LISTED_PROBLEMS = 10
# Planar poses: how far (m, unit vectors) they may leave the plane z = 0.
_PLANE_TOLERANCE = 1e-9
# Farthest TCP from the flange (m): far beyond any end-effector of these arms, and it
# keeps Jacobians finite (an offset of 1e308 m overflows them).
MAX_TCP_DISTANCE_M = 10.0


class PoseKind(str, Enum):
    """How many TCP DOF a pose constrains."""

    DRILL = "drill"  # five: the rotation about the tool z axis is free
    MILL = "mill"  # six
    CONTACT = "contact"  # six


class WrenchFrame(str, Enum):
    """The frame a wrench's components are expressed in (moment about the TCP point)."""

    TCP = "tcp"
    BASE = "base"


class ObjectiveKind(str, Enum):
    """The index whose worst value along the path is optimised."""

    LAMBDA_SAT = "lambda_sat"  # maximise the worst force capacity
    STIFFNESS = "stiffness"  # maximise the worst translational stiffness along η
    CONDITION_NUMBER = "condition_number"  # minimise the worst condition number
    CLEARANCE = "clearance"  # maximise the worst clearance to the cell and to the robot itself


class Parameterisation(str, Enum):
    """The 1-D redundancy parameter of the arm."""

    SWIVEL = "swivel"  # β, the elbow's swivel angle (seed 000 §2.2)
    E1 = "e1"  # the joint-3 angle, KUKA's redundancy value E1 (seed 002 §II-B)
    NONE = "none"  # no such parameter: a planar arm, whose redundancy is the tool rotation θ


class PlanMode(str, Enum):
    """How the redundancy may vary along the path."""

    VARYING = "varying"
    CONSTANT_BETA = "constant-beta"
    CONSTANT_E1 = "constant-e1"
    FIXED = "fixed"


@dataclass(frozen=True)
class TaskPose:
    """One TCP pose of the path, in the base frame."""

    name: str
    position_m: FloatArray  # (3,)
    rotation: FloatArray  # (3, 3), columns are the TCP axes in the base frame
    kind: PoseKind
    wrench: FloatArray  # (6,) [force N; moment N·m], applied by the tool
    wrench_frame: WrenchFrame
    stiffness_direction: FloatArray | None  # (3,) unit, base frame, or None
    segment_break: bool  # True: the robot may reconfigure freely before this pose
    line: int | None  # line of the pose (or of its generate: entry) in its task file
    orientation_field: str = "orientation"  # the key its orientation was given by (euler_deg, approach, ...)

    @property
    def matrix(self) -> FloatArray:
        """The 4×4 TCP pose in the base frame."""
        out = np.eye(4)
        out[:3, :3] = self.rotation
        out[:3, 3] = self.position_m
        return out


@dataclass(frozen=True)
class RedundancySampling:
    """How the redundancy is sampled at every pose (rad): the settings the grid is built from.

    The 1-D parameter (β or E1) is sampled over ``[-π, π)`` at ``step_rad``; for drill
    poses the free rotation about the tool z axis is sampled over
    ``[tool_rotation_min_rad, tool_rotation_max_rad]`` at ``tool_rotation_step_rad``.
    With :attr:`Parameterisation.NONE` (planar arms) ``step_rad`` is 2π: one
    parameter value, unused.
    """

    parameterisation: Parameterisation
    step_rad: float
    tool_rotation_min_rad: float
    tool_rotation_max_rad: float
    tool_rotation_step_rad: float
    swivel_reference: str = "seed"  # "seed" or "stereographic": pipeline.kinematics.swivel_reference

    def parameter_values(self) -> FloatArray:
        """The sampled β or E1 values (rad), ascending, in ``[-π, π)``."""
        count = max(1, round(2 * np.pi / self.step_rad))
        return -np.pi + 2 * np.pi * np.arange(count) / count

    def tool_rotation_values(self) -> FloatArray:
        """The sampled tool rotations (rad), ascending, both ends included."""
        span = self.tool_rotation_max_rad - self.tool_rotation_min_rad
        if span <= 0 or self.tool_rotation_step_rad <= 0:
            return np.array([self.tool_rotation_min_rad])
        count = int(np.floor(span / self.tool_rotation_step_rad + 1e-9)) + 1
        out: FloatArray = self.tool_rotation_min_rad + self.tool_rotation_step_rad * np.arange(count, dtype=float)
        return out


@dataclass(frozen=True)
class Objective:
    """What to optimise and the constraints masking states (``None``: no bound)."""

    kind: ObjectiveKind
    stiffness_direction: FloatArray | None  # default η for poses that give none
    lambda_sat_min: float | None
    condition_number_max: float | None
    stiffness_min_n_per_m: float | None


@dataclass(frozen=True)
class PathLimits:
    """Largest steps between consecutive poses (rad) and whether branches may change."""

    max_parameter_step_rad: float
    max_tool_rotation_step_rad: float
    max_joint_step_rad: float
    allow_branch_change: bool
    min_clearance_m: float | None = None  # None: no collision check (no environment section)


@dataclass(frozen=True)
class Task:
    """A validated task: robot, tool, redundancy grid, objective, limits and poses.

    ``robot`` is a 7-DOF :class:`SerialArm`, or a :class:`PlanarArm` (robot names in
    :data:`PLANAR_ROBOTS`) whose poses lie in the plane ``z = 0`` with their TCP z axis
    along the plane's normal, so the tool rotation is the pointing angle θ.
    """

    name: str
    source: str  # the task file's path, or "<memory>"
    robot: Robot
    masses: MassSet
    tool: Tool
    redundancy: RedundancySampling
    objective: Objective
    limits: PathLimits
    mode: PlanMode
    fixed_value_rad: float  # β or E1 of the `fixed` mode and of the standard baseline
    poses: tuple[TaskPose, ...]
    # The named frames of the task file and "base", each its read-only 4×4 pose in the base frame.
    frames: Mapping[str, FloatArray] = field(default_factory=dict)
    warnings: tuple[RunWarning, ...] = ()  # found while loading; written with the run
    environment: Environment | None = None  # None: the cell is not modelled, no collision check


class TaskValidationError(InputError):
    """Several problems in one task file; the attributes locate the first (lowest line).

    ``problems`` holds one :class:`InputError` per problem, in line order.
    """

    def __init__(self, problems: Sequence[InputError]) -> None:
        first = problems[0]
        listed = [f"\n  also {p.describe()}" for p in problems[1:_MAX_LISTED_PROBLEMS]]
        if len(problems) > _MAX_LISTED_PROBLEMS:
            listed.append(f"\n  and {len(problems) - _MAX_LISTED_PROBLEMS} more")
        super().__init__(first.message + "".join(listed), file=first.file, line=first.line, pose=first.pose,
                         field=first.field)  # fmt: skip
        self.problems = tuple(problems)


def load_task(path: str | Path) -> Task:
    """Read, validate and convert the task file at ``path`` (see the module doc)."""
    return _TaskBuilder(load_yaml(read_limited(path), str(path))).build()


def parse_task(text: str, source: str = "<memory>") -> Task:
    """Validate and convert the task file content ``text``; ``source`` names it in errors."""
    return _TaskBuilder(load_yaml(text, source)).build()


def task_from_dict(data: Mapping[str, object], source: str = "<dict>") -> Task:
    """Validate and convert a task given as Python data shaped like a task file
    (degrees in ``*_deg`` keys, lists for vectors); errors name ``source`` and the field."""
    return _TaskBuilder(document_from_data(data, source)).build()


def field_path(path: YamlPath) -> str:
    """``("poses", 2, "wrench", "force_n", 1)`` as ``"poses[2].wrench.force_n[1]"``."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out


class _TaskBuilder:
    """Validates a :class:`YamlDocument` and converts it into a :class:`Task`."""

    def __init__(self, document: YamlDocument) -> None:
        self.doc = document
        self._pose_paths: list[YamlPath] = []  # the entry each pose comes from

    # -- locating errors -------------------------------------------------------------
    def _pose_label(self, path: YamlPath) -> str | None:
        if len(path) < 2 or path[0] != "poses" or not isinstance(path[1], int):
            return None
        entry = self.doc.value_at(path[:2])
        name = entry.get("name") if isinstance(entry, dict) else None
        if not isinstance(name, str):
            return f"poses[{path[1]}]"
        return f"{name}-*" if isinstance(entry, dict) and "generate" in entry else name

    def error(
        self,
        message: str,
        path: YamlPath,
        *,
        pose: str | None = None,
        key: bool = False,
        line_path: YamlPath | None = None,
    ) -> InputError:
        """An :class:`InputError` about ``path``, on the line of ``line_path`` (default ``path``),
        of its key when ``key`` is true."""
        return InputError(
            message,
            file=self.doc.source,
            line=self.doc.line_of(path if line_path is None else line_path, key=key),
            pose=pose if pose is not None else self._pose_label(path),
            field=field_path(path) or None,
        )

    def relocate(self, error: InputError, path: YamlPath, pose: str | None = None) -> InputError:
        """A copy of ``error`` (same class and data) located at ``path``; its own
        ``field``, if any, is taken relative to ``path``."""
        full = path + tuple(error.field.split(".")) if error.field else path
        return error.located(
            file=self.doc.source,
            line=self.doc.line_of(full),
            pose=pose if pose is not None else self._pose_label(full),
            field=field_path(full),
        )

    def _validation_problem(self, error: ErrorDetails) -> InputError:
        return located_problem(error, self.error)

    # -- building ----------------------------------------------------------------------
    def build(self) -> Task:
        """The :class:`Task` of the document; raises :class:`InputError` on any problem."""
        if not isinstance(self.doc.data, dict):
            raise self.error("the top level must be a mapping of task fields (name, robot, ...)", ())
        try:
            model = TaskDocument.model_validate(self.doc.data)
        except ValidationError as failure:
            problems = [self._validation_problem(e) for e in failure.errors(include_url=False)]
            problems.sort(key=lambda p: p.line or 0)
            raise (problems[0] if len(problems) == 1 else TaskValidationError(problems)) from None
        robot = self._robot(model.robot)
        planar = isinstance(robot, PlanarArm)
        frames = resolve_frames(model.frames, self.relocate)
        poses = self._poses(model, frames)
        if isinstance(robot, PlanarArm):
            masses, tool = self._planar_setup(model, robot, poses)
        else:
            masses, tool = self._serial_setup(model, robot)
        redundancy = self._redundancy(model, planar, poses, tool)
        objective = self._objective(model, robot)
        self._check_mode(model, planar)
        limits = model.limits
        environment = self._environment(model, planar, frames)
        min_clearance = limits.min_clearance_m
        if environment is None and (min_clearance is not None or objective.kind is ObjectiveKind.CLEARANCE):
            field = ("limits", "min_clearance_m") if min_clearance is not None else ("objective", "maximise")
            raise self.error("clearance needs the cell: add an environment section (an empty list checks "
                             "self-collision only)", field)  # fmt: skip
        if environment is not None and min_clearance is None:
            min_clearance = 0.0
        return Task(
            name=model.name,
            source=self.doc.source,
            robot=robot,
            masses=masses,
            tool=tool,
            redundancy=redundancy,
            objective=objective,
            limits=PathLimits(
                max_parameter_step_rad=math.radians(limits.max_parameter_step_deg),
                max_tool_rotation_step_rad=math.radians(limits.max_tool_rotation_step_deg),
                max_joint_step_rad=math.radians(limits.max_joint_step_deg),
                allow_branch_change=limits.allow_branch_change,
                min_clearance_m=min_clearance,
            ),
            mode=PlanMode(model.mode),
            fixed_value_rad=math.radians(model.fixed_deg),
            poses=tuple(poses),
            frames=frames,
            environment=environment,
            warnings=tuple(self._unit_warnings()),
        )

    def _environment(self, model: TaskDocument, planar: bool, frames: Mapping[str, FloatArray]) -> Environment | None:
        if model.environment is None:
            return None
        if planar:
            raise self.error(f"{model.robot} has no collision model: remove environment", ("environment",))
        obstacles: list[Obstacle] = []
        first_line: dict[str, int | None] = {}
        for index, spec in enumerate(model.environment):
            path: YamlPath = ("environment", index)
            line = self.doc.line_of(path)
            if spec.name in first_line:
                raise self.error(f"duplicate obstacle name {spec.name!r} (first on line {first_line[spec.name]})",
                                 path + ("name",))  # fmt: skip
            first_line[spec.name] = line
            frame = frame_pose(frames, spec.frame, path + ("frame",), self.relocate)
            obstacles.append(self._obstacle(spec, path, line, frame))
        return Environment(tuple(obstacles))

    def _obstacle(self, spec: ObstacleModel, path: YamlPath, line: int | None, frame: FloatArray) -> Obstacle:
        local = np.eye(4)
        local[:3, :3] = spec.rotation()
        local[:3, 3] = spec.position_m
        pose = frame @ local
        allowed = frozenset(spec.allowed_contacts) | ({"tool"} if spec.workpiece else frozenset())
        obstacle = functools.partial(Obstacle, name=spec.name, pose=_frozen(pose), allowed=allowed, line=line)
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
        base = Path(self.doc.source).parent if self.doc.source != "<memory>" else Path.cwd()
        file = base / mesh.file
        field = field_path(path + ("mesh", "file"))
        vertices, triangles = load_mesh(file, mesh.scale, self.doc.source, self.doc.line_of(path + ("mesh", "file")),
                                        field)  # fmt: skip
        return obstacle(
            kind=ObstacleKind.MESH, size_m=(), vertices_m=_frozen(vertices), triangles=triangles, mesh_file=str(file)
        )

    def _unit_warnings(self) -> list[RunWarning]:
        """A warning for every ``*_deg`` key whose angles look like radians (:mod:`pipeline.tasks.units`)."""
        out = []
        for path, numbers in radian_like_fields(self.doc.data):
            message = (
                f"every angle here is a small non-round number ({radians_hint(numbers)}): "
                f"{path[-1]} takes degrees; if these are radians, convert them"
            )
            located = self.error(message, path, line_path=path, key=True)
            pose = None if located.pose is None or located.pose.endswith("-*") else located.pose
            out.append(RunWarning(WARNING_CODE, located.describe(), pose))
        return out

    def _robot(self, name: str) -> Robot:
        try:
            return get_robot(name)
        except UnknownNameError as error:
            if name in PLANAR_ROBOTS:
                return PLANAR_ROBOTS[name]
            valid = sorted(set(ROBOTS) | set(PLANAR_ROBOTS))
            raise self.relocate(UnknownNameError(error.kind, name, valid), ("robot",)) from None

    def _serial_setup(self, model: TaskDocument, robot: SerialArm) -> tuple[MassSet, Tool]:
        try:
            masses = robot.mass_set(model.mass_set)
        except UnknownNameError as error:
            raise self.relocate(error, ("mass_set",)) from None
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
            raise self.error(f"the TCP is {distance:.4g} m from the flange, more than {MAX_TCP_DISTANCE_M} m",
                             ("tool", "tcp"))  # fmt: skip
        tool = Tool(
            name=spec.name,
            mass_kg=spec.mass_kg,
            com_m=_triple(spec.com_m),
            tcp=tcp,
            inertia_kgm2=_triple(spec.inertia_kgm2),
            collision_radius_m=spec.collision_radius_m,
            collision_mesh=self._tool_mesh(spec.collision),
        )
        return masses, tool

    def _tool_mesh(self, mesh: MeshShapeModel | None) -> ToolMesh | None:
        """The tool's collision mesh read from its file (relative to the task file), or ``None``."""
        if mesh is None:
            return None
        base = Path(self.doc.source).parent if self.doc.source != "<memory>" else Path.cwd()
        file = base / mesh.file
        path = ("tool", "collision", "file")
        vertices, triangles = load_mesh(file, mesh.scale, self.doc.source, self.doc.line_of(path), field_path(path))
        return ToolMesh(
            vertices_m=tuple((float(x), float(y), float(z)) for x, y, z in vertices),
            triangles=tuple((int(i), int(j), int(k)) for i, j, k in triangles),
            file=str(file),
        )

    def _planar_setup(self, model: TaskDocument, robot: PlanarArm, poses: list[TaskPose]) -> tuple[MassSet, Tool]:
        if model.mass_set is not None:
            raise self.error(f"{robot.name} has a single set of masses ({robot.source}): remove mass_set",
                             ("mass_set",))  # fmt: skip
        if model.tool is not None:
            raise self.error(f"{robot.name}'s TCP is the end of its last link: remove tool", ("tool",))
        for index, pose in enumerate(poses):
            off_plane = (
                abs(pose.position_m[2]) > _PLANE_TOLERANCE
                or np.abs(pose.rotation[:, 2] - (0.0, 0.0, 1.0)).max() > _PLANE_TOLERANCE
                or abs(pose.wrench[2]) > _PLANE_TOLERANCE
                or np.abs(pose.wrench[3:]).max() > _PLANE_TOLERANCE
            )
            if off_plane:
                raise InputError(
                    f"{robot.name} works in the plane z = 0: the position needs z = 0, the TCP z axis "
                    "[0, 0, 1] (an orientation about z only), the force no z component and no moment",
                    file=self.doc.source, line=pose.line, pose=pose.name, field=field_path(self._pose_paths[index]),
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

    def _redundancy(self, model: TaskDocument, planar: bool, poses: list[TaskPose], tool: Tool) -> RedundancySampling:
        spec = model.redundancy
        path = ("redundancy",)
        if planar:
            for name in ("parameterisation", "step_deg"):
                if getattr(spec, name) is not None:
                    raise self.error(
                        f"{model.robot} has no swivel angle or E1: its only redundancy is the pointing "
                        f"angle θ, given as redundancy.tool_rotation; remove {name}",
                        path + (name,),
                    )
            parameterisation, step_rad = Parameterisation.NONE, 2 * math.pi
        else:
            for name in ("parameterisation", "step_deg"):
                if getattr(spec, name) is None:
                    message = f"is required for {model.robot}, a 7-DOF arm"
                    raise self.error(message, path + (name,), line_path=path, key=True)
            parameterisation = Parameterisation(spec.parameterisation)
            step_rad = math.radians(spec.step_deg)  # type: ignore[arg-type]
        rotation = spec.tool_rotation
        drill = next((p for p in poses if p.kind is PoseKind.DRILL), None)
        if rotation is None:
            reason = None if drill is None else "planar" if planar else _tool_rotation_matters(tool, poses)
            if reason is not None and drill is not None:
                why = (
                    "the pointing angle θ of a planar arm"
                    if planar
                    else f"it matters because {reason}; a straight drill on the flange axis needs no grid"
                )
                raise self.error(
                    f"drill poses (the first is {drill.name!r}, line {drill.line}) leave the rotation about the "
                    f"tool z axis free: give its grid {{min_deg, max_deg, step_deg}} ({why})",
                    path + ("tool_rotation",),
                    line_path=path,
                    key=True,
                )
            return RedundancySampling(parameterisation, step_rad, 0.0, 0.0, 0.0, spec.swivel_reference)
        return RedundancySampling(
            parameterisation,
            step_rad,
            math.radians(rotation.min_deg),
            math.radians(rotation.max_deg),
            math.radians(rotation.step_deg),
            spec.swivel_reference,
        )

    def _objective(self, model: TaskDocument, robot: Robot) -> Objective:
        spec = model.objective
        kind = ObjectiveKind(spec.maximise or spec.minimise)
        needs_stiffness = kind is ObjectiveKind.STIFFNESS or spec.stiffness_min_n_per_m is not None
        if needs_stiffness and getattr(robot, "joint_stiffness_nm_per_rad", None) is None:
            field = "maximise" if kind is ObjectiveKind.STIFFNESS else "stiffness_min_n_per_m"
            raise self.error(
                f"{robot.name} has no identified joint stiffness, so its Cartesian stiffness is unknown",
                ("objective", field),
            )
        return Objective(
            kind=kind,
            stiffness_direction=_unit(spec.stiffness_direction),
            lambda_sat_min=spec.lambda_sat_min,
            condition_number_max=spec.condition_number_max,
            stiffness_min_n_per_m=spec.stiffness_min_n_per_m,
        )

    def _check_mode(self, model: TaskDocument, planar: bool) -> None:
        parameterisation = model.redundancy.parameterisation
        if planar and model.mode != "varying":
            raise self.error(f"{model.robot} has no swivel angle or E1 to hold: use mode varying", ("mode",))
        needed = {"constant-beta": "swivel", "constant-e1": "e1"}.get(model.mode)
        if needed is not None and parameterisation != needed:
            raise self.error(
                f"mode {model.mode} holds {'β' if needed == 'swivel' else 'E1'} constant, so it needs "
                f"redundancy.parameterisation {needed} (got {parameterisation})",
                ("mode",),
            )

    def _poses(self, model: TaskDocument, frames: Mapping[str, FloatArray]) -> list[TaskPose]:
        poses: list[TaskPose] = []
        first_line: dict[str, int | None] = {}
        for index, entry in enumerate(model.poses):
            path: YamlPath = ("poses", index)
            line = self.doc.line_of(path)
            frame = frame_pose(frames, entry.frame, path + ("frame",), self.relocate)
            if isinstance(entry, GenerateModel):
                made = self._generated(entry, path, line, frame)
            else:
                made = [_task_pose(entry.name, np.asarray(entry.position_m), entry, line, entry.segment_break, frame)]
            name_field = path + ("name",)
            for pose in made:
                if pose.name in first_line:
                    raise self.error(
                        f"duplicate pose name {pose.name!r} (first on line {first_line[pose.name]})",
                        name_field,
                        pose=pose.name,
                    )
                first_line[pose.name] = pose.line
                self._pose_paths.append(path)
            poses.extend(made)
            if len(poses) > MAX_POINTS:
                raise self.error(f"the task has more than {MAX_POINTS} poses", path)
        return poses

    def _generated(self, spec: GenerateModel, path: YamlPath, line: int | None, frame: FloatArray) -> list[TaskPose]:
        form = spec.generate
        try:
            points = _generator_points(form)
        except InputError as error:
            raise self.relocate(error, path + ("generate", _form_name(form)), pose=f"{spec.name}-*") from None
        width = len(str(len(points)))
        return [
            _task_pose(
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


def _triple(values: Sequence[float]) -> tuple[float, float, float]:
    return (float(values[0]), float(values[1]), float(values[2]))


def _unit(vector: Sequence[float] | None) -> FloatArray | None:
    if vector is None:
        return None
    out = np.asarray(vector, dtype=float)
    return _frozen(out / np.linalg.norm(out))


def _frozen(array: FloatArray) -> FloatArray:
    array.flags.writeable = False
    return array


def _tool_rotation_matters(tool: Tool, poses: Sequence[TaskPose]) -> str | None:
    """Why turning the TCP about its z axis changes more than joint A7 (``None``: it does not).

    It changes nothing else when the TCP lies on the flange axis with its z axis along
    it, the tool's centre of mass is on that axis and no drill pose has a wrench with
    components across the TCP z axis written in the TCP frame.
    """
    tcp = np.asarray(tool.tcp, dtype=float)
    if np.abs(tcp[:2, 3]).max() > _PLANE_TOLERANCE or np.abs(tcp[:3, 2] - (0.0, 0.0, 1.0)).max() > _PLANE_TOLERANCE:
        return "the TCP is not on the flange axis, pointing along it"
    if tool.mass_kg > 0 and max(abs(tool.com_m[0]), abs(tool.com_m[1])) > _PLANE_TOLERANCE:
        return "the tool's centre of mass is off the flange axis"
    for pose in poses:
        across = np.abs(pose.wrench[[0, 1, 3, 4]]).max() > 0
        if pose.kind is PoseKind.DRILL and pose.wrench_frame is WrenchFrame.TCP and across:
            return f"pose {pose.name!r} has a wrench across the TCP z axis in the tcp frame"
    return None


def _task_pose(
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
        position_m=_frozen(frame[:3, :3] @ np.asarray(position, dtype=float) + frame[:3, 3]),
        rotation=_frozen(frame[:3, :3] @ spec.rotation()),
        kind=PoseKind(spec.kind),
        wrench=_frozen(wrench),
        wrench_frame=WrenchFrame(wrench_spec.frame),
        stiffness_direction=_unit(spec.stiffness_direction),
        segment_break=segment_break,
        line=line,
        orientation_field=next((k for k in spec.orientation_keys if getattr(spec, k) is not None), "orientation"),
    )
