"""The study table: one row per variant, as Parquet and CSV, and the study's own document.

Columns, in order: ``variant`` (0-based index), ``label``, one column per varied
parameter named as in the study (``tool.offset_m``, ``base.yaw_deg``, ..., study
units), ``status``, ``error``, ``seconds``, ``objective_index``,
``standard_feasible``, ``plan_feasible``, ``standard_worst_<index>`` and
``plan_worst_<index>`` for ``lambda_sat``, ``stiffness_n_per_m`` (N/m) and
``condition_number``, ``redundant_worst``, ``gain_percent``, the per-pose lists
``standard_values``, ``plan_values``, ``redundant_values`` (the objective index, in
the base task's pose order) and ``key``. The meaning of each scenario is in
:mod:`pipeline.sweep.outcome`.

Parquet keeps ``NaN`` and ``inf`` as they are and carries the study document
(:func:`study_document`: axes, pose names, the span coordinate of every pose) as
JSON in the schema metadata key ``plan.sweep``. The CSV writes lists as ``;``-separated
numbers and non-finite values as ``nan``, ``inf`` and ``-inf``.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from pipeline.indices.registry import REPORTED_FIELDS, index_spec
from pipeline.record.json_codec import canonical_bytes, json_ready
from pipeline.record.output_dir import atomic_path, atomic_write_bytes
from pipeline.sweep.outcome import VariantResult
from pipeline.sweep.study import Study, parameter_json
from pipeline.tasks.task import Task
from pipeline.types import FloatArray

PARQUET_NAME = "results.parquet"
CSV_NAME = "results.csv"
METADATA_KEY = b"plan.sweep"

_TRAILING: tuple[tuple[str, pa.DataType], ...] = (
    ("status", pa.string()),
    ("error", pa.string()),
    ("seconds", pa.float64()),
    ("objective_index", pa.string()),
    ("standard_feasible", pa.bool_()),
    ("plan_feasible", pa.bool_()),
    *((f"standard_worst_{name}", pa.float64()) for name in REPORTED_FIELDS),
    *((f"plan_worst_{name}", pa.float64()) for name in REPORTED_FIELDS),
    ("redundant_worst", pa.float64()),
    ("gain_percent", pa.float64()),
    ("standard_values", pa.list_(pa.float64())),
    ("plan_values", pa.list_(pa.float64())),
    ("redundant_values", pa.list_(pa.float64())),
    ("plan_worst_clearance_m", pa.float64()),
    ("key", pa.string()),
)


def span_m(task: Task) -> FloatArray:
    """Each pose's coordinate along the span (m): its projection on the direction from
    the first to the last pose, measured from their midpoint (the hole's y for
    ``tasks/holes.yaml``); zeros when the first and last pose coincide."""
    positions = np.stack([pose.position_m for pose in task.poses])
    chord = positions[-1] - positions[0]
    length = float(np.linalg.norm(chord))
    if length < 1e-12:
        return np.zeros(len(task.poses))
    out: FloatArray = (positions - 0.5 * (positions[0] + positions[-1])) @ (chord / length)
    return out


def study_document(study: Study) -> dict[str, Any]:
    """What every output of a study repeats about it (plain JSON types)."""
    task = study.task
    return {
        "name": study.name,
        "source": study.source,
        "fingerprint": study.fingerprint(),
        "variant_count": study.variant_count,
        "task_name": task.name,
        "task_source": task.source,
        "task_file_sha256": study.task_file_sha256,
        "robot": task.robot.name,
        "grid_override_deg": dict(study.redundancy_override_deg),
        "axes": [{"name": axis.name, "values": [parameter_json(v) for v in axis.values]} for axis in study.axes],
        "objective_index": index_spec(task.objective.kind).field,
        "maximise": index_spec(task.objective.kind).maximise,
        "pose_names": [pose.name for pose in task.poses],
        "span_m": [float(v) for v in span_m(task)],
    }


def _parameter_type(name: str) -> pa.DataType:
    if name == "robot":
        return pa.string()
    return pa.list_(pa.float64()) if name == "tool.com_m" else pa.float64()


def table_of(study: Study, results: Sequence[VariantResult]) -> pa.Table:
    """The study table (module doc), rows in variant order as given."""
    columns: dict[str, pa.Array[Any]] = {"variant": pa.array([r.index for r in results], pa.int64())}
    columns["label"] = pa.array([r.label for r in results], pa.string())
    for axis in study.axes:
        parameters = [parameter_json(r.parameters[axis.name]) for r in results]
        columns[axis.name] = pa.array(parameters, _parameter_type(axis.name))
    for name, kind in _TRAILING:
        values: list[Any] = [getattr(r, name) for r in results]
        if name == "status":
            values = [r.status.value for r in results]
        elif kind == pa.list_(pa.float64()):
            values = [list(v) for v in values]
        columns[name] = pa.array(values, kind)
    table = pa.table(columns)
    return table.replace_schema_metadata({METADATA_KEY: canonical_bytes(json_ready(study_document(study)))})


def write_parquet(path: Path, table: pa.Table) -> Path:
    """Write ``table`` to ``path`` atomically."""
    with atomic_path(Path(path)) as temporary:
        pq.write_table(table, temporary)
    return Path(path)


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, list):
        return ";".join(_cell(v) for v in value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def csv_bytes(table: pa.Table) -> bytes:
    """The table as CSV (module doc)."""
    stream = io.StringIO()
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(table.column_names)
    for row in table.to_pylist():
        writer.writerow([_cell(row[name]) for name in table.column_names])
    return stream.getvalue().encode("utf-8")


def write_table(folder: Path, study: Study, results: Sequence[VariantResult]) -> tuple[Path, Path]:
    """Write ``results.parquet`` and ``results.csv`` into ``folder``; returns both paths."""
    table = table_of(study, results)
    parquet = write_parquet(Path(folder) / PARQUET_NAME, table)
    return parquet, atomic_write_bytes(Path(folder) / CSV_NAME, csv_bytes(table))
