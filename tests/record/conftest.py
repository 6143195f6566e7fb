"""Synthetic RunRecords for the record-stage tests (no planner involved).

The record is built from seeded random joint angles on the iiwa 14 with a tool, so
TCP poses and torques are self-consistent; index values are arbitrary but include
the awkward cases: an unbounded λ_sat (null with reason ``inf``), an infinite
condition number, NaN (infeasible) heat-map cells and an infinite heat-map cell.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from pipeline.geometry import quaternions_xyzw
from pipeline.kinematics.forward import tcp_jacobians, tcp_poses
from pipeline.kinematics.gravity import gravity_torques
from pipeline.record.rerun_recording import write_recording
from pipeline.record.run_record import HeatMap, RunRecord
from pipeline.record.summary import BASELINE_NAMES
from pipeline.robots.iiwa import IIWA14
from pipeline.robots.model import Tool
from pipeline.robots.urdf import arm_urdf

TOOL = Tool(
    name="drill",
    mass_kg=1.5,
    com_m=(0.0, 0.0, 0.06),
    tcp=((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.12), (0.0, 0.0, 0.0, 1.0)),
    inertia_kgm2=(0.001, 0.001, 0.001),
)
JOINT_NAMES = tuple(f"joint_{i}" for i in range(1, 8))


def _baseline(rng: np.random.Generator, poses: int) -> dict[str, object]:
    values = rng.uniform(0.5, 3.0, poses)
    return {"worst": float(values.min()), "values": values.tolist()}


def build_record(
    seed: int = 7, poses: int = 6, with_heatmap: bool = True, with_clearance_heatmap: bool = False
) -> RunRecord:
    """A complete RunRecord of ``poses`` poses from seeded random configurations (a clearance heat map on request)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.0, 1.0, (poses, 7)) * np.asarray(IIWA14.q_max_rad) * 0.8
    tcp = tcp_poses(IIWA14, TOOL, q)
    wrench = np.column_stack([rng.normal(0.0, 50.0, (poses, 3)), rng.normal(0.0, 2.0, (poses, 3))])
    jac = tcp_jacobians(IIWA14, TOOL, q)
    torques = gravity_torques(IIWA14, IIWA14.mass_set(), TOOL, q) + np.einsum("pji,pj->pi", jac, wrench)
    xyzw = quaternions_xyzw(tcp[:, :3, :3])
    rows = []
    for p in range(poses):
        branch = int(rng.integers(0, 8))
        rows.append(
            {
                "name": f"hole_{p}",
                "position_m": tcp[p, :3, 3].tolist(),
                "quaternion_wxyz": [float(xyzw[p, 3]), *xyzw[p, :3].tolist()],
                "q_rad": q[p].tolist(),
                "beta_rad": float(rng.uniform(-math.pi, math.pi)),
                "swivel_reference_clearance_rad": 0.25 + 0.1 * p,  # rad; no draw, so later draws stay as they were
                "tool_rotation_rad": float(rng.uniform(-0.5, 0.5)),
                "branch": branch,
                "e1_rad": float(q[p, 2]),
                "status": branch,
                "turn": int(np.sum((q[p] < 0) * 2 ** np.arange(7))),
                "lambda_sat": math.inf if p == 1 else float(rng.uniform(0.5, 4.0)),
                "saturating_joint": None if p == 1 else int(rng.integers(1, 8)),
                "stiffness_n_per_m": float(rng.uniform(1e5, 1e6)),
                "deflection_um": float(rng.uniform(10.0, 400.0)),
                "condition_number": math.inf if p == 2 else float(rng.uniform(1.0, 50.0)),
                "singular": [p == 2, False, False],
            }
        )
    baselines: dict[str, object] = {name: _baseline(rng, poses) for name in BASELINE_NAMES}
    baselines["standard"]["values"][poses - 1] = math.nan  # type: ignore[index]
    baselines["gain_percent"] = {"standard": 41.5, "best_constant": 12.25, "grid_optimum": math.nan}
    summary = {
        "poses": rows,
        "baselines": baselines,
        "objective": {
            "kind": "lambda_sat",
            "index": "lambda_sat",
            "sense": "maximise",
            "mode": "varying",
            "parameterisation": "swivel",
            "lambda_sat_min": None,
            "condition_number_max": 1e3,
            "stiffness_min_n_per_m": None,
            "refinement": None,
        },
        "limits": {
            "max_parameter_step_rad": 0.2,
            "max_tool_rotation_step_rad": 0.5,
            "max_joint_step_rad": 0.3,
            "allow_branch_change": False,
        },
        "tool": {
            "name": TOOL.name,
            "mass_kg": TOOL.mass_kg,
            "com_m": list(TOOL.com_m),
            "tcp": [list(row) for row in TOOL.tcp],
        },
        "warnings": [],
    }
    heatmap = clearance_heatmap = None
    if with_heatmap:
        params = -math.pi + 2 * math.pi * np.arange(24) / 24
        values = rng.uniform(0.2, 3.0, (poses, params.size, 8))
        values[rng.uniform(size=values.shape) < 0.3] = np.nan
        values[0, 0, 0] = math.inf
        heatmap = HeatMap(
            index_name="lambda_sat",
            values=values,
            parameter_rad=params,
            path_parameter_index=rng.integers(0, params.size, poses),
            path_branch=np.array([row["branch"] for row in rows]),
        )
    if heatmap is not None and with_clearance_heatmap:
        # From its own generator, so that the draws above stay as they were.
        gap = np.random.default_rng(seed + 1000).uniform(-0.05, 0.3, heatmap.values.shape)
        gap[np.isnan(heatmap.values)] = np.nan
        clearance_heatmap = dataclasses.replace(heatmap, index_name="clearance_m", values=gap)
    return RunRecord(
        task_name="drill plate/A",
        task_file_sha256="ab" * 32,
        task_document={"name": "drill plate/A", "robot": "iiwa14", "poses": [{"name": r["name"]} for r in rows]},
        robot_name="iiwa14",
        urdf=arm_urdf(IIWA14, None, TOOL),
        settings={"grid_step_rad": 0.0872664625997165, "solver": "clarabel", "threads": 1},
        software_version="0.1.0",
        summary=summary,
        heatmap=heatmap,
        joint_torques_nm=torques,
        tau_max_nm=np.asarray(IIWA14.tau_max_nm),
        tcp_poses=tcp,
        wrench_base=wrench,
        joint_names=JOINT_NAMES,
        clearance_heatmap=clearance_heatmap,
    )


@pytest.fixture
def make_record() -> Callable[..., RunRecord]:
    """The :func:`build_record` factory."""
    return build_record


@pytest.fixture
def record() -> RunRecord:
    """A six-pose record with a heat map."""
    return build_record()


@pytest.fixture(scope="module")
def saved(tmp_path_factory: pytest.TempPathFactory) -> tuple[RunRecord, Path]:
    """A six-pose record with a heat map and its saved recording (one per test module)."""
    record = build_record()
    path = write_recording(record, tmp_path_factory.mktemp("rrd") / "plan.rrd")
    assert path is not None
    return record, path
