"""Pydantic models of the task file, the source of ``schemas/task.schema.json``.

Over 400 lines on purpose: the models are one schema, nested in each other and exported
together by :mod:`pipeline.tasks.schema`. How their validation errors are located and worded
for people is :mod:`pipeline.tasks.locate`.

These models describe the YAML document exactly as a person writes it: degrees in
keys ending ``_deg``, lengths in ``_m``, forces in ``_n``, moments in ``_nm``. Every
model forbids unknown keys (the error suggests the closest valid key) and every
number must be finite. Values are checked here for shape, range and consistency
within one block; :mod:`pipeline.tasks.task` turns a validated :class:`TaskDocument`
into the SI :class:`~pipeline.tasks.task.Task` and checks what needs the robot.

Orientations are given as exactly one of ``quaternion_wxyz`` (unit within
:data:`ORIENTATION_TOLERANCE`, then normalised), ``rotation_matrix`` (rows; the
columns are the frame's axes in the base frame; orthonormal within the same
tolerance, then projected onto the nearest rotation) or ``euler_deg``. Euler
conventions name the axes in the order the rotations are applied: upper case is
intrinsic (about the moving axes), ``"XYZ"`` meaning ``R = Rx(a) Ry(b) Rz(c)``; lower
case is extrinsic (about the fixed base axes), ``"xyz"`` meaning
``R = Rz(c) Ry(b) Rx(a)`` — the same rule as :mod:`scipy.spatial.transform`.
"""

from __future__ import annotations

import difflib
import math
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Strict,
    StrictBool,
    Tag,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from pipeline.geometry import euler_matrix, nearest_rotation, quaternion_matrix
from pipeline.tasks.generators import MAX_POINTS
from pipeline.types import FloatArray

# |‖q‖ − 1| and max |RᵀR − I| allowed before normalising: four-decimal input such as
# 0.7071 passes, a typo such as 0.707 (‖q‖ − 1 ≈ −1.3e-3) does not.
ORIENTATION_TOLERANCE = 1e-4
# |sin| of the angle between an approach and the parent x axis below which the parent
# y axis is projected instead (approach_rotation).
APPROACH_PARALLEL_TOLERANCE = 1e-6
# Smallest redundancy sampling step (deg): at most 3600 samples per redundancy axis.
MIN_SAMPLING_STEP_DEG = 0.1

EulerConvention = Literal[
    "XYZ", "xyz", "XZY", "xzy", "YXZ", "yxz", "YZX", "yzx", "ZXY", "zxy", "ZYX", "zyx",
    "XYX", "xyx", "XZX", "xzx", "YXY", "yxy", "YZY", "yzy", "ZXZ", "zxz", "ZYZ", "zyz",
]  # fmt: skip
NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.-]*$"


def _nonzero(vector: list[float]) -> list[float]:
    if math.hypot(*vector) <= 1e-12:
        raise PydanticCustomError("zero_vector", "must be a non-zero direction (got {vector})", {"vector": vector})
    return vector


Real = Annotated[float, Strict()]
Positive = Annotated[float, Strict(), Field(gt=0)]
NonNegative = Annotated[float, Strict(), Field(ge=0)]
Vec3 = Annotated[list[Real], Field(min_length=3, max_length=3)]
Vec4 = Annotated[list[Real], Field(min_length=4, max_length=4)]
Mat3 = Annotated[list[Vec3], Field(min_length=3, max_length=3)]
Direction = Annotated[Vec3, AfterValidator(_nonzero)]
NonNegativeVec3 = Annotated[list[NonNegative], Field(min_length=3, max_length=3)]
SamplingStepDeg = Annotated[float, Strict(), Field(ge=MIN_SAMPLING_STEP_DEG, le=360)]
Count = Annotated[int, Strict(), Field(ge=1, le=MAX_POINTS)]
Name = Annotated[str, Strict(), Field(min_length=1, max_length=64, pattern=NAME_PATTERN)]
Text = Annotated[str, Strict(), Field(min_length=1, max_length=200)]


def unknown_key_message(key: str, valid: list[str], alternative: str = "") -> str:
    """The message for an unknown ``key``: the closest valid key, then all of them.

    A non-empty ``alternative`` (the key belongs to the block's other form) is
    returned as the explanation instead.
    """
    if alternative:
        return f"{key!r} does not go with the other keys here: {alternative}"
    close = difflib.get_close_matches(key, valid, n=1, cutoff=0.6)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return f"unknown key {key!r}{hint} (valid keys: {', '.join(sorted(valid))})"


class StrictModel(BaseModel):
    """Frozen; no unknown keys, no null values (leave a key out instead), finite numbers only.

    The base of the task and study document models.

    Optional fields default to ``None`` meaning "not given"; the exported schema
    (:mod:`pipeline.tasks.schema`) shows them without a null alternative, matching
    the rejection of explicit nulls here.
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)
    # Keys of the block's other form (e.g. a TCP by design parameters) and what to say
    # when one of them turns up here; they are also offered as suggestions.
    related_keys: ClassVar[tuple[str, ...]] = ()
    alternative: ClassVar[str] = ""
    # What the message for an explicit null tells people to do instead.
    null_hint: ClassVar[str] = "give one, or leave the key out for its default"

    @model_validator(mode="before")
    @classmethod
    def _reject_unknown_keys_and_nulls(cls, data: Any) -> Any:
        if isinstance(data, dict):
            for key, value in data.items():
                if key not in cls.model_fields:
                    valid = list(cls.model_fields)
                    suggestions = valid + [k for k in cls.related_keys if k not in valid]
                    alternative = cls.alternative if key in cls.related_keys else ""
                    message = unknown_key_message(str(key), suggestions, alternative)
                    raise PydanticCustomError("unknown_key", "{message}", {"key": key, "message": message})
                if value is None:
                    raise PydanticCustomError("null_value", "has no value: {hint}", {"key": key, "hint": cls.null_hint})
        return data


def _exactly_one(model: BaseModel, names: tuple[str, ...], what: str) -> None:
    given = [n for n in names if getattr(model, n) is not None]
    if len(given) != 1:
        got = "none" if not given else " and ".join(given)
        raise PydanticCustomError(
            "exactly_one", "{what}: give exactly one of {names} (got {got})",
            {"what": what, "names": ", ".join(names), "got": got},
        )  # fmt: skip


def _one_of_schema(names: tuple[str, ...]) -> dict[str, Any]:
    return {"oneOf": [{"required": [n]} for n in names]}


class EulerModel(StrictModel):
    """Euler angles (deg) with their convention."""

    convention: EulerConvention = Field(
        description="axes in the order applied: upper case intrinsic (moving axes), lower case extrinsic (fixed axes)"
    )
    angles: Vec3 = Field(description="the three angles (deg), in the convention's order")


_ORIENTATIONS = ("quaternion_wxyz", "rotation_matrix", "euler_deg")


class _Oriented(StrictModel):
    """An orientation in a parent frame given as exactly one of three forms."""

    model_config = ConfigDict(json_schema_extra=_one_of_schema(_ORIENTATIONS))
    orientation_keys: ClassVar[tuple[str, ...]] = _ORIENTATIONS

    quaternion_wxyz: Vec4 | None = Field(default=None, description="unit quaternion, scalar first")
    rotation_matrix: Mat3 | None = Field(
        default=None, description="3×3 rotation, rows; its columns are the frame's axes in the parent frame"
    )
    euler_deg: EulerModel | None = Field(default=None, description="Euler angles (deg)")

    @field_validator("quaternion_wxyz")
    @classmethod
    def _unit_quaternion(cls, value: list[float] | None) -> list[float] | None:
        if value is not None:
            norm = math.sqrt(sum(v * v for v in value))
            if abs(norm - 1.0) > ORIENTATION_TOLERANCE:
                raise PydanticCustomError(
                    "not_unit",
                    "the quaternion has norm {norm}; it must be 1 within {tolerance}",
                    {"norm": f"{norm:.6g}", "tolerance": ORIENTATION_TOLERANCE},
                )
        return value

    @field_validator("rotation_matrix")
    @classmethod
    def _proper_rotation(cls, value: list[list[float]] | None) -> list[list[float]] | None:
        if value is not None:
            matrix = np.asarray(value, dtype=float)
            error = float(np.max(np.abs(matrix.T @ matrix - np.eye(3))))
            if error > ORIENTATION_TOLERANCE or np.linalg.det(matrix) <= 0:
                raise PydanticCustomError(
                    "not_rotation",
                    "not a rotation: max |RᵀR − I| = {error}, det = {det}; need orthonormal rows "
                    "within {tolerance} and det = +1",
                    {
                        "error": f"{error:.3g}",
                        "det": f"{np.linalg.det(matrix):.6g}",
                        "tolerance": ORIENTATION_TOLERANCE,
                    },
                )
        return value

    @model_validator(mode="after")
    def _one_orientation(self) -> _Oriented:
        _exactly_one(self, self.orientation_keys, "orientation")
        return self

    def rotation(self) -> FloatArray:
        """The orientation as a proper rotation matrix ``(3, 3)`` (columns: the frame's axes in the parent)."""
        if self.quaternion_wxyz is not None:
            q = np.asarray(self.quaternion_wxyz, dtype=float)
            return quaternion_matrix(q / np.linalg.norm(q))
        if self.rotation_matrix is not None:
            return nearest_rotation(np.asarray(self.rotation_matrix, dtype=float))
        euler = self.euler_deg
        if euler is None:  # excluded by _one_orientation
            raise ValueError("no orientation given")
        return euler_matrix(euler.convention, np.radians(euler.angles))


def approach_rotation(approach: FloatArray) -> FloatArray:
    """The rotation ``(3, 3)`` whose z axis points along ``approach`` (any non-zero length).

    Its x axis is the parent's x axis projected onto the plane normal to the approach,
    or the parent's y axis when the approach is within :data:`APPROACH_PARALLEL_TOLERANCE`
    of parallel to x; y completes a right-handed frame. Only the z axis is prescribed:
    a drill pose turns about it by the sampled tool rotation.
    """
    z = np.asarray(approach, dtype=float)
    z = z / np.linalg.norm(z)
    x = np.array([1.0, 0.0, 0.0]) - z[0] * z
    if np.linalg.norm(x) < APPROACH_PARALLEL_TOLERANCE:
        x = np.array([0.0, 1.0, 0.0]) - z[1] * z
    x = x / np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


class TcpTransformModel(_Oriented):
    """The TCP as an explicit pose in the flange frame."""

    related_keys = ("offset_m", "tilt_deg", "length_m")
    alternative = "a TCP is either position_m with one orientation, or offset_m, tilt_deg and length_m"
    position_m: Vec3 = Field(description="TCP origin in the flange frame (m)")


class TcpDesignModel(StrictModel):
    """The TCP of the seed 001 Fig. 7 end-effector: drill axis tilted about flange x,
    offset along flange y, tip length_m along the tilted axis."""

    related_keys = ("position_m", "quaternion_wxyz", "rotation_matrix", "euler_deg")
    alternative = TcpTransformModel.alternative
    offset_m: Real = Field(description="offset l of the drill axis from the flange axis, along flange y (m)")
    tilt_deg: Real = Field(ge=-90, le=90, description="tilt θ of the drill axis about flange x (deg)")
    length_m: NonNegative = Field(description="distance from the axis base to the tip along the drill axis (m)")


def _tcp_form(data: Any) -> str | None:
    if not isinstance(data, dict):
        return None
    design_keys = {"offset_m", "tilt_deg", "length_m"}
    return "<design>" if design_keys & set(data) and "position_m" not in data else "<transform>"


TcpModel = Annotated[
    Annotated[TcpTransformModel, Tag("<transform>")] | Annotated[TcpDesignModel, Tag("<design>")],
    Discriminator(_tcp_form),
]


class ToolModel(StrictModel):
    """The end-effector rigidly attached to the flange."""

    name: Name
    mass_kg: NonNegative = Field(default=0.0, description="mass (kg)")
    com_m: Vec3 = Field(default=[0.0, 0.0, 0.0], description="centre of mass in the flange frame (m)")
    inertia_kgm2: NonNegativeVec3 = Field(
        default=[0.0, 0.0, 0.0], description="principal moments about the centre of mass, flange axes (kg·m²)"
    )
    tcp: TcpModel = Field(description="TCP: position_m + orientation, or offset_m, tilt_deg, length_m")
    collision_radius_m: NonNegative | None = Field(
        default=None,
        le=1.0,
        description="radius of the tool's collision capsule from the flange origin to the TCP (m); default 0",
    )
    collision: MeshShapeModel | None = Field(
        default=None,
        description="the tool's collision mesh (STL/OBJ, flange frame, path relative to the task file), "
        "in place of the capsule",
    )

    @model_validator(mode="after")
    def _one_collision_body(self) -> ToolModel:
        if self.collision is not None and self.collision_radius_m is not None:
            raise PydanticCustomError(
                "two_bodies", "give collision (a mesh) or collision_radius_m (a capsule), not both"
            )
        return self


# Frame names with a fixed meaning: not available for the frames section.
RESERVED_FRAMES = ("base", "flange", "tcp")


class FrameModel(_Oriented):
    """A named frame (a plate, a fixture): its pose in the base or another named frame."""

    frame: Name = Field(default="base", description="the frame this one is given in: base or another named frame")
    position_m: Vec3 = Field(description="origin in the parent frame (m)")


class ToolRotationModel(StrictModel):
    """The free rotation about the tool z axis sampled at drill poses (deg)."""

    min_deg: Real = Field(ge=-360, le=360)
    max_deg: Real = Field(ge=-360, le=360)
    step_deg: SamplingStepDeg

    @model_validator(mode="after")
    def _whole_steps(self) -> ToolRotationModel:
        span = self.max_deg - self.min_deg
        if span < 0 or span > 360:
            raise PydanticCustomError(
                "bad_range", "need min_deg <= max_deg <= min_deg + 360 (got {lo} .. {hi})",
                {"lo": self.min_deg, "hi": self.max_deg},
            )  # fmt: skip
        steps = span / self.step_deg
        if abs(steps - round(steps)) > 1e-9 * max(1.0, steps):
            raise PydanticCustomError(
                "bad_step", "max_deg - min_deg = {span} is not a whole number of step_deg = {step}",
                {"span": span, "step": self.step_deg},
            )  # fmt: skip
        return self


class RedundancyModel(StrictModel):
    """What to sample at every pose."""

    parameterisation: Literal["swivel", "e1"] | None = Field(
        default=None,
        description="swivel: elbow swivel angle β (seed 000 §2.2); e1: joint-3 angle (KUKA's E1). "
        "Required for 7-DOF arms, absent for planar arms",
    )
    step_deg: SamplingStepDeg | None = Field(
        default=None,
        description="grid step of β or E1 over [-180, 180) (deg); must divide 360",
    )
    swivel_reference: Literal["seed", "stereographic"] = Field(
        default="seed",
        description="what β is measured from: seed (seed 000's projection of base z, singular along the "
        "vertical through the shoulder) or stereographic (Elias & Wen 2024, singular only with the wrist "
        "straight below the shoulder); also the β reported for E1 plans",
    )
    tool_rotation: ToolRotationModel | None = Field(
        default=None, description="tool rotation grid of drill poses (the pointing angle θ of a planar arm)"
    )

    @field_validator("step_deg")
    @classmethod
    def _divides_circle(cls, value: float | None) -> float | None:
        if value is not None:
            count = 360.0 / value
            if abs(count - round(count)) > 1e-9 * count:
                raise PydanticCustomError(
                    "bad_step", "step_deg = {step} does not divide 360 (e.g. 1, 2, 2.5, 3, 4, 5, 6, 10)",
                    {"step": value},
                )  # fmt: skip
        return value


class ObjectiveModel(StrictModel):
    """The index whose worst value along the path is optimised, and constraints."""

    model_config = ConfigDict(json_schema_extra=_one_of_schema(("maximise", "minimise")))

    maximise: Literal["lambda_sat", "stiffness", "clearance"] | None = Field(
        default=None,
        description="lambda_sat: force capacity (seed 001); stiffness: along η (seed 000); "
        "clearance: the smallest signed distance between the robot and the cell (needs environment)",
    )
    minimise: Literal["condition_number"] | None = Field(
        default=None, description="condition_number: of the TCP Jacobian (seed 002)"
    )
    stiffness_direction: Direction | None = Field(
        default=None, description="η for poses that give none (base frame); default: the task force's direction"
    )
    lambda_sat_min: NonNegative | None = Field(default=None, description="states below this λ_sat are excluded")
    condition_number_max: Annotated[float, Strict(), Field(ge=1)] | None = Field(
        default=None, description="states above this condition number are excluded"
    )
    stiffness_min_n_per_m: Positive | None = Field(
        default=None, description="states below this stiffness along η are excluded (N/m)"
    )

    @model_validator(mode="after")
    def _one_goal(self) -> ObjectiveModel:
        _exactly_one(self, ("maximise", "minimise"), "objective")
        return self


class LimitsModel(StrictModel):
    """Largest steps between consecutive poses."""

    max_parameter_step_deg: Positive = Field(le=360, description="largest step of β or E1 (deg)")
    max_tool_rotation_step_deg: Positive = Field(
        default=360.0, le=360, description="largest step of the tool rotation (deg); 360: no bound"
    )
    max_joint_step_deg: Positive = Field(le=360, description="largest step of any joint (deg)")
    allow_branch_change: StrictBool = Field(default=False, description="may the IK branch change between poses")
    min_clearance_m: Annotated[float, Strict(), Field(ge=0, le=10)] | None = Field(
        default=None,
        description="states whose clearance (robot to cell and to itself) is below this are excluded (m); "
        "with an environment section the default is 0: no state in collision",
    )


class WrenchModel(StrictModel):
    """The force and moment the tool applies to the environment, moment about the TCP."""

    force_n: Vec3 = Field(default=[0.0, 0.0, 0.0], description="force (N)")
    moment_nm: Vec3 = Field(default=[0.0, 0.0, 0.0], description="moment about the TCP (N·m)")
    frame: Literal["tcp", "base"] = Field(description="the frame the components are written in")


_POSE_ORIENTATIONS = (*_ORIENTATIONS, "approach")


class _PoseAttributes(_Oriented):
    """What a pose and a generate entry share besides their positions."""

    model_config = ConfigDict(json_schema_extra=_one_of_schema(_POSE_ORIENTATIONS))
    orientation_keys = _POSE_ORIENTATIONS

    approach: Direction | None = Field(
        default=None,
        description="drill poses: the direction the TCP z axis points (any length), in the pose's frame; "
        "the rotation about it is the sampled tool rotation",
    )
    frame: Name = Field(default="base", description="the frame position and orientation are given in")
    kind: Literal["drill", "mill", "contact"] = Field(
        description="drill: rotation about tool z free (5 DOF); mill, contact: all 6 DOF"
    )
    wrench: WrenchModel | None = Field(default=None, description="default: no wrench")
    stiffness_direction: Direction | None = Field(default=None, description="η of this pose (base frame)")
    segment_break: StrictBool = Field(
        default=False, description="the robot may reconfigure freely before this pose (the first generated one)"
    )

    @model_validator(mode="after")
    def _approach_only_for_drilling(self) -> _PoseAttributes:
        if self.approach is not None and self.kind != "drill":
            raise PydanticCustomError(
                "approach_not_drill",
                "approach fixes only the TCP z axis, so it needs kind drill (a {kind} pose constrains all "
                "6 DOF: give quaternion_wxyz, rotation_matrix or euler_deg)",
                {"kind": self.kind},
            )
        return self

    def rotation(self) -> FloatArray:
        """The orientation in the pose's frame ``(3, 3)``; an approach is completed by :func:`approach_rotation`."""
        if self.approach is not None:
            return approach_rotation(np.asarray(self.approach, dtype=float))
        return super().rotation()


class PoseModel(_PoseAttributes):
    """One TCP pose in the base frame or a named frame."""

    related_keys = ("generate",)
    name: Name
    position_m: Vec3 = Field(description="TCP position in the pose's frame (m)")


class HolesModel(StrictModel):
    """A row of count points from first_m, pitch_m apart."""

    first_m: Vec3 = Field(description="first point (m, in the entry's frame)")
    pitch_m: Vec3 = Field(description="step from one point to the next (m)")
    count: Count


# The hole pattern (pipeline.tasks.generators.hole_pattern). Each generator model is named after its
# YAML key (holes, grid, line, arc), and the name is the schema's $defs key, so it stays GridModel.
class GridModel(StrictModel):
    """count[1] rows of count[0] points: first_m + i pitch_m[0] + j pitch_m[1], row by row."""

    first_m: Vec3 = Field(description="first point (m, in the entry's frame)")
    pitch_m: Annotated[list[Vec3], Field(min_length=2, max_length=2)] = Field(
        description="[step along a row, step from row to row] (m)"
    )
    count: Annotated[list[Count], Field(min_length=2, max_length=2)] = Field(description="[points per row, rows]")
    serpentine: StrictBool = Field(default=False, description="reverse every other row (boustrophedon)")


class LineModel(StrictModel):
    """A straight segment sampled at equal steps of at most spacing_m, both ends included."""

    start_m: Vec3
    end_m: Vec3
    spacing_m: Positive


class ArcModel(StrictModel):
    """A circular arc about axis through centre_m, from start_m by angle_deg (right-hand
    rule), sampled at equal steps of at most spacing_m of arc length, both ends included."""

    centre_m: Vec3
    start_m: Vec3
    axis: Direction = Field(description="rotation axis (in the entry's frame, any length)")
    angle_deg: Real = Field(ge=-360, le=360, description="swept angle (deg), non-zero")
    spacing_m: Positive

    @field_validator("angle_deg")
    @classmethod
    def _nonzero_angle(cls, value: float) -> float:
        if value == 0:
            raise PydanticCustomError("zero_angle", "the arc must sweep a non-zero angle", {})
        return value


class GeneratorModel(StrictModel):
    """Exactly one way of making positions."""

    model_config = ConfigDict(json_schema_extra=_one_of_schema(("holes", "grid", "line", "arc")))

    holes: HolesModel | None = None
    grid: GridModel | None = None
    line: LineModel | None = None
    arc: ArcModel | None = None

    @model_validator(mode="after")
    def _one_generator(self) -> GeneratorModel:
        _exactly_one(self, ("holes", "grid", "line", "arc"), "generate")
        return self


class GenerateModel(_PoseAttributes):
    """Poses made by a generator, all with this entry's orientation, kind and wrench,
    named {name}-{k} with k counting from 1, zero-padded (hole-01 ... hole-13)."""

    related_keys = ("position_m",)
    alternative = "a generate: entry takes its positions (position_m) from its generator"
    generate: GeneratorModel
    name: Name = Field(description="prefix of the generated pose names")
    segment_break_between: StrictBool = Field(
        default=False, description="the robot may reconfigure freely between the generated poses"
    )


def _pose_form(data: Any) -> str | None:
    if not isinstance(data, dict):
        return None
    return "<generate>" if "generate" in data else "<pose>"


PoseEntry = Annotated[
    Annotated[PoseModel, Tag("<pose>")] | Annotated[GenerateModel, Tag("<generate>")],
    Discriminator(_pose_form),
]


Extent = Annotated[float, Strict(), Field(gt=0, le=100)]


class BoxShapeModel(StrictModel):
    """A box centred on the obstacle frame."""

    size_m: Annotated[list[Extent], Field(min_length=3, max_length=3)] = Field(
        description="full side lengths along the obstacle frame's x, y, z (m)"
    )


class CylinderShapeModel(StrictModel):
    """A finite cylinder centred on the obstacle frame, axis along its z."""

    radius_m: Extent
    length_m: Extent


class SphereShapeModel(StrictModel):
    """A sphere centred on the obstacle frame."""

    radius_m: Extent


class HalfspaceShapeModel(StrictModel):
    """The solid z <= 0 of the obstacle frame (a table top: its surface is the frame's xy plane)."""


class MeshShapeModel(StrictModel):
    """An STL or OBJ file, taken as its convex hull, vertices in the obstacle frame."""

    file: Text = Field(description="path relative to the task file")
    scale: Annotated[float, Strict(), Field(gt=0, le=1000)] = Field(
        default=1.0, description="factor from the file's units to m (0.001 for a file in mm)"
    )


SHAPE_KEYS = ("box", "cylinder", "sphere", "halfspace", "mesh")
RobotBody = Literal["link_0", "link_1", "link_2", "link_3", "link_4", "link_5", "link_6", "link_7", "tool"]


class ObstacleModel(_Oriented):
    """A named solid of the cell with its pose in the base frame (orientation optional: default none)."""

    model_config = ConfigDict(json_schema_extra=_one_of_schema(SHAPE_KEYS))

    name: Name
    box: BoxShapeModel | None = None
    cylinder: CylinderShapeModel | None = None
    sphere: SphereShapeModel | None = None
    halfspace: HalfspaceShapeModel | None = None
    mesh: MeshShapeModel | None = None
    position_m: Annotated[
        list[Annotated[float, Strict(), Field(ge=-100, le=100)]], Field(min_length=3, max_length=3)
    ] = Field(default=[0.0, 0.0, 0.0], description="origin of the obstacle frame in the frame `frame` (m)")
    frame: Name = Field(default="base", description="the frame position and orientation are given in")
    workpiece: StrictBool = Field(
        default=False, description="the tool works on this solid: tool contact is not a collision"
    )
    allowed_contacts: Annotated[list[RobotBody], Field(max_length=9)] = Field(
        default=[], description="robot bodies that may touch this solid (e.g. link_0 for the table under the base)"
    )

    @model_validator(mode="after")
    def _one_orientation(self) -> ObstacleModel:
        _exactly_one(self, SHAPE_KEYS, "obstacle shape")
        given = [n for n in ("quaternion_wxyz", "rotation_matrix", "euler_deg") if getattr(self, n) is not None]
        if len(given) > 1:
            raise PydanticCustomError(
                "exactly_one", "orientation: give at most one of quaternion_wxyz, rotation_matrix, euler_deg "
                "(got {got})", {"got": " and ".join(given)},
            )  # fmt: skip
        return self

    def rotation(self) -> FloatArray:
        """The obstacle frame's orientation in the base frame (identity when none is given)."""
        if self.quaternion_wxyz is None and self.rotation_matrix is None and self.euler_deg is None:
            return np.eye(3)
        return super().rotation()


class TaskDocument(StrictModel):
    """A task file: robot, tool, redundancy grid, objective, limits and poses."""

    model_config = ConfigDict(
        title="plan task file",
        json_schema_extra={
            "description": "A batch planning task for a redundant arm. Degrees in *_deg keys, lengths in "
            "*_m, forces in *_n, moments in *_nm; poses are TCP poses in the robot's base frame or a named frame."
        },
    )

    name: Name
    robot: Text = Field(description="robot model: iiwa14, iiwa7, planar3")
    frames: dict[Name, FrameModel] = Field(
        default={}, description="named frames (a plate, a fixture), each a pose in the base or another named frame"
    )
    mass_set: Text | None = Field(default=None, description="inertial parameter set; default: the robot's first")
    tool: ToolModel | None = Field(default=None, description="default: none, the TCP is the flange")
    redundancy: RedundancyModel
    objective: ObjectiveModel
    limits: LimitsModel
    mode: Literal["varying", "constant-beta", "constant-e1", "fixed"] = Field(
        default="varying", description="how the redundancy parameter may vary along the path"
    )
    fixed_deg: Real = Field(
        default=0.0, ge=-180, le=180, description="β or E1 of mode fixed and of the standard baseline (deg)"
    )
    poses: list[PoseEntry] = Field(min_length=1, description="poses and generate: entries, in path order")
    environment: Annotated[list[ObstacleModel], Field(max_length=256)] | None = Field(
        default=None,
        description="the cell: named obstacles; when given (even empty) every state is checked for collision "
        "with the cell and with the robot itself",
    )
