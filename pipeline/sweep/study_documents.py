"""Pydantic models of the study file as a person writes it (format: ``docs/sweep.md``).

They check each block's shape and ranges (a range ``{start, stop, count}`` or
``{start, stop, step}``, steps that divide their span); :mod:`pipeline.sweep.study`
turns a validated :class:`StudyDocument` into a :class:`~pipeline.sweep.study.Study` and
checks what needs the base task.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import Discriminator, Field, Strict, Tag, model_validator
from pydantic_core import PydanticCustomError

from pipeline.robots import ROBOTS
from pipeline.tasks.documents import Name, SamplingStepDeg, StrictModel, Text

# The largest study one file may describe; ``max_variants`` may lower it.
MAX_VARIANTS = 10_000
DEFAULT_MAX_VARIANTS = 1_000
# Relative slack when checking that a range is a whole number of steps.
STEP_TOLERANCE = 1e-9
# Decimals kept of a range's interior values (1e-12 m or deg: far below any resolution).
RANGE_DECIMALS = 12


class _StudyModel(StrictModel):
    """Frozen; no unknown keys (the error suggests the closest), no nulls, finite numbers."""

    null_hint = "give one, or leave the key out"


Number = Annotated[float, Strict()]
Triple = Annotated[list[Number], Field(min_length=3, max_length=3)]


class RangeModel(_StudyModel):
    """Evenly spaced values from ``start`` to ``stop``, both included."""

    start: Number
    stop: Number
    count: Annotated[int, Strict(), Field(ge=1, le=MAX_VARIANTS)] | None = Field(
        default=None, description="number of values"
    )
    step: Annotated[float, Strict(), Field(gt=0)] | None = Field(default=None, description="spacing of the values")

    @model_validator(mode="after")
    def _consistent(self) -> RangeModel:
        if (self.count is None) == (self.step is None):
            raise PydanticCustomError("range_form", "a range gives exactly one of count and step", {})
        if self.stop < self.start:
            raise PydanticCustomError(
                "range_order", "needs start <= stop (got {start} .. {stop})", {"start": self.start, "stop": self.stop}
            )
        if self.count == 1 and self.stop != self.start:
            raise PydanticCustomError("range_count", "count 1 needs start == stop; use a list for one value", {})
        if self.step is not None:
            steps = (self.stop - self.start) / self.step
            if abs(steps - round(steps)) > STEP_TOLERANCE * max(1.0, steps):
                raise PydanticCustomError(
                    "range_step",
                    "stop - start = {span} is not a whole number of step = {step}",
                    {"span": self.stop - self.start, "step": self.step},
                )
            if round(steps) + 1 > MAX_VARIANTS:
                raise PydanticCustomError("range_size", "the range has more than {n} values", {"n": MAX_VARIANTS})
        return self

    def values(self) -> tuple[float, ...]:
        """The range's values, ascending, rounded to :data:`RANGE_DECIMALS` decimals so
        that ``{start: -0.2, stop: 0.2, count: 5}`` gives ``0.1``, not ``0.10000000000000003``."""
        if self.step is not None:
            count = round((self.stop - self.start) / self.step) + 1
            inner = [self.start + k * self.step for k in range(1, count - 1)]
        else:
            count = self.count or 1
            inner = [self.start + (self.stop - self.start) * k / (count - 1) for k in range(1, count - 1)]
        if count == 1:
            return (self.start,)
        return (self.start, *(round(v, RANGE_DECIMALS) for v in inner), self.stop)


def _axis_form(data: Any) -> str | None:
    if isinstance(data, list):
        return "<list>"
    return "<range>" if isinstance(data, dict) else None


NumberAxis = Annotated[
    Annotated[Annotated[list[Number], Field(min_length=1, max_length=MAX_VARIANTS)], Tag("<list>")]
    | Annotated[RangeModel, Tag("<range>")],
    Discriminator(
        _axis_form,
        custom_error_type="axis_form",
        custom_error_message="must be a list of numbers or a range {start, stop, count} / {start, stop, step}",
    ),
]


class ToolAxesModel(_StudyModel):
    """End-effector design parameters (seed 001 Fig. 7) and the tool's mass."""

    offset_m: NumberAxis | None = Field(default=None, description="offset l of the drill axis along flange y (m)")
    tilt_deg: NumberAxis | None = Field(default=None, description="tilt θ of the drill axis about flange x (deg)")
    length_m: NumberAxis | None = Field(default=None, description="tip distance along the drill axis (m)")
    mass_kg: NumberAxis | None = Field(default=None, description="tool mass (kg)")
    com_m: Annotated[list[Triple], Field(min_length=1, max_length=MAX_VARIANTS)] | None = Field(
        default=None, description="tool centres of mass in the flange frame (m), a list of [x, y, z]"
    )


class BaseAxesModel(_StudyModel):
    """The robot base in the cell frame (the frame the base task's poses are written in)."""

    x_m: NumberAxis | None = Field(default=None, description="base x in the cell frame (m)")
    y_m: NumberAxis | None = Field(default=None, description="base y in the cell frame (m)")
    z_m: NumberAxis | None = Field(default=None, description="base z in the cell frame (m)")
    yaw_deg: NumberAxis | None = Field(default=None, description="base rotation about the cell z axis (deg)")


class VaryModel(_StudyModel):
    """The parameters to vary; at least one."""

    robot: Annotated[list[Text], Field(min_length=1, max_length=len(ROBOTS))] | None = Field(
        default=None, description="robot models (iiwa14, iiwa7)"
    )
    tool: ToolAxesModel | None = None
    base: BaseAxesModel | None = None


class RedundancyOverrideModel(_StudyModel):
    """Redundancy sampling steps for every variant instead of the base task's (deg)."""

    step_deg: SamplingStepDeg | None = Field(default=None, description="step of β or E1 (deg); must divide 360")
    tool_rotation_step_deg: SamplingStepDeg | None = Field(default=None, description="step of the tool rotation (deg)")


class StudyDocument(_StudyModel):
    """A study file as a person writes it."""

    name: Name
    task: Text = Field(description="the base task file, relative to the study file")
    max_variants: Annotated[int, Strict(), Field(ge=1, le=MAX_VARIANTS)] = Field(
        default=DEFAULT_MAX_VARIANTS, description="refuse studies with more variants than this"
    )
    redundancy: RedundancyOverrideModel | None = None
    vary: VaryModel
