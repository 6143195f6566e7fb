"""The main job end to end: plan run writes the three files; summary equals the archive."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from pipeline.cli.app import app
from pipeline.cli.tables import fmt
from pipeline.exceptions import InputError
from pipeline.kinematics.forward import tcp_poses
from pipeline.kinematics.ik_srs import kuka_status
from pipeline.planning.infeasible import Limit
from pipeline.planning.pose_bests import per_pose_grid_best
from pipeline.planning.task_infeasible import describe
from pipeline.planning.task_plan import plan_task
from pipeline.record import read_archive, read_plan_poses
from pipeline.record.assemble import summary_of
from pipeline.record.summary import BASELINE_NAMES
from pipeline.sampling.sampler import landscapes, sample_task
from pipeline.tasks.task import load_task

from ..record.rrd_content import blueprint_views, entity_rows

TASKS = Path(__file__).resolve().parents[2] / "tasks"
runner = CliRunner()


@pytest.fixture(scope="module")
def holes_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("runs") / "holes"
    result = runner.invoke(app, ["run", str(TASKS / "holes.yaml"), "--out", str(out), "--quiet"])
    assert result.exit_code == 0, result.output
    return out


def test_run_writes_the_three_files(holes_run: Path) -> None:
    assert sorted(p.name for p in holes_run.iterdir()) == [".plan-run", "plan.mcap", "plan.rrd", "summary.json"]


def test_summary_rows_equal_the_archive_messages(holes_run: Path) -> None:
    summary = json.loads((holes_run / "summary.json").read_text())
    assert read_plan_poses(holes_run / "plan.mcap") == summary["poses"]
    assert read_archive(holes_run / "plan.mcap").summary == summary


def test_planned_joint_angles_reach_the_poses_exactly(holes_run: Path) -> None:
    task = load_task(TASKS / "holes.yaml")
    summary = json.loads((holes_run / "summary.json").read_text())
    q = np.array([row["q_rad"] for row in summary["poses"]])
    reached = tcp_poses(task.robot, task.tool, q)
    for row, pose, tcp in zip(summary["poses"], task.poses, reached, strict=True):
        np.testing.assert_allclose(tcp[:3, 3], pose.position_m, rtol=0, atol=1e-9)  # m
        np.testing.assert_allclose(tcp[:3, 2], pose.rotation[:, 2], rtol=0, atol=1e-9)  # drill axis kept
        assert np.all(np.abs(row["q_rad"]) <= np.asarray(task.robot.q_max_rad))
    np.testing.assert_array_equal(kuka_status(task.robot, q), [row["status"] for row in summary["poses"]])
    turns = [sum(1 << i for i in range(7) if row["q_rad"][i] < 0) for row in summary["poses"]]
    assert [row["turn"] for row in summary["poses"]] == turns


def test_plan_respects_the_path_limits(holes_run: Path) -> None:
    task = load_task(TASKS / "holes.yaml")
    rows = json.loads((holes_run / "summary.json").read_text())["poses"]
    q = np.array([row["q_rad"] for row in rows])
    assert np.abs(np.diff(q, axis=0)).max() <= task.limits.max_joint_step_rad + 1e-12
    rotation = np.array([row["tool_rotation_rad"] for row in rows])
    assert np.abs(np.diff(rotation)).max() <= task.limits.max_tool_rotation_step_rad + 1e-12
    assert len({row["branch"] for row in rows}) == 1  # allow_branch_change: false


def test_baselines_are_ordered_as_bounds() -> None:
    task = load_task(TASKS / "holes.yaml")
    planned = plan_task(task)
    summary = summary_of(planned)
    worst = {name: summary["baselines"][name]["worst"] for name in BASELINE_NAMES}
    # Maximised objective: standard ≤ best constant ≤ grid optimum ≤ refined ≤ per-pose continuous best,
    # and the grid optimum ≤ the per-pose grid best, which the refined plan beats on holes.yaml: not a bound.
    assert worst["standard"] <= worst["best_constant"] <= worst["grid_optimum"] <= worst["refined"]
    assert worst["refined"] <= worst["per_pose_continuous_best"]
    assert worst["grid_optimum"] <= worst["per_pose_grid_best"] < worst["refined"]
    values = summary["baselines"]
    np.testing.assert_array_equal(per_pose_grid_best(planned.problem), values["per_pose_grid_best"]["values"])
    assert all(
        refined <= best
        for refined, best in zip(values["refined"]["values"], values["per_pose_continuous_best"]["values"], strict=True)
    )
    gain = summary["baselines"]["gain_percent"]["standard"]
    assert gain == pytest.approx(100 * (worst["refined"] / worst["standard"] - 1), rel=1e-12)


def test_run_refuses_to_overwrite_an_earlier_run(holes_run: Path) -> None:
    before = (holes_run / "summary.json").read_bytes()
    result = runner.invoke(app, ["run", str(TASKS / "holes.yaml"), "--out", str(holes_run), "--quiet"])
    assert result.exit_code == 2
    assert "already exists" in result.output
    assert (holes_run / "summary.json").read_bytes() == before


def test_bad_task_exits_2_with_file_line_and_field(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text((TASKS / "milling.yaml").read_text().replace("robot: iiwa14", "robot: iiwa99"))
    result = runner.invoke(app, ["run", str(bad), "--out", str(tmp_path / "x"), "--quiet"])
    assert result.exit_code == 2
    with pytest.raises(InputError) as caught:
        load_task(bad)
    error = caught.value
    assert (error.file, error.field) == (str(bad), "robot") and error.line is not None
    assert bad.read_text().splitlines()[error.line - 1].startswith("robot: iiwa99")
    assert result.output == f"error: {error}\n"  # the whole output: one located message, no traceback
    assert not (tmp_path / "x").exists()


def test_infeasible_path_exits_3_and_explains(tmp_path: Path) -> None:
    text = (TASKS / "holes.yaml").read_text().replace("max_joint_step_deg: 25", "max_joint_step_deg: 0.01")
    tight = tmp_path / "tight.yaml"
    tight.write_text(text)
    result = runner.invoke(app, ["run", str(tight), "--out", str(tmp_path / "x"), "--quiet"])
    assert result.exit_code == 3, result.output
    planned = plan_task(load_task(tight))
    explanation = planned.plan.explanation
    assert explanation is not None and explanation.limit is Limit.JOINT_STEP
    assert result.output == f"error: {describe(planned.task, planned.grid, explanation)}\n"
    assert "0.01" in result.output  # the limit as the task file gives it
    assert not (tmp_path / "x").exists()


def test_replay_recreates_a_recording(holes_run: Path, tmp_path: Path) -> None:
    result = runner.invoke(app, ["replay", str(holes_run / "plan.mcap"), "--out", str(tmp_path / "re.rrd")])
    assert result.exit_code == 0, result.output
    # The replayed recording logs the same rows on every entity as the run's own, with the same views.
    assert entity_rows(tmp_path / "re.rrd") == entity_rows(holes_run / "plan.rrd")
    assert blueprint_views(tmp_path / "re.rrd") == blueprint_views(holes_run / "plan.rrd")


def test_replay_of_a_truncated_archive_exits_2(holes_run: Path, tmp_path: Path) -> None:
    broken = tmp_path / "broken.mcap"
    broken.write_bytes((holes_run / "plan.mcap").read_bytes()[:5000])
    result = runner.invoke(app, ["replay", str(broken), "--out", str(tmp_path / "re.rrd")])
    assert result.exit_code == 2
    assert str(broken) in result.output and "Traceback" not in result.output


def test_every_example_task_samples_or_runs(tmp_path: Path) -> None:
    for name in ("milling", "contact"):
        result = runner.invoke(app, ["run", str(TASKS / f"{name}.yaml"), "--out", str(tmp_path / name), "--quiet"])
        assert result.exit_code == 0, result.output
        rows = json.loads((tmp_path / name / "summary.json").read_text())["poses"]
        assert all(math.isfinite(row["condition_number"]) for row in rows)
    planar = TASKS.parent / "examples" / "planar3.yaml"
    result = runner.invoke(app, ["sample", str(planar), "--quiet"])
    assert result.exit_code == 0, result.output
    task = load_task(planar)
    grid = sample_task(task)
    lines = result.output.splitlines()
    for pose, land in zip(task.poses, landscapes(grid), strict=True):  # one row per pose, in order, its numbers
        row = next(line for line in lines if line.startswith(f"│ {pose.name} "))
        cells = [cell.strip() for cell in row.strip("│").split("│")]
        assert cells[:2] == [pose.name, f"{100 * land.feasible_fraction:.1f} %"]
        assert cells[4] == f"{fmt(land.condition_number[0])} … {fmt(land.condition_number[1])}"


def test_trade_off_plans_are_non_dominated() -> None:
    from pipeline.planning.task_plan import trade_off
    from pipeline.tasks.task import ObjectiveKind

    planned = plan_task(load_task(TASKS / "contact.yaml"), refine=False)
    front = trade_off(planned, ObjectiveKind.LAMBDA_SAT)
    assert len(front.points) >= 1
    # Objective (condition number) minimised, λ_sat maximised: no point may beat another in both.
    for a in front.points:
        for b in front.points:
            assert not (b.objective < a.objective and b.second > a.second)
    assert front.points[0].objective == pytest.approx(planned.plan.worst_value, rel=1e-12)
