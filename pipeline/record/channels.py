"""The MCAP archive's channels: one pydantic model per message kind.

Every channel carries JSON messages (``message_encoding="json"``) described by a JSON
Schema (``encoding="jsonschema"``) generated from these models; the schema record's
name is the model's title. ``/tf``, ``/plan/tcp_path`` and ``/joint_states`` use
Foxglove's well-known schema names and field layout (``foxglove.FrameTransforms``,
``foxglove.PosesInFrame``, ``foxglove.JointStates``) so the archive opens in Foxglove;
``/joint_states`` repeats ``/robot/joint_states`` in Foxglove's layout. Per-pose channels
put pose ``i`` at log time ``i`` s (``POSE_PERIOD_NS``) with ``sequence = i``; the
others hold one message at time 0. Bump :data:`SCHEMA_VERSION` whenever a model
changes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field

from pipeline.record.json_codec import JsonValue, canonical_bytes
from pipeline.record.summary import Baselines, Document, Limits, NullReasons, ObjectiveRow, PoseRow, ToolRow, Warnings

# 2: KUKA turn; 3: /joint_states (foxglove.JointStates); 4: swivel reference clearance;
# 5: /plan/config's objective, limits and tool typed field by field (the same messages as 4)
SCHEMA_VERSION = 5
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


class HeatMapRow(Document):
    """One pose's column of the heat map: the index over (parameter × branch)."""

    model_config = ConfigDict(**_STRICT, title="pipeline.HeatMapRow")

    pose_index: int = Field(ge=0)
    index_name: str
    parameter_rad: list[float] = Field(description="Redundancy parameter samples (β or E1, rad), ascending.")
    values: list[list[float | None]] = Field(
        description=(
            "values[b][k]: index at parameter_rad[b] on branch k; null where infeasible, "
            "or where null_reasons gives 'inf' or '-inf' for 'values/b/k'."
        )
    )
    path_parameter_index: int = Field(ge=0, description="Row b the plan takes at this pose.")
    path_branch: int = Field(ge=0, description="Branch k the plan takes at this pose.")
    null_reasons: NullReasons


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
    ChannelSpec("/plan/heatmap", HeatMapRow, True, False, "Heat map column per pose (present with a heat map)."),
    ChannelSpec("/plan/clearance_heatmap", HeatMapRow, True, False, "Clearance heat map column per pose (a cell)."),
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
