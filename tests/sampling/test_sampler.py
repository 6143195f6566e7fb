"""Sampling: every valid state reaches its pose; no valid state is missed; errors name the pose."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pipeline.exceptions import UnreachablePoseError
from pipeline.kinematics.forward import tcp_poses
from pipeline.kinematics.ik_srs import ik_e1, ik_swivel
from pipeline.kinematics.redundancy_arcs import beta_arc_table
from pipeline.kinematics.swivel_reference import SwivelReference
from pipeline.robots.reference import pinocchio_arm
from pipeline.sampling import sampler as sampling
from pipeline.sampling.sampler import (
    evaluate_states,
    landscapes,
    sample_task,
    task_arrays,
)
from pipeline.tasks.task import RedundancySampling, Task, load_task, parse_task

TASKS = Path(__file__).resolve().parents[2] / "tasks"


def _coarse(task: Task, step_deg: float, rotation_step_deg: float, poses: int) -> Task:
    red = task.redundancy
    sampling = RedundancySampling(
        red.parameterisation,
        math.radians(step_deg),
        red.tool_rotation_min_rad,
        red.tool_rotation_max_rad,
        math.radians(rotation_step_deg),
    )
    return dataclasses.replace(task, redundancy=sampling, poses=task.poses[:poses])


@pytest.fixture(scope="module")
def holes() -> Task:
    return _coarse(load_task(TASKS / "holes.yaml"), 5.0, 30.0, 3)


@pytest.fixture(scope="module")
def holes_grid(holes: Task):
    return sample_task(holes)


def test_every_valid_state_reaches_its_pose_within_limits(holes: Task, holes_grid) -> None:
    grid = holes_grid
    p, a, b, k = np.nonzero(grid.valid)
    q = grid.q[p, a, b, k]
    assert q.shape[0] > 1000
    reached = tcp_poses(holes.robot, holes.tool, q)
    rot = grid.tool_rotation_rad[a]
    c, s = np.cos(rot), np.sin(rot)
    turn = np.zeros((rot.size, 4, 4))
    turn[:, 0, 0], turn[:, 0, 1], turn[:, 1, 0], turn[:, 1, 1] = c, -s, s, c
    turn[:, 2, 2] = turn[:, 3, 3] = 1.0
    target = np.stack([pose.matrix for pose in holes.poses])[p] @ turn
    np.testing.assert_allclose(reached, target, rtol=0, atol=1e-9)  # m and rotation entries
    assert np.all(np.abs(q) <= np.asarray(holes.robot.q_max_rad) + 1e-12)  # rad


def test_no_valid_state_is_missed_against_the_exact_arcs(holes: Task, holes_grid) -> None:
    # Independent check: the feasible β arcs (roots of the joint-limit functions,
    # bracketed and bisected) say which grid β are inside the limits for each branch.
    grid = holes_grid
    tcp = np.stack([pose.matrix for pose in holes.poses])[:, None] @ _turns(grid.tool_rotation_rad)
    flange = tcp @ np.linalg.inv(holes.tool.tcp_matrix)
    table = beta_arc_table(holes.robot, flange)  # lo, hi (P, A, 8, M)
    beta = grid.parameter_rad[None, None, :, None, None]
    lo, hi = table.lo[:, :, None], table.hi[:, :, None]
    with np.errstate(invalid="ignore"):
        inside = ((beta >= lo) & (beta <= hi)).any(axis=-1)
        near = ((np.abs(beta - lo) < 1e-6) | (np.abs(beta - hi) < 1e-6)).any(axis=-1)
    decided = ~near
    np.testing.assert_array_equal(grid.valid[decided], inside[decided])
    assert decided.mean() > 0.99


def _turns(angles: np.ndarray) -> np.ndarray:
    c, s = np.cos(angles), np.sin(angles)
    out = np.zeros(angles.shape + (4, 4))
    out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1] = c, -s, s, c
    out[..., 2, 2] = out[..., 3, 3] = 1.0
    return out


def test_chunking_does_not_change_the_grid(holes: Task, holes_grid, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sampling, "CHUNK_STATES", 97)
    small = sample_task(holes)
    for name in ("q", "lambda_sat", "stiffness_n_per_m", "condition_number", "deflection_m"):
        np.testing.assert_array_equal(getattr(small, name), getattr(holes_grid, name))
    np.testing.assert_array_equal(small.valid, holes_grid.valid)


def test_grid_values_equal_one_state_evaluation(holes: Task, holes_grid) -> None:
    arrays = task_arrays(holes)
    ev = evaluate_states(
        holes, arrays, np.array([1]), holes_grid.tool_rotation_rad[[2]], holes_grid.parameter_rad[[17]]
    )
    np.testing.assert_array_equal(ev.lambda_sat[0], holes_grid.lambda_sat[1, 2, 17])
    np.testing.assert_array_equal(ev.valid[0], holes_grid.valid[1, 2, 17])


def _pinocchio_indices(task: Task, pose: int, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """λ_sat and the condition number at configurations ``q (N, 7)`` of ``pose``, one at a time with
    Pinocchio's Jacobian, gravity and TCP frame (not the pipeline's kinematics or indices)."""
    ref = pinocchio_arm(task.robot, task.tool, task.masses)
    data = ref.model.createData()
    tau_max = np.asarray(task.robot.tau_max_nm)
    wrench = task.poses[pose].wrench  # the tool's wrench, TCP frame, moment about the TCP
    lam, cond = [], []
    for qk in q:
        pin.framesForwardKinematics(ref.model, data, qk)
        jac = pin.computeFrameJacobian(ref.model, data, qk, ref.tcp_frame, pin.LOCAL_WORLD_ALIGNED)
        tau_g = pin.computeGeneralizedGravity(ref.model, data, qk)
        rot = data.oMf[ref.tcp_frame].rotation
        tau_w = jac.T @ np.concatenate([rot @ wrench[:3], rot @ wrench[3:]])
        # largest λ ≥ 0 with |τ_g + λ τ_w| ≤ τ_max joint by joint (0 when gravity alone is outside)
        bounds = [(np.sign(w) * t - g) / w for w, g, t in zip(tau_w, tau_g, tau_max, strict=True) if w != 0]
        lam.append(0.0 if np.any(np.abs(tau_g) > tau_max) else min(bounds, default=math.inf))
        singular = np.linalg.svd(jac, compute_uv=False)
        cond.append(singular[0] / singular[-1])
    return np.array(lam), np.array(cond)


def test_landscape_is_the_worst_and_best_of_an_independent_evaluation(holes: Task, holes_grid) -> None:
    q = np.asarray(holes_grid.q)
    for p, land in enumerate(landscapes(holes_grid)):
        valid = np.asarray(holes_grid.valid[p])
        assert land.feasible_fraction == pytest.approx(np.count_nonzero(valid) / valid.size, rel=0, abs=0)
        lam, cond = _pinocchio_indices(holes, p, q[p][valid])
        assert lam.size > 100 and np.all(np.isfinite(lam)) and lam.min() < lam.max()
        np.testing.assert_allclose(land.lambda_sat, (lam.min(), lam.max()), rtol=1e-9, atol=0)
        np.testing.assert_allclose(land.condition_number, (cond.max(), cond.min()), rtol=1e-9, atol=0)


def test_out_of_reach_pose_is_named_with_its_distance() -> None:
    text = (TASKS / "milling.yaml").read_text()
    task = parse_task(text, source="milling.yaml")
    far = dataclasses.replace(task.poses[0], position_m=np.array([1.5, 0.5, 0.975]))
    bad = dataclasses.replace(task, poses=(far,) + task.poses[1:2])
    with pytest.raises(
        UnreachablePoseError,
        match=r"^milling\.yaml:\d+, pose '[^']+', field 'position_m, euler_deg': out of reach: the position and "
        r"orientation put the wrist point .* 1\.\d{4} m from the shoulder, beyond the outer limit 0\.820 m",
    ):
        sample_task(bad)


def test_planar_grid_reproduces_the_direct_force_capacity() -> None:
    task = load_task(TASKS.parent / "examples" / "planar3.yaml")
    grid = sample_task(task)
    assert grid.shape == (1, 360, 1, 2)
    # Robot applies +f (the task file's reading): λ_sat over θ at 1° (tests/test_seed_figures.py
    # pins the same reading on a 100,001-point grid at 0.354601 … 0.860585 for branch 0).
    branch0 = grid.lambda_sat[0, :, 0, 0]
    assert np.nanmin(branch0) == pytest.approx(0.3546, abs=1e-3)
    assert np.nanmax(branch0) == pytest.approx(0.8606, abs=1e-3)


def test_shared_branch_geometry_equals_per_branch_evaluation(holes: Task) -> None:
    # The fast path (indices computed once per swivel state, shared by the 8 branch
    # flips) against the straightforward per-branch kinematics, on random states.
    arrays = task_arrays(holes)
    rng = np.random.default_rng(7)
    n = 400
    pose = rng.integers(len(holes.poses), size=n)
    tool = rng.uniform(-np.pi, np.pi, n)
    beta = rng.uniform(-np.pi, np.pi, n)
    fast = evaluate_states(holes, arrays, pose, tool, beta)
    slow = evaluate_states(holes, arrays, pose, tool, beta, branch_structure=False)
    np.testing.assert_array_equal(fast.valid, slow.valid)
    assert fast.valid.sum() > 500
    for name, atol in (
        ("lambda_sat", 1e-9),
        ("condition_number", 1e-9),
        ("stiffness_n_per_m", 1e-6),
        ("deflection_m", 1e-15),
    ):
        np.testing.assert_allclose(getattr(fast, name), getattr(slow, name), rtol=1e-10, atol=atol, err_msg=name)
    np.testing.assert_allclose(fast.torque_nm, slow.torque_nm, rtol=0, atol=1e-9)  # N·m
    np.testing.assert_array_equal(fast.saturating_joint[fast.valid], slow.saturating_joint[slow.valid])


def test_a_task_without_a_cell_stores_one_broadcast_clearance(holes_grid) -> None:
    # NaN / -1 everywhere without an environment: a zero-stride view, not two grids of memory.
    for name, fill in (("clearance_m", None), ("clearance_pair", -1)):
        value = getattr(holes_grid, name)
        assert value.shape == holes_grid.valid.shape and value.strides == (0, 0, 0, 0), name
        assert np.isnan(value).all() if fill is None else (value == fill).all(), name


@pytest.mark.parametrize("name", ["holes", "contact"])
def test_solve_states_equals_the_ik_of_every_state_on_its_own(name: str) -> None:
    # solve_states computes each distinct (pose, rotation) target once; per state it must
    # equal the IK of that state's own flange pose bit for bit (rotations ±0 kept apart).
    task = load_task(TASKS / f"{name}.yaml")
    arrays = task_arrays(task)
    rng = np.random.default_rng(60)
    count = 700
    pose_index = rng.integers(0, len(task.poses), count)
    rotation = rng.choice(np.array([-0.0, 0.0, 0.3, -1.2, math.pi]), count)
    parameter = rng.uniform(-math.pi, math.pi, count)
    sol, tcp = sampling.solve_states(task, arrays, pose_index, rotation, parameter)
    arm = sampling.serial_arm(task.robot)
    own = np.where(arrays.drill[pose_index], rotation, 0.0)
    want_tcp = arrays.tcp[pose_index] @ sampling.homogeneous(sampling.axis_rotation("z", own))
    flange = want_tcp @ np.linalg.inv(task.tool.tcp_matrix)
    if name == "contact":
        want = ik_e1(arm, flange, parameter)
    else:
        want = ik_swivel(arm, flange, parameter, SwivelReference(task.redundancy.swivel_reference))
    assert tcp.tobytes() == want_tcp.tobytes()
    assert sol.q.tobytes() == want.q.tobytes()
    for field in ("valid", "reachable", "wrist_singular", "shoulder_singular", "elbow_singular"):
        np.testing.assert_array_equal(getattr(sol, field), getattr(want, field))
    empty, empty_tcp = sampling.solve_states(task, arrays, pose_index[:0], rotation[:0], parameter[:0])
    assert empty.q.shape == (0, 8, 7) and empty_tcp.shape == (0, 4, 4)


def test_distinct_targets_are_those_of_np_unique() -> None:
    # solve_states finds the distinct (pose, rotation) keys from their runs; first occurrences and
    # each row's key must be np.unique's, in any order of the rows, ±0 kept apart.
    rng = np.random.default_rng(61)
    for trial in range(240):
        n = int(rng.integers(0, 60)) if trial < 200 else int(rng.integers(1000, 5000))
        pose = rng.integers(0, 4 if trial < 200 else 900, n)
        pose = np.sort(pose) if trial % 2 else pose
        bits = rng.choice(np.array([0.0, -0.0, 0.5, 1.0, -2.0, np.pi]), n).view(np.int64)
        _, first, inverse = np.unique(np.stack([pose, bits], axis=1), axis=0, return_index=True, return_inverse=True)
        ours = sampling._distinct_rows(pose, bits)
        assert np.array_equal(ours[0], first) and np.array_equal(ours[1], inverse.reshape(-1))
