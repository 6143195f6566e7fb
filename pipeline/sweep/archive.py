"""The MCAP archive of a study: the study document and one JSON row per variant.

Two channels, both ``message_encoding="json"`` with ``jsonschema`` schemas generated
from the models below (the schema record's name is the model's title):

- ``/sweep/study`` (``pipeline.sweep.Study``): one message at log time 0, the
  :func:`~pipeline.sweep.results.study_document`.
- ``/sweep/variants`` (``pipeline.sweep.Variant``): variant ``i`` at log time ``i`` s
  with ``sequence = i``, the table row of :mod:`pipeline.sweep.results` as JSON.

Non-finite floats are ``null`` with the reason in ``null_reasons``
(:mod:`pipeline.record.json_codec`). The metadata record ``sweep`` holds
``schema_version``, ``software_version``, ``study_name``, ``fingerprint``,
``task_file_sha256`` and ``variant_count`` as strings. The file is written to a
temporary sibling and renamed into place when complete; nothing depends on the clock
except the ``seconds`` of each row.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from pipeline import __version__
from pipeline.record.channels import schema_bytes
from pipeline.record.json_codec import canonical_bytes, json_ready
from pipeline.record.mcap_writer import ArchiveWriter
from pipeline.record.output_dir import atomic_path
from pipeline.record.summary import NullReasons
from pipeline.sweep.outcome import VariantResult
from pipeline.sweep.results import study_document
from pipeline.sweep.study import Study

MCAP_NAME = "study.mcap"
METADATA_NAME = "sweep"
SCHEMA_VERSION = 1
VARIANT_PERIOD_NS = 1_000_000_000
STUDY_TOPIC = "/sweep/study"
VARIANTS_TOPIC = "/sweep/variants"

_STRICT = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)
ParameterJson = float | str | list[float]
Number = float | None


class AxisMessage(BaseModel):
    """One varied parameter and its values (study units: ``_deg`` in degrees)."""

    model_config = ConfigDict(**_STRICT, title="pipeline.sweep.Axis")

    name: str
    values: list[ParameterJson]


class StudyMessage(BaseModel):
    """The study: base task, axes, objective and the poses' span coordinates."""

    model_config = ConfigDict(**_STRICT, title="pipeline.sweep.Study")

    name: str
    source: str = Field(description="The study file as given.")
    fingerprint: str = Field(description="SHA-256 of the study's name, base task file, grid override and axes.")
    variant_count: int = Field(ge=1)
    task_name: str
    task_source: str
    task_file_sha256: str
    robot: str = Field(description="The base task's robot model.")
    grid_override_deg: dict[str, float]
    axes: list[AxisMessage]
    objective_index: str = Field(description="lambda_sat, stiffness_n_per_m or condition_number.")
    maximise: bool
    pose_names: list[str]
    span_m: list[float] = Field(description="Each pose along the first-to-last direction from the midpoint (m).")


class VariantMessage(BaseModel):
    """One variant's row of the study table."""

    model_config = ConfigDict(**_STRICT, title="pipeline.sweep.Variant")

    index: int = Field(ge=0)
    key: str
    label: str
    parameters: dict[str, ParameterJson]
    status: str = Field(description="planned, infeasible, failed or lost.")
    error: str | None
    seconds: Number = Field(description="Wall time of sampling and planning (s).")
    objective_index: str
    standard_feasible: bool
    plan_feasible: bool
    standard_worst_lambda_sat: Number
    standard_worst_stiffness_n_per_m: Number
    standard_worst_condition_number: Number
    plan_worst_lambda_sat: Number
    plan_worst_stiffness_n_per_m: Number
    plan_worst_condition_number: Number
    redundant_worst: Number = Field(description="Worst over poses of each pose's own best objective value.")
    gain_percent: Number
    standard_values: list[Number]
    plan_values: list[Number]
    redundant_values: list[Number]
    plan_worst_clearance_m: Number = Field(
        default=None, description="The plan's worst clearance (m); null without a cell (reason nan)."
    )
    null_reasons: NullReasons


def archive_messages(study: Study, results: Sequence[VariantResult]) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """The study message and the variant rows, checked against their models."""
    document: dict[str, Any] = json_ready(study_document(study))
    StudyMessage.model_validate(document)
    rows = [result.to_json() for result in results]
    for row in rows:
        VariantMessage.model_validate(row)
    return document, rows


def write_study_archive(path: Path, study: Study, results: Sequence[VariantResult]) -> Path:
    """Write the study's MCAP archive at ``path`` atomically; returns ``path``.

    Written with :class:`~pipeline.record.mcap_writer.ArchiveWriter`: the bytes of ``mcap``'s
    ``Writer(stream, compression=ZSTD, enable_data_crcs=True)`` for the same calls.
    """
    document, rows = archive_messages(study, results)
    with atomic_path(Path(path)) as temporary, open(temporary, "wb") as stream, ArchiveWriter(stream) as writer:
        writer.start(profile="", library=f"plan {__version__}")
        channels = {}
        for topic, model in ((STUDY_TOPIC, StudyMessage), (VARIANTS_TOPIC, VariantMessage)):
            schema = writer.register_schema(
                name=str(model.model_config["title"]), encoding="jsonschema", data=schema_bytes(model)
            )
            channels[topic] = writer.register_channel(topic=topic, message_encoding="json", schema_id=schema)
        writer.add_message(channels[STUDY_TOPIC], 0, 0, canonical_bytes(document))
        for i, row in enumerate(rows):
            writer.add_message(channels[VARIANTS_TOPIC], i, i * VARIANT_PERIOD_NS, canonical_bytes(row))
        writer.add_metadata(
            METADATA_NAME,
            {
                "schema_version": str(SCHEMA_VERSION),
                "software_version": __version__,
                "study_name": study.name,
                "fingerprint": document["fingerprint"],
                "task_file_sha256": study.task_file_sha256,
                "variant_count": str(len(rows)),
            },
        )
        writer.finish()
    return Path(path)
