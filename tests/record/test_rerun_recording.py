"""The rerun recording: expected entities, animated joints, series values, blueprint."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import rerun as rr

from pipeline.record.rerun_heatmap import column_width
from pipeline.record.rerun_recording import (
    LABEL_SPACING_M,
    branches_shown,
    mat3x3_array,
    spaced_labels,
    write_recording,
)
from pipeline.record.run_record import RunRecord
from pipeline.record.summary import BASELINE_NAMES
from pipeline.record.urdf_frames import joint_transforms, parse_joints

from .conftest import JOINT_NAMES, build_record
from .rrd_content import blueprint_views, column, entity_rows

pytestmark = pytest.mark.filterwarnings("error")  # rerun reports bad data as warnings


def expected_entities(record: RunRecord) -> set[str]:
    """The entities a recording of ``record`` must hold."""
    links = [*(f"link_{i}" for i in range(1, 8)), "tool"]
    entities = {f"/robot/iiwa14/visual_geometries/{link}/visual_0" for link in links}
    entities |= {f"/robot/joints/{name}" for name in JOINT_NAMES}
    parts = ("line", "targets", "tcp", "tcp_transform", "wrench/force", "wrench/moment")
    entities |= {f"/path/{part}" for part in parts}
    entities |= {f"/plots/{index}/plan" for index in ("lambda_sat", "stiffness", "condition_number")}
    entities |= {f"/plots/lambda_sat/{name}" for name in BASELINE_NAMES}
    entities |= {f"/plots/torque_usage/A{i}" for i in range(1, 8)} | {"/plots/torque_usage/limit"}
    if record.heatmap is not None:
        for k in range(8):
            entities |= {f"/heatmap/branch_{k}/{part}" for part in ("index", "infeasible", "path", "visits", "current")}
    return entities


def test_the_recording_holds_every_expected_entity(saved: tuple[RunRecord, Path]) -> None:
    record, path = saved
    entities = set(entity_rows(path))
    assert expected_entities(record) <= entities
    assert sorted(p.name for p in path.parent.iterdir()) == ["plan.rrd"]  # no temporary left


def test_the_recording_carries_its_blueprint(saved: tuple[RunRecord, Path]) -> None:
    _, path = saved
    reader = rr.chunk.RrdReader(path)
    assert [s.application_id for s in reader.blueprints()] == ["plan"]
    assert [s.application_id for s in reader.recordings()] == ["plan"]


def test_joint_transforms_animate_the_urdf_frames(saved: tuple[RunRecord, Path]) -> None:
    record, path = saved
    transforms = joint_transforms(parse_joints(record.urdf), record.joint_names, record.q_rad)
    for j, name in enumerate(JOINT_NAMES):
        translations = column(path, f"/robot/joints/{name}", "Transform3D:translation")
        assert [pose for pose, _ in translations] == list(range(record.pose_count))
        # Tolerance: rerun stores float32 (relative 6e-8 of lengths below 0.25 m).
        np.testing.assert_allclose([v[0] for _, v in translations], transforms[:, j, :3, 3], atol=1e-7)
        frames = column(path, f"/robot/joints/{name}", "Transform3D:child_frame")
        assert {tuple(v) for _, v in frames} == {(f"link_{j + 1}",)}


def test_the_tcp_rotations_are_rerun_s_own_mat3x3_values(saved: tuple[RunRecord, Path]) -> None:
    record, path = saved
    rotations = record.tcp_poses[:, :3, :3]
    ours = rr.Transform3D.columns(mat3x3=mat3x3_array(rotations))
    theirs = rr.Transform3D.columns(mat3x3=rotations)  # rerun's conversion, matrix by matrix
    (a,) = [c.as_arrow_array() for c in ours if "mat3x3" in str(c.component_descriptor())]
    (b,) = [c.as_arrow_array() for c in theirs if "mat3x3" in str(c.component_descriptor())]
    assert a.equals(b)
    logged = column(path, "/path/tcp_transform", "Transform3D:mat3x3")
    assert [pose for pose, _ in logged] == list(range(record.pose_count))
    columns_first = rotations.astype(np.float32).transpose(0, 2, 1).reshape(-1, 9)
    np.testing.assert_array_equal(np.array([v[0] for _, v in logged], dtype=np.float32), columns_first)


def test_series_follow_the_summary_with_gaps_for_non_finite_values(saved: tuple[RunRecord, Path]) -> None:
    record, path = saved
    lam = [v[0] for _, v in column(path, "/plots/lambda_sat/plan", "Scalars:scalars")]
    assert np.isnan(lam[1])  # λ_sat unbounded at pose 1: a gap, not an infinite axis
    expected = [row["lambda_sat"] for row in record.summary["poses"]]
    np.testing.assert_array_equal(np.delete(lam, 1), np.delete(expected, 1))
    usage = [v[0] for _, v in column(path, "/plots/torque_usage/A3", "Scalars:scalars")]
    np.testing.assert_allclose(usage, np.abs(record.joint_torques_nm[:, 2]) / record.tau_max_nm[2], rtol=1e-15)


def test_the_heat_map_masks_infeasible_cells_and_marks_the_path(saved: tuple[RunRecord, Path]) -> None:
    record, path = saved
    heatmap = record.heatmap
    assert heatmap is not None
    ((_, (mask,)),) = column(path, "/heatmap/branch_5/infeasible", "SegmentationImage:buffer")
    ((_, (form,)),) = column(path, "/heatmap/branch_5/infeasible", "SegmentationImage:format")
    width = column_width(heatmap)
    assert width == 4  # 24 rows, 6 poses: each pose column 4 pixels wide, a square image
    assert (form["height"], form["width"]) == (heatmap.parameter_rad.size, record.pose_count * width)
    grid = np.array(mask, dtype=np.uint8).reshape(form["height"], form["width"])
    np.testing.assert_array_equal(grid, np.repeat(np.isnan(heatmap.values[:, :, 5].T), width, axis=1))
    rows = column(path, "/heatmap/branch_5/current", "Points2D:positions")
    assert [pose for pose, _ in rows] == list(range(record.pose_count))  # empty rows clear the marker
    current = [(pose, value) for pose, value in rows if value]
    visits = np.flatnonzero(heatmap.path_branch == 5)
    assert visits.size > 0
    assert [pose for pose, _ in current] == visits.tolist()
    np.testing.assert_allclose(
        [v[0] for _, v in current],
        np.column_stack([(visits + 0.5) * width, heatmap.path_parameter_index[visits] + 0.5]),
    )


def test_a_record_without_heat_map_and_another_objective(tmp_path: Path) -> None:
    record = build_record(with_heatmap=False)
    record.summary["objective"]["kind"] = "stiffness"
    path = write_recording(record, tmp_path / "plan.rrd")
    assert path is not None
    entities = set(entity_rows(path))
    assert not any(e.startswith("/heatmap") for e in entities)
    assert "/plots/stiffness/standard" in entities and "/plots/lambda_sat/standard" not in entities
    views = blueprint_views(path)
    assert views["/"] == f"iiwa14: {record.task_name}"
    assert views["/plots/stiffness"] == "stiffness (N/m)" and views["/plots/torque_usage"] == "torque use |τ|/τ_max"
    assert not any(origin.startswith("/heatmap") for origin in views)


def test_the_blueprint_lays_out_the_robot_plots_and_a_heat_map_per_branch(saved: tuple[RunRecord, Path]) -> None:
    record, path = saved
    views = blueprint_views(path)
    plots = {f"/plots/{index}" for index in ("lambda_sat", "stiffness", "condition_number", "torque_usage")}
    shown = branches_shown(record)
    assert 5 in shown
    heat_maps = {f"/heatmap/branch_{k}" for k in shown}
    assert set(views) == {"/"} | plots | heat_maps | {"/heatmap/tensor", "/heatmap/legend"}, sorted(views)
    assert views["/heatmap/tensor"] == "all branches (tensor)" and views["/heatmap/legend"] == "heat map legend"
    assert views["/plots/lambda_sat"] == "λ_sat" and views["/heatmap/branch_5"] == "branch 5"


def test_static_pose_labels_keep_their_distance_and_the_current_pose_is_labelled(
    saved: tuple[RunRecord, Path],
) -> None:
    record, path = saved
    names = [row["name"] for row in record.summary["poses"]]
    positions = record.tcp_poses[:, :3, 3]
    ((_, labels),) = column(path, "/path/labels", "Points3D:labels")
    ((_, shown),) = column(path, "/path/labels", "Points3D:positions")
    chosen = spaced_labels(positions, LABEL_SPACING_M)
    assert list(labels) == [names[i] for i in chosen]
    np.testing.assert_allclose(shown, positions[chosen], atol=1e-6)
    assert column(path, "/path/targets", "Points3D:labels") == []  # the dots themselves carry no label
    current = column(path, "/path/current", "Points3D:labels")
    assert current == [(p, [name]) for p, name in enumerate(names)]


def test_labels_are_spaced_along_the_path() -> None:
    row = np.column_stack([np.zeros(13), np.linspace(-0.3, 0.3, 13), np.zeros(13)])  # holes 0.05 m apart
    assert spaced_labels(row, 0.12) == [0, 3, 6, 9, 12]
    assert spaced_labels(row, LABEL_SPACING_M) == [0, 4, 8, 12]  # hole-01, -05, -09, -13 of tasks/holes.yaml
    rng = np.random.default_rng(3)
    points = rng.uniform(-0.5, 0.5, (200, 3))
    chosen = spaced_labels(points, 0.2)
    gaps = np.linalg.norm(points[chosen][:, None] - points[chosen][None], axis=-1)
    assert np.all(gaps[~np.eye(len(chosen), dtype=bool)] >= 0.2)  # no two labels closer than the spacing
    nearest = np.min(np.linalg.norm(points[:, None] - points[chosen][None], axis=-1), axis=1)
    assert np.all(nearest < 0.2 + 1e-12)  # and every pose is near a label: none could be added
    assert chosen[0] == 0


def _spaced_by_brute_force(positions: np.ndarray, spacing_m: float) -> list[int]:
    chosen: list[int] = []
    for i, point in enumerate(positions):
        if not chosen or np.min(np.linalg.norm(positions[chosen] - point, axis=-1)) >= spacing_m:
            chosen.append(i)
    return chosen


def test_spaced_labels_choose_what_comparing_with_every_label_chooses() -> None:
    rng = np.random.default_rng(11)
    line = np.column_stack([np.zeros(400), np.arange(400) * 0.001, np.zeros(400)])  # 1 mm raster: on cube borders
    cases = [
        (rng.uniform(-0.5, 0.5, (500, 3)), 0.1),
        (np.cumsum(rng.normal(0.0, 0.01, (800, 3)), axis=0), 0.05),
        (line, 0.05),
        (line, 0.001),
        (line, 0.0),
        (line[:1], 0.2),
    ]
    for points, spacing in cases:
        assert spaced_labels(points, spacing) == _spaced_by_brute_force(points, spacing), spacing
    assert spaced_labels(np.empty((0, 3)), 0.1) == []
