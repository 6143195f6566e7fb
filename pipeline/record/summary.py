"""``summary.json``: the plan in one reviewable file, and the models that define it.

The summary is a JSON object with keys ``poses`` (one :class:`PoseRow` per pose, in
path order), ``baselines`` (:class:`Baselines`), ``objective`` (:class:`ObjectiveRow`),
``limits`` (:class:`Limits`), ``tool`` (:class:`ToolRow`), ``warnings`` (a list of
:class:`WarningRow` objects ``{code, message, pose}``, see :mod:`pipeline.run_warnings`)
and, with an environment, ``clearance`` (:class:`Clearance`). No object allows other
keys. The same pose rows are the ``/plan/poses`` messages of the MCAP archive, and
``objective``, ``limits``, ``tool`` and ``warnings`` its ``/plan/config`` message, so
the models here are the single definition of both.

Units are SI (m, rad, N/m) except where a field's name says otherwise
(``deflection_um`` is in µm). Positions and orientations are of the TCP in the
robot's base frame. A ``null`` float is explained in the enclosing object's
``null_reasons`` (see :mod:`pipeline.record.json_codec`); ``lambda_sat`` is ``null``
when the force capacity is unbounded (no joint saturates along the wrench).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal, Protocol

from pydantic import BaseModel, ConfigDict, Field

from pipeline.record.json_codec import NULL_REASONS, JsonValue, canonical_bytes, indented_bytes_with_rows, json_ready
from pipeline.record.json_rows import RowTable
from pipeline.record.output_dir import atomic_write_bytes

BASELINE_NAMES = (
    "standard",
    "best_constant",
    "grid_optimum",
    "refined",
    "per_pose_grid_best",
    "per_pose_continuous_best",
)

_STRICT = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)

NullReasons = Annotated[
    dict[str, str],
    Field(
        default_factory=dict,
        description="Why a float of this object is null: field path -> 'inf', '-inf' or 'nan'.",
    ),
]
Index = Annotated[float | None, Field(description="null when not finite; see null_reasons")]


class Document(BaseModel):
    """A model of a JSON object the record stage writes; messages are built as these."""

    def json_object(self) -> dict[str, JsonValue]:
        """The JSON object as written: the fields that were given, ``null_reasons`` only when not empty."""
        out: dict[str, JsonValue] = json_ready(self.model_dump(exclude_unset=True, by_alias=True))
        return out

    def number(self, field: str) -> float:
        """Float field ``field`` (or extra key) as a number: its value, or the ``inf``, ``-inf``
        or NaN its ``null`` stands for (``null_reasons``; NaN when none is given)."""
        value = getattr(self, field) if field in type(self).model_fields else (self.model_extra or {}).get(field)
        if value is not None:
            return float(value)
        reasons: dict[str, str] = getattr(self, NULL_REASONS, None) or {}
        return float(reasons.get(field, "nan"))


class PoseRow(Document):
    """One pose of the plan: where the TCP is, the chosen redundancy, and its indices."""

    model_config = ConfigDict(**_STRICT, title="pipeline.PoseRow")

    name: str = Field(description="Pose name from the task file.")
    position_m: list[float] = Field(min_length=3, max_length=3, description="TCP position, base frame (m).")
    quaternion_wxyz: list[float] = Field(
        min_length=4, max_length=4, description="TCP orientation, base frame, unit quaternion (w, x, y, z)."
    )
    q_rad: list[float] = Field(min_length=7, max_length=7, description="Joint angles A1..A7 (rad), controller signs.")
    beta_rad: float = Field(description="Swivel angle of the elbow (rad), from the task's swivel reference.")
    swivel_reference_clearance_rad: float = Field(
        ge=0.0,
        description="Angle between the shoulder-wrist direction and the singular set of the swivel reference (rad).",
    )
    tool_rotation_rad: float = Field(description="Rotation about the tool z axis chosen for the pose (rad).")
    branch: int = Field(ge=0, le=7, description="IK branch, equal to the KUKA status bits.")
    e1_rad: float = Field(description="KUKA redundancy value E1, the A3 angle (rad).")
    status: int = Field(ge=0, le=7, description="KUKA status bits: 1 overhead, 2 A4 < 0, 4 A6 <= 0.")
    turn: int = Field(ge=0, le=127, description="KUKA turn bits: bit i set when axis A(i+1) < 0.")
    lambda_sat: Index = Field(
        description="Force capacity index: largest multiple of the task wrench (null: unbounded)."
    )
    saturating_joint: int | None = Field(ge=1, le=7, description="1-based joint that saturates first (null: none).")
    stiffness_n_per_m: Index = Field(description="Translational stiffness along the task direction (N/m).")
    deflection_um: Index = Field(description="Magnitude of the TCP translation under the task wrench (µm).")
    condition_number: Index = Field(description="Condition number of the TCP Jacobian.")
    singular: list[bool] = Field(description="Singularity flags of the configuration.")
    clearance_m: Index = Field(
        default=None,
        description="Smallest signed distance between the robot and the cell or itself (m, coal; negative: "
        "penetration); present when the task has an environment.",
    )
    nearest_pair: str | None = Field(default=None, description="The pair at that distance, e.g. 'link_4 vs clamp'.")
    nearest_points_m: list[Annotated[list[float], Field(min_length=3, max_length=3)]] | None = Field(
        default=None, min_length=2, max_length=2, description="The nearest points of that pair, base frame (m)."
    )
    null_reasons: NullReasons


class BaselineSeries(Document):
    """The objective index along the path for one strategy, and its worst value."""

    model_config = ConfigDict(**_STRICT, title="pipeline.BaselineSeries")

    worst: Index = Field(description="Worst value of the objective index along the path.")
    values: list[float | None] = Field(description="Objective index at every pose, in path order (null: not finite).")
    null_reasons: NullReasons


class GainPercent(Document):
    """Gain of the plan's worst value over each baseline's, percent, keyed by baseline name."""

    model_config = ConfigDict(extra="allow", strict=True, allow_inf_nan=False, title="pipeline.GainPercent")

    __pydantic_extra__: dict[str, float | None] = Field(init=False)
    null_reasons: NullReasons


class GridBaselines(Document):
    """An index along the path of the three plans made on the grid alone."""

    model_config = ConfigDict(**_STRICT, title="pipeline.GridBaselines")

    standard: BaselineSeries = Field(description="The standard fixed redundancy value.")
    best_constant: BaselineSeries = Field(description="The best constant redundancy value.")
    grid_optimum: BaselineSeries = Field(description="The optimum over the sampled grid (dynamic programming).")


class Baselines(GridBaselines):
    """The plan against its baselines on the objective index."""

    model_config = ConfigDict(**_STRICT, title="pipeline.Baselines")

    refined: BaselineSeries = Field(description="The grid optimum after convex refinement: the plan.")
    per_pose_grid_best: BaselineSeries = Field(
        description="Best grid value of every pose taken on its own; not a bound: plans off the grid may beat it."
    )
    per_pose_continuous_best: BaselineSeries = Field(
        description=(
            "Best value of every pose taken on its own and refined off the grid (a local search, not a certified "
            "bound), never below the plan's value there; null when refinement is off."
        )
    )
    gain_percent: GainPercent = Field(description="Positive: the plan is better (null: undefined).")
    reasons: dict[str, str] = Field(
        default_factory=dict,
        description="Why a baseline has no value, by baseline name, e.g. standard: "
        "'β = 0° leaves the joint limits at press-03'.",
    )
    null_reasons: NullReasons


class Refinement(Document):
    """How the convex refinement of the grid plan went."""

    model_config = ConfigDict(**_STRICT, title="pipeline.Refinement")

    status: Literal["improved", "not_improved", "skipped"] = Field(
        description="improved; not_improved: no step improved the worst value, the grid plan is kept; "
        "skipped: nothing to refine."
    )
    improvement: float | None = Field(
        description="How much better the refined worst value is than the grid plan's (objective index units, >= 0)."
    )
    iterations: int = Field(ge=0, description="Linear programs solved.")
    solver_s: float = Field(ge=0.0, description="Time spent inside the solver (s).")
    message: str = Field(description="Why the refinement stopped, one sentence for people.")
    null_reasons: NullReasons


class ObjectiveRow(Document):
    """The optimised index, how it is read, the task's bounds on the other indices, and the refinement."""

    model_config = ConfigDict(**_STRICT, title="pipeline.Objective")

    kind: Literal["lambda_sat", "stiffness", "condition_number", "clearance"] = Field(
        description="Index whose worst value along the path is optimised."
    )
    index: str = Field(
        description="The pose-row field of that index: lambda_sat, stiffness_n_per_m (N/m), condition_number or "
        "clearance_m (m)."
    )
    sense: str = Field(description="maximise or minimise: whether a larger or a smaller index is better.")
    mode: Literal["varying", "constant-beta", "constant-e1", "fixed"] = Field(
        description="How the redundancy may vary along the path."
    )
    parameterisation: Literal["swivel", "e1", "none"] = Field(
        description="The redundancy parameter: the swivel angle β, KUKA's E1, or none (planar arm)."
    )
    lambda_sat_min: float | None = Field(description="Smallest force capacity a state may have (null: no bound).")
    condition_number_max: float | None = Field(
        description="Largest condition number a state may have (null: no bound)."
    )
    stiffness_min_n_per_m: float | None = Field(
        description="Smallest stiffness along the task direction a state may have (N/m; null: no bound)."
    )
    refinement: Refinement | None = Field(description="The convex refinement (null: refinement is off).")


class Limits(Document):
    """The path limits of the task."""

    model_config = ConfigDict(**_STRICT, title="pipeline.Limits")

    max_parameter_step_rad: float = Field(gt=0.0, description="Largest step of β or E1 between poses (rad).")
    max_tool_rotation_step_rad: float = Field(gt=0.0, description="Largest step of the tool rotation (rad).")
    max_joint_step_rad: float = Field(gt=0.0, description="Largest step of any joint between poses (rad).")
    allow_branch_change: bool = Field(description="Whether the IK branch may change between poses.")
    min_clearance_m: float | None = Field(
        default=None,
        ge=0.0,
        description="Smallest clearance a state and a joint motion may have (m); present when the task has an "
        "environment.",
    )


class ToolRow(Document):
    """The tool on the flange."""

    model_config = ConfigDict(**_STRICT, title="pipeline.Tool")

    name: str = Field(description="Tool name from the task file.")
    mass_kg: float = Field(ge=0.0, description="Tool mass (kg).")
    com_m: list[float] = Field(min_length=3, max_length=3, description="Centre of mass, flange frame (m).")
    tcp: list[Annotated[list[float], Field(min_length=4, max_length=4)]] = Field(
        min_length=4, max_length=4, description="4x4 homogeneous pose of the TCP in the flange frame, rows (m)."
    )


class WarningRow(Document):
    """A warning about the run (see :mod:`pipeline.run_warnings`)."""

    model_config = ConfigDict(**_STRICT, title="pipeline.Warning")

    code: str = Field(description="Stable snake_case code, e.g. 'wrench_saturates'.")
    message: str = Field(description="One sentence for people.")
    pose: str | None = Field(default=None, description="Name of the pose concerned (null: the whole task).")


Warnings = Annotated[
    list[WarningRow],
    Field(default_factory=list, description="Warnings about the run, in the order they were found."),
]


class CollidingMotion(Document):
    """A joint motion between consecutive poses that comes closer than the clearance limit."""

    model_config = ConfigDict(**_STRICT, validate_by_name=True, title="pipeline.CollidingMotion")

    from_pose: str = Field(  # written "from", a Python keyword
        validation_alias="from", serialization_alias="from", description="Name of the pose the motion starts at."
    )
    to: str = Field(description="Name of the pose the motion ends at.")
    clearance_m: float = Field(description="Smallest clearance along the motion (m; negative: penetration).")
    pair: str = Field(description="The pair at that distance, e.g. 'link_4 vs clamp'.")


class RefusedMotion(CollidingMotion):
    """A colliding motion of an earlier plan, refused by forbidding one grid state before planning again."""

    model_config = ConfigDict(**_STRICT, validate_by_name=True, title="pipeline.RefusedMotion")

    forbidden_state: list[int] = Field(
        min_length=4, max_length=4, description="The grid state (pose, tool rotation, parameter, branch) forbidden."
    )


class MotionChecks(Document):
    """The joint motions between consecutive poses of the plan, checked for collision."""

    model_config = ConfigDict(**_STRICT, title="pipeline.MotionChecks")

    interpolation: Literal["joint"] = Field(description="How a motion is interpolated: linearly in joint space.")
    resolution_rad: float | None = Field(description="Largest joint step between checks (rad; null: not checked).")
    checks: int = Field(ge=0, description="Configurations checked over all motions.")
    worst_m: float | None = Field(description="Smallest clearance over all motions (m; null: no motion).")
    colliding: list[CollidingMotion] = Field(description="The motions below the clearance limit.")
    refused: list[RefusedMotion] = Field(description="The motions refused before this plan, in refusal order.")
    null_reasons: NullReasons


class Clearance(Document):
    """With an environment: the clearance of the plan, of its baselines and of the motions between poses."""

    model_config = ConfigDict(**_STRICT, title="pipeline.Clearance")

    min_clearance_m: float = Field(ge=0.0, description="The task's clearance limit (m).")
    worst_m: float | None = Field(description="Smallest clearance of the plan's poses (m, coal, exact).")
    worst_pose: str = Field(description="Name of the pose at that clearance.")
    worst_pair: str = Field(description="The pair at that distance, e.g. 'link_4 vs clamp'.")
    values_m: list[float | None] = Field(description="Clearance at every pose, in path order (m).")
    baselines: GridBaselines = Field(description="The clearance (m) along the path of the grid plans.")
    motion: MotionChecks
    null_reasons: NullReasons


class Summary(Document):
    """Everything ``summary.json`` holds."""

    model_config = ConfigDict(**_STRICT, title="pipeline.Summary")

    poses: list[PoseRow] = Field(min_length=1)
    baselines: Baselines
    objective: ObjectiveRow
    limits: Limits
    tool: ToolRow
    warnings: Warnings
    clearance: Clearance | None = Field(default=None, description="Present when the task has an environment.")


def normalised_summary(summary: dict[str, Any]) -> dict[str, JsonValue]:
    """``summary`` as plain JSON (non-finite floats nulled with reasons), checked
    against :class:`Summary`. Raises ``pydantic.ValidationError`` (a ``ValueError``)
    naming the bad field."""
    ready: dict[str, JsonValue] = json_ready(summary)
    Summary.model_validate(ready)
    return ready


def summary_bytes(summary: dict[str, Any]) -> bytes:
    """The bytes of ``summary.json``: two-space indent, sorted keys, shortest floats."""
    return canonical_bytes(normalised_summary(summary), indent=2)


def write_summary(path: Path, summary: dict[str, Any]) -> Path:
    """Write ``summary.json`` atomically at ``path``; ``OutputError`` if it cannot."""
    return atomic_write_bytes(path, summary_bytes(summary))


class ReadySummary(Protocol):
    """A summary already converted to JSON (``json_summary``) and checked (``typed_summary``) once."""

    @property
    def json_summary(self) -> dict[str, JsonValue]: ...

    @property
    def typed_summary(self) -> Summary: ...


def write_ready_summary(path: Path, record: ReadySummary, pose_rows: RowTable | None = None) -> Path:
    """:func:`write_summary` of a run record's summary without converting and checking it again:
    the record checks it once (``typed_summary``) and the archive's messages use that check too.
    ``pose_rows``: the :class:`~pipeline.record.json_rows.RowTable` of the summary's pose rows,
    whose column texts the ``/plan/poses`` messages use too (made here when not given)."""
    record.typed_summary  # noqa: B018 (raises for a summary that does not fit the models)
    summary = record.json_summary
    table = pose_rows if pose_rows is not None else RowTable(summary["poses"])
    return atomic_write_bytes(path, indented_bytes_with_rows(summary, "poses", table, indent=2))
