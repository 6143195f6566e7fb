"""The cell in the recording and in the archive: obstacles, nearest points, clearance series, replayed alike."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from pipeline.record.mcap_archive import write_archive
from pipeline.record.replay import replay_archive
from pipeline.record.rerun_recording import write_recording
from pipeline.record.run_record import RunRecord

from ..tasks.task_texts import BALL_CELL, TWO_POSES
from .conftest import build_record
from .rrd_content import column, entity_rows

pytestmark = pytest.mark.filterwarnings("error")


def _pose(x: float, y: float, z: float) -> list[list[float]]:
    out = np.eye(4)
    out[:3, 3] = (x, y, z)
    return out.tolist()


def cell_record() -> RunRecord:
    """A synthetic record whose task has one obstacle of every kind and whose poses carry clearance."""
    record = build_record(seed=5, with_heatmap=True, with_clearance_heatmap=True)
    environment = [
        {"name": "table", "kind": "halfspace", "pose": _pose(0, 0, 0), "size_m": [], "allowed_contacts": ["link_0"],
         "mesh_file": None},
        {"name": "plate", "kind": "box", "pose": _pose(0.6, 0, 0.7), "size_m": [0.3, 0.8, 0.01],
         "allowed_contacts": ["tool"], "mesh_file": None},
        {"name": "post", "kind": "cylinder", "pose": _pose(-0.5, 0.3, 0.5), "size_m": [0.05, 1.0],
         "allowed_contacts": [], "mesh_file": None},
        {"name": "ball", "kind": "sphere", "pose": _pose(0.3, -0.5, 1.0), "size_m": [0.1], "allowed_contacts": [],
         "mesh_file": None},
        {"name": "part", "kind": "mesh", "pose": _pose(0.0, 0.6, 0.3), "size_m": [], "allowed_contacts": [],
         "mesh_file": "part.obj", "vertices_m": [[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]],
         "triangles": [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]},
    ]  # fmt: skip
    summary = copy.deepcopy(record.summary)
    rng = np.random.default_rng(3)
    for row in summary["poses"]:
        row["clearance_m"] = float(rng.uniform(0.01, 0.1))
        row["nearest_pair"] = "link_4 vs post"
        row["nearest_points_m"] = rng.uniform(-1, 1, (2, 3)).tolist()
    summary["limits"] = {**summary["limits"], "min_clearance_m": 0.02}
    document = {**record.task_document, "environment": environment}
    return dataclasses.replace(record, summary=summary, task_document=document)


def test_the_recording_shows_the_cell_and_the_clearance(tmp_path: Path) -> None:
    record = cell_record()
    path = write_recording(record, tmp_path / "cell.rrd")
    assert path is not None
    entities = set(entity_rows(path))
    for name in ("table", "plate", "post", "ball", "part", "nearest"):
        assert f"/cell/{name}" in entities, name
    assert "/heatmap_clearance/legend" in entities and "/heatmap_clearance/tensor" in entities
    assert any(e.startswith("/heatmap_clearance/branch_") and e.endswith("/index") for e in entities)
    values = column(path, "/plots/clearance/plan", "Scalars:scalars")
    expected = [row["clearance_m"] for row in record.summary["poses"]]
    assert [pose for pose, _ in values] == list(range(len(expected)))
    np.testing.assert_allclose([v[0] for _, v in values], expected)
    limits = column(path, "/plots/clearance/limit", "Scalars:scalars")
    assert {v[0] for _, v in limits} == {0.02}


def test_replay_reproduces_the_cell(tmp_path: Path) -> None:
    record = cell_record()
    direct = write_recording(record, tmp_path / "direct.rrd")
    replayed = replay_archive(write_archive(tmp_path / "plan.mcap", record), tmp_path / "replayed.rrd")
    assert direct is not None
    original, again = entity_rows(direct), entity_rows(replayed)
    cell = {e for e in original if e.startswith("/cell/") or e.startswith("/plots/clearance")}
    assert len(cell) == 8
    cell |= {e for e in original if e.startswith("/heatmap_clearance")}
    assert len(cell) > 8
    for entity in cell:
        assert again[entity] == original[entity], entity


def test_a_cell_run_records_a_clearance_heat_map_beside_its_objective(tmp_path: Path) -> None:
    from pipeline.planning.task_plan import plan_task
    from pipeline.record.assemble import record_of
    from pipeline.record.mcap_archive import read_archive
    from pipeline.tasks.task import parse_task

    text = TWO_POSES + BALL_CELL
    record = record_of(plan_task(parse_task(text, "t.yaml"), refine=False))
    assert record.heatmap is not None and record.heatmap.index_name == "lambda_sat"
    clearance = record.clearance_heatmap
    assert clearance is not None and clearance.index_name == "clearance_m"
    assert clearance.values.shape == record.heatmap.values.shape
    finite = np.isfinite(record.heatmap.values)
    assert np.isfinite(clearance.values[finite]).all() and (clearance.values[finite] >= 0).all()
    back = read_archive(write_archive(tmp_path / "plan.mcap", record)).clearance_heatmap
    assert back is not None
    np.testing.assert_array_equal(back.values, clearance.values)
    no_cell = record_of(plan_task(parse_task(text.split("environment:")[0], "t.yaml"), refine=False))
    assert no_cell.clearance_heatmap is None
