"""The MCAP archive's channels: one pydantic model per message kind.

Every channel carries JSON messages (``message_encoding="json"``) described by a JSON
Schema (``encoding="jsonschema"``) generated from these models; the schema record's
name is the model's title. ``/tf``, ``/plan/tcp_path`` and ``/joint_states`` use
Foxglove's well-known schema names and field layout (``foxglove.FrameTransforms``,
``foxglove.PosesInFrame``, ``foxglove.JointStates``) so the archive opens in Foxglove;
``/joint_states`` repeats ``/robot/joint_states`` in Foxglove's layout. The heat maps are
``foxglove.Grid`` messages whose ``data`` (base64, as Foxglove's JSON schemas encode
``bytes``) holds float64 cells (:mod:`pipeline.record.heatmap_grid`), with their axes in a
``pipeline.HeatMapAxes`` message. Per-pose channels
put pose ``i`` at log time ``i`` s (``POSE_PERIOD_NS``) with ``sequence = i``; the
others hold one message at time 0. Bump :data:`SCHEMA_VERSION` whenever a model
changes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field

from pipeline.record.json_codec import JsonValue, canonical_bytes
from pipeline.record.summary import Baselines, Document, Limits, ObjectiveRow, PoseRow, ToolRow, Warnings

# 2: KUKA turn; 3: /joint_states (foxglove.JointStates); 4: swivel reference clearance;
# 5: /plan/config's objective, limits and tool typed field by field (the same messages as 4);
# 6: heat maps as foxglove.Grid messages of float64 cells, their axes and path cells in /plan/*heatmap_axes
SCHEMA_VERSION = 6
POSE_PERIOD_NS = 1_000_000_000
BASE_FRAME = "link_0"

_STRICT = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


class Time(Document):
    """A timestamp: whole seconds and nanoseconds since the start of the path."""

    model_config = ConfigDict(**_STRICT, title="time")

    sec: int = Field(ge=0)
    nsec: int = Field(ge=0, le=999_999_999)


class Vector3(Document):
    """A 3-vector (m for positions)."""

    model_config = ConfigDict(**_STRICT, title="foxglove.Vector3")

    x: float
    y: float
    z: float


class Quaternion(Document):
    """A unit quaternion (x, y, z, w)."""

    model_config = ConfigDict(**_STRICT, title="foxglove.Quaternion")

    x: float
    y: float
    z: float
    w: float


class FrameTransform(Document):
    """The child frame's pose in the parent frame (translation applied first, then rotation)."""

    model_config = ConfigDict(**_STRICT, title="foxglove.FrameTransform")

    timestamp: Time
    parent_frame_id: str
    child_frame_id: str
    translation: Vector3
    rotation: Quaternion


class FrameTransforms(Document):
    """Every URDF joint's parent-from-child transform at one pose of the path."""

    model_config = ConfigDict(**_STRICT, title="foxglove.FrameTransforms")

    transforms: list[FrameTransform]


class Pose(Document):
    """A position (m) and orientation."""

    model_config = ConfigDict(**_STRICT, title="foxglove.Pose")

    position: Vector3
    orientation: Quaternion


class PosesInFrame(Document):
    """The planned TCP poses of the whole path, base frame."""

    model_config = ConfigDict(**_STRICT, title="foxglove.PosesInFrame")

    timestamp: Time
    frame_id: str
    poses: list[Pose]


class JointState(Document):
    """Joint angles (rad) and torques (N·m) at one pose, fields as in ROS sensor_msgs/JointState."""

    model_config = ConfigDict(**_STRICT, title="pipeline.JointState")

    timestamp: Time
    name: list[str]
    position: list[float] = Field(description="Joint angles (rad).")
    effort: list[float] = Field(description="Joint torques at the plan, gravity and task wrench (N·m).")


class FoxgloveJointState(Document):
    """One joint's angle (rad) and torque (N·m), Foxglove's ``JointState`` layout."""

    model_config = ConfigDict(**_STRICT, title="foxglove.JointState")

    name: str = Field(description="URDF joint name.")
    position: float = Field(description="Joint angle (rad).")
    effort: float = Field(description="Joint torque at the plan, gravity and task wrench (N·m).")


class FoxgloveJointStates(Document):
    """Every actuated joint at one pose, Foxglove's well-known ``JointStates`` schema."""

    model_config = ConfigDict(**_STRICT, title="foxglove.JointStates")

    timestamp: Time
    joints: list[FoxgloveJointState]


class TaskMessage(Document):
    """The task as loaded (SI units) and the SHA-256 of its file."""

    model_config = ConfigDict(**_STRICT, title="pipeline.Task")

    name: str
    file_sha256: str
    document: dict[str, Any]


class RobotMessage(Document):
    """The robot: URDF of arm and tool, actuated joint names and torque limits."""

    model_config = ConfigDict(**_STRICT, title="pipeline.Robot")

    name: str
    urdf: str = Field(description="URDF text: links link_0..link_7, flange, tool, tcp.")
    joint_names: list[str]
    tau_max_nm: list[float] = Field(description="Torque limits |tau_i| <= tau_max_i (N·m).")


class PlanConfig(Document):
    """The objective, path limits and tool the plan was made with."""

    model_config = ConfigDict(**_STRICT, title="pipeline.PlanConfig")

    objective: ObjectiveRow
    limits: Limits
    tool: ToolRow
    warnings: Warnings


class TcpWrench(Document):
    """The planned TCP pose at one pose and the wrench the tool applies there, base frame."""

    model_config = ConfigDict(**_STRICT, title="pipeline.TcpWrench")

    pose_index: int = Field(ge=0)
    frame_id: str
    matrix: list[Annotated[list[float], Field(min_length=4, max_length=4)]] = Field(
        min_length=4, max_length=4, description="4x4 homogeneous TCP pose, rows, base frame (m)."
    )
    force_n: list[float] = Field(min_length=3, max_length=3, description="Force applied by the tool (N).")
    moment_nm: list[float] = Field(min_length=3, max_length=3, description="Moment about the TCP (N·m).")


class Vector2(Document):
    """A 2-vector (Foxglove's ``Vector2``)."""

    model_config = ConfigDict(**_STRICT, title="foxglove.Vector2")

    x: float
    y: float


class PackedElementField(Document):
    """One field of every cell of a ``foxglove.Grid``: its name, byte offset and numeric type."""

    model_config = ConfigDict(**_STRICT, title="foxglove.PackedElementField")

    name: str = Field(description="Name of the field: the heat map's index name.")
    offset: int = Field(ge=0, description="Byte offset of the field within a cell.")
    type: int = Field(
        ge=0,
        le=8,
        description=(
            "foxglove.NumericType: 0 UNKNOWN, 1 UINT8, 2 INT8, 3 UINT16, 4 INT16, 5 UINT32, 6 INT32, "
            "7 FLOAT32, 8 FLOAT64 (the heat maps use 8, little-endian IEEE 754)."
        ),
    )


class Grid(Document):
    """One pose's heat-map column as Foxglove's well-known ``Grid``: a ``(B, K)`` array of float64 cells."""

    model_config = ConfigDict(**_STRICT, title="foxglove.Grid")

    timestamp: Time
    frame_id: str = Field(description="Frame of the grid: 'heatmap', a frame of its own (not in /tf).")
    pose: Pose = Field(description="Origin of the grid's corner in frame_id: the identity.")
    column_count: int = Field(ge=0, description="Number of grid columns: the K branches.")
    cell_size: Vector2 = Field(description="Size of one cell (1 x 1: the grid is a table, not a place in the cell).")
    row_stride: int = Field(ge=0, description="Bytes between rows in data (8 K).")
    cell_stride: int = Field(ge=0, description="Bytes between cells within a row in data (8).")
    fields: list[PackedElementField] = Field(description="Fields of a cell: one FLOAT64 named after the index.")
    data: str = Field(
        json_schema_extra={"contentEncoding": "base64"},
        description=(
            "Base64 of the cells, row-major: row b (parameter_rad[b]) after row b-1, in each row the "
            "branches k = 0..K-1; each cell a little-endian float64, NaN where infeasible, +-inf as IEEE values."
        ),
    )


class HeatMapAxes(Document):
    """What the cells of a heat map's ``foxglove.Grid`` messages stand for, and the cells the plan takes."""

    model_config = ConfigDict(**_STRICT, title="pipeline.HeatMapAxes")

    index_name: str = Field(description="The index in the cells (the grid field's name), e.g. lambda_sat.")
    parameter_rad: list[float] = Field(description="Row b's redundancy parameter sample (β or E1, rad), ascending.")
    branch_count: int = Field(ge=0, description="Number of IK branches K: column k is branch k (KUKA status bits).")
    path_parameter_index: list[Annotated[int, Field(ge=0)]] = Field(
        description="Row b the plan takes, per pose in path order."
    )
    path_branch: list[Annotated[int, Field(ge=0)]] = Field(
        description="Branch k the plan takes, per pose in path order."
    )


@dataclass(frozen=True)
class ChannelSpec:
    """A channel of the archive: topic, message model and how often it is written."""

    topic: str
    model: type[Document]
    per_pose: bool
    required: bool
    description: str

    @property
    def schema_name(self) -> str:
        """The schema record's name: the model's title."""
        return str(self.model.model_config["title"])


CHANNELS: tuple[ChannelSpec, ...] = (
    ChannelSpec("/task", TaskMessage, False, True, "The task as loaded, SI units, and its file's SHA-256."),
    ChannelSpec("/robot/urdf", RobotMessage, False, True, "URDF of arm and tool, joint names, torque limits."),
    ChannelSpec("/plan/config", PlanConfig, False, True, "Objective, path limits and tool of the plan."),
    ChannelSpec("/plan/baselines", Baselines, False, True, "The plan against its baselines (summary.json baselines)."),
    ChannelSpec("/plan/poses", PoseRow, True, True, "One summary.json pose row per pose."),
    ChannelSpec("/plan/tcp", TcpWrench, True, True, "TCP pose and task wrench per pose, base frame."),
    ChannelSpec("/plan/tcp_path", PosesInFrame, False, True, "All planned TCP poses (Foxglove path)."),
    ChannelSpec(
        "/plan/heatmap_axes", HeatMapAxes, False, False, "The heat map's index, parameter samples, path cells."
    ),
    ChannelSpec("/plan/heatmap", Grid, True, False, "Heat map column per pose, float64 cells (with a heat map)."),
    ChannelSpec("/plan/clearance_heatmap_axes", HeatMapAxes, False, False, "The clearance heat map's axes (a cell)."),
    ChannelSpec("/plan/clearance_heatmap", Grid, True, False, "Clearance heat map column per pose (a cell)."),
    ChannelSpec("/robot/joint_states", JointState, True, True, "Joint angles and torques per pose."),
    ChannelSpec("/tf", FrameTransforms, True, True, "Every URDF joint transform per pose (Foxglove)."),
    ChannelSpec("/joint_states", FoxgloveJointStates, True, True, "Joint angles and torques per pose (Foxglove)."),
)
CHANNELS_BY_TOPIC = {spec.topic: spec for spec in CHANNELS}


def _inline(node: JsonValue, definitions: dict[str, JsonValue]) -> JsonValue:
    if isinstance(node, dict):
        if "$ref" in node:
            target = _inline(definitions[node["$ref"].rsplit("/", 1)[-1]], definitions)
            extra = {key: _inline(value, definitions) for key, value in node.items() if key != "$ref"}
            return {**target, **extra}
        return {key: _inline(value, definitions) for key, value in node.items() if key != "$defs"}
    if isinstance(node, list):
        return [_inline(item, definitions) for item in node]
    return node


def json_schema(model: type[BaseModel]) -> dict[str, JsonValue]:
    """The JSON Schema of ``model`` with every ``$ref`` inlined (self-contained, as
    Foxglove's own schemas are)."""
    schema = model.model_json_schema()
    inlined: dict[str, JsonValue] = _inline(schema, schema.get("$defs", {}))
    return inlined


def schema_bytes(model: type[BaseModel]) -> bytes:
    """The schema record's data and the committed file's content for ``model``."""
    return canonical_bytes(json_schema(model), indent=2)


def schema_models() -> dict[str, type[BaseModel]]:
    """Each distinct schema of the archive by name, sorted."""
    return dict(sorted((spec.schema_name, spec.model) for spec in CHANNELS))
