"""``plan run`` at the sizes users run: 1 to 10,000 poses at millimetre spacing, 1° grids.

Every case goes through the command line, load to files, and then checks the plan
it wrote against the task, independently of the planner: the planned joint angles
reach every pose (forward kinematics, 1e-9 m), stay inside the joint limits, move by
at most the step limits between poses, keep one branch, follow the mode, and the
summary's worst value is the worst of the per-pose values it lists. Every case here
is feasible: it must exit 0 (the infeasible exit 3 is tested in ``test_app_run.py``).

The default run covers 1 and 2 poses for every objective, mode and parameterisation
of the 1-D paths (and one drill case), 33 poses for one case per objective, 101 poses
and one 1,000-pose path; the ``slow`` marker holds every case at 33 and 1,000 poses,
10,000 poses, the other drill modes and the examples at 1, 2 and 5 mm spacing.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from pipeline.bench.path_tasks import path_task
from pipeline.cli.app import app
from pipeline.kinematics.forward import tcp_poses
from pipeline.tasks.task import load_task

runner = CliRunner()

# (kind, parameterisation, objective, mode, fixed_deg): feasible fixed values found on these paths.
ONE_D_CASES = [
    ("contact", "e1", "condition_number", "constant-e1", 0.0),
    ("contact", "e1", "lambda_sat", "varying", 0.0),
    ("contact", "e1", "stiffness", "fixed", 75.0),
    ("contact", "swivel", "condition_number", "varying", 0.0),
    ("contact", "swivel", "lambda_sat", "constant-beta", 0.0),
    ("contact", "swivel", "clearance", "varying", 0.0),
    ("mill", "swivel", "stiffness", "varying", 0.0),
    ("mill", "swivel", "lambda_sat", "fixed", 0.0),
    ("mill", "e1", "condition_number", "constant-e1", 0.0),
    ("arc", "e1", "lambda_sat", "varying", 0.0),
    ("arc", "swivel", "condition_number", "constant-beta", 0.0),
]
TWO_D_CASES = [
    ("drill", "swivel", "lambda_sat", "varying", 0.0),
    ("drill", "swivel", "stiffness", "constant-beta", 0.0),
    ("drill", "e1", "condition_number", "varying", 0.0),
]


def _wrapped(delta: np.ndarray) -> np.ndarray:
    return np.abs((delta + math.pi) % (2 * math.pi) - math.pi)


def check_run(task_file: Path, out: Path, mode: str, fixed_deg: float) -> None:
    """Run ``plan run`` and check what it wrote against the task (see the module docstring)."""
    result = runner.invoke(app, ["run", str(task_file), "--out", str(out), "--quiet"])
    assert result.exit_code == 0, result.output
    check_plan(task_file, out, mode, fixed_deg)


def check_plan(task_file: Path, out: Path, mode: str, fixed_deg: float) -> None:
    """Check the run folder ``out`` of ``task_file`` against the task (see the module docstring)."""
    task = load_task(task_file)
    summary = json.loads((out / "summary.json").read_text())
    rows = summary["poses"]
    assert [row["name"] for row in rows] == [pose.name for pose in task.poses]
    q = np.array([row["q_rad"] for row in rows])
    assert np.all(np.isfinite(q))
    assert np.all(np.abs(q) <= np.asarray(task.robot.q_max_rad) + 1e-12)
    reached = tcp_poses(task.robot, task.tool, q)
    for pose, tcp in zip(task.poses, reached, strict=True):
        np.testing.assert_allclose(tcp[:3, 3], pose.position_m, rtol=0, atol=1e-9)  # m
        np.testing.assert_allclose(tcp[:3, 2], pose.rotation[:, 2], rtol=0, atol=1e-9)  # tool axis
    limits = task.limits
    parameter = np.array(
        [row["e1_rad" if task.redundancy.parameterisation.value == "e1" else "beta_rad"] for row in rows]
    )
    if len(rows) > 1:
        assert np.abs(np.diff(q, axis=0)).max() <= limits.max_joint_step_rad + 1e-9
        assert _wrapped(np.diff(parameter)).max() <= limits.max_parameter_step_rad + 1e-9
        rotation = np.array([row["tool_rotation_rad"] for row in rows])
        assert _wrapped(np.diff(rotation)).max() <= limits.max_tool_rotation_step_rad + 1e-9
        assert len({row["branch"] for row in rows}) == 1
    if mode.startswith("constant"):
        assert np.ptp(parameter) <= 1e-9
    if mode == "fixed":
        np.testing.assert_allclose(parameter, math.radians(fixed_deg), rtol=0, atol=1e-12)
    index = summary["objective"]["index"]
    values = np.array([row[index] for row in rows], dtype=float)
    assert np.all(np.isfinite(values)), f"{index} is not finite at every pose"
    worst = values.min() if summary["objective"]["sense"] == "maximise" else values.max()
    refined = summary["baselines"]["refined"]
    assert refined["worst"] == pytest.approx(worst, rel=1e-12)
    grid = summary["baselines"]["grid_optimum"]["worst"]
    assert (refined["worst"] >= grid) if summary["objective"]["sense"] == "maximise" else (refined["worst"] <= grid)


def _run_case(tmp_path: Path, poses: int, case: tuple[str, str, str, str, float], step_deg: float = 1.0) -> None:
    kind, parameterisation, objective, mode, fixed_deg = case
    task_file = path_task(
        tmp_path, kind, poses, parameterisation=parameterisation, step_deg=step_deg, objective=objective,
        mode=mode, fixed_deg=fixed_deg,
    )  # fmt: skip
    check_run(task_file, tmp_path / "run", mode, fixed_deg)


@pytest.mark.parametrize("poses", [1, 2])
@pytest.mark.parametrize("case", ONE_D_CASES + TWO_D_CASES[:1], ids=lambda c: "-".join(map(str, c[:4])))
def test_short_paths_plan_for_every_objective_and_mode(tmp_path: Path, poses: int, case: tuple) -> None:
    _run_case(tmp_path, poses, case)


@pytest.mark.slow
@pytest.mark.parametrize("poses", [1, 2])
@pytest.mark.parametrize("case", TWO_D_CASES[1:], ids=lambda c: "-".join(map(str, c[:4])))
def test_short_drill_paths_in_every_mode(tmp_path: Path, poses: int, case: tuple) -> None:
    _run_case(tmp_path, poses, case)


# One case per objective in the default run, every 1-D case with -m slow.
DEFAULT_33 = [ONE_D_CASES[0], ONE_D_CASES[5], ONE_D_CASES[6], ONE_D_CASES[9]]


@pytest.mark.parametrize("case", DEFAULT_33, ids=lambda c: "-".join(map(str, c[:4])))
def test_33_poses_at_a_1_degree_grid(tmp_path: Path, case: tuple) -> None:
    _run_case(tmp_path, 33, case)


@pytest.mark.slow
@pytest.mark.parametrize(
    "case", [c for c in ONE_D_CASES if c not in DEFAULT_33], ids=lambda c: "-".join(map(str, c[:4]))
)
def test_33_poses_at_a_1_degree_grid_every_case(tmp_path: Path, case: tuple) -> None:
    _run_case(tmp_path, 33, case)


@pytest.mark.parametrize("case", [ONE_D_CASES[6]], ids=lambda c: "-".join(map(str, c[:4])))
def test_101_poses_at_a_1_degree_grid(tmp_path: Path, case: tuple) -> None:
    _run_case(tmp_path, 101, case)


def test_a_1000_pose_contact_path(tmp_path: Path) -> None:
    _run_case(tmp_path, 1000, ONE_D_CASES[0], step_deg=2.0)


def test_the_same_task_gives_the_same_plan(tmp_path: Path) -> None:
    task_file = path_task(tmp_path, "mill", 12, objective="stiffness")
    plans = []
    for k in range(2):
        result = runner.invoke(app, ["run", str(task_file), "--out", str(tmp_path / f"run{k}"), "--quiet"])
        assert result.exit_code == 0, result.output
        plans.append(json.loads((tmp_path / f"run{k}" / "summary.json").read_text())["poses"])
    assert plans[0] == plans[1]


@pytest.mark.slow
@pytest.mark.parametrize("case", TWO_D_CASES, ids=lambda c: "-".join(map(str, c[:4])))
def test_33_drill_poses_at_1_degree(tmp_path: Path, case: tuple) -> None:
    _run_case(tmp_path, 33, case)


@pytest.mark.slow
@pytest.mark.parametrize("case", ONE_D_CASES + TWO_D_CASES[:1], ids=lambda c: "-".join(map(str, c[:4])))
def test_1000_poses_at_a_1_degree_grid(tmp_path: Path, case: tuple) -> None:
    _run_case(tmp_path, 1000, case)


@pytest.mark.slow
@pytest.mark.parametrize(
    "case", [ONE_D_CASES[0], ONE_D_CASES[3], ONE_D_CASES[6]], ids=lambda c: "-".join(map(str, c[:4]))
)
def test_10000_poses(tmp_path: Path, case: tuple) -> None:
    _run_case(tmp_path, 10_000, case, step_deg=2.0)


TASKS = Path(__file__).resolve().parents[2] / "tasks"


def _example_at_spacing(tmp_path: Path, name: str, spacing_m: float) -> None:
    """tasks/NAME.yaml with its line generator at ``spacing_m``: a plan (0) or an explained infeasibility (3)."""
    text = (TASKS / f"{name}.yaml").read_text()
    old = {"contact": "spacing_m: 0.01}", "milling": "spacing_m: 0.025}"}[name]
    assert old in text
    task_file = tmp_path / f"{name}.yaml"
    task_file.write_text(text.replace(old, f"spacing_m: {spacing_m}}}"))
    result = runner.invoke(app, ["run", str(task_file), "--out", str(tmp_path / "run"), "--quiet"])
    assert result.exit_code in (0, 3), result.output
    assert "Traceback" not in result.output
    if result.exit_code == 0:
        check_plan(task_file, tmp_path / "run", load_task(task_file).mode.value, 0.0)


@pytest.mark.parametrize("name", ["contact"])
def test_the_examples_at_5_mm_spacing(tmp_path: Path, name: str) -> None:
    _example_at_spacing(tmp_path, name, 0.005)


@pytest.mark.slow
@pytest.mark.parametrize(("name", "spacing_m"), [("contact", 0.001), ("contact", 0.002), ("milling", 0.001),
                                                  ("milling", 0.002), ("milling", 0.005)])  # fmt: skip
def test_the_examples_at_millimetre_spacing(tmp_path: Path, name: str, spacing_m: float) -> None:
    _example_at_spacing(tmp_path, name, spacing_m)
