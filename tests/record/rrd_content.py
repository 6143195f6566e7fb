"""Read a saved .rrd back into comparable Python values (rerun's own RRD reader)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import rerun as rr

ROW_ID = "rerun.controls.RowId"


def entity_rows(path: Path) -> dict[str, Counter[tuple[tuple[str, str], ...]]]:
    """Per entity, the multiset of its rows as ``(column, repr(value))`` pairs (row ids
    and the recording's start time left out), independent of how rows were chunked."""
    out: dict[str, Counter[tuple[tuple[str, str], ...]]] = {}
    for chunk in rr.chunk.RrdReader(path).stream():
        columns = chunk.to_record_batch().to_pydict()
        columns.pop(ROW_ID, None)
        columns.pop("RecordingInfo:start_time", None)
        rows = out.setdefault(chunk.entity_path, Counter())
        for i in range(chunk.num_rows):
            row = tuple(sorted((name, repr(values[i])) for name, values in columns.items() if values[i] is not None))
            if row:
                rows[row] += 1
    return out


def column(path: Path, entity: str, name: str) -> list[tuple[Any, Any]]:
    """``(pose, value)`` of every row of ``entity`` that has component column ``name``."""
    out = []
    for chunk in rr.chunk.RrdReader(path).stream():
        if chunk.entity_path != entity:
            continue
        columns = chunk.to_record_batch().to_pydict()
        if name in columns:
            poses = columns.get("pose", [None] * chunk.num_rows)
            out.extend((pose, value) for pose, value in zip(poses, columns[name], strict=True) if value is not None)
    return sorted(out, key=lambda item: -1 if item[0] is None else item[0])


def blueprint_views(path: Path) -> dict[str, str]:
    """The views of the recording's blueprint: ``space origin -> display name``."""
    reader = rr.chunk.RrdReader(path)
    (store,) = reader.blueprints()
    names: dict[str, str] = {}
    origins: dict[str, str] = {}
    for chunk in reader.stream(store=store):
        batch = chunk.to_record_batch()
        for column, found in (("ViewBlueprint:display_name", names), ("ViewBlueprint:space_origin", origins)):
            if column in batch.schema.names:
                values = [v for v in batch.column(column).to_pylist() if v]
                if values:
                    found[chunk.entity_path] = values[-1][0]
    return {origins[view]: names.get(view, "") for view in origins}


def view_queries(path: Path) -> list[list[str]]:
    """The content queries (entity path filter lines) of every view of the recording's blueprint."""
    reader = rr.chunk.RrdReader(path)
    (store,) = reader.blueprints()
    queries = []
    for chunk in reader.stream(store=store):
        batch = chunk.to_record_batch()
        if "ViewContents:query" in batch.schema.names:
            queries += [
                value[0] if len(value) == 1 else value for value in batch.column("ViewContents:query").to_pylist()
            ]
    return [list(q) for q in queries if q]
