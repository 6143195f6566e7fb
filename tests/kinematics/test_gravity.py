"""Batched gravity torques against Pinocchio and against the tool weight through its Jacobian."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from pipeline.kinematics.forward import tcp_jacobians
from pipeline.kinematics.gravity import STANDARD_GRAVITY_M_S2, gravity_torques
from pipeline.robots import ROBOTS, MassSet, SerialArm, Tool
from pipeline.robots.urdf import arm_urdf

from .tools import TILTED_DRILL as TOOL

N_PINOCCHIO = 1000
CASES = [
    pytest.param(arm, masses, tool, id=f"{name}-{masses.name}-{label}")
    for name, arm in ROBOTS.items()
    for masses in arm.mass_sets
    for label, tool in (("no-tool", None), ("tool", TOOL))
]


def _random_q(seed: int, lead: tuple[int, ...]) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-math.pi, math.pi, lead + (7,))


@pytest.mark.parametrize(("arm", "masses", "tool"), CASES)
def test_matches_pinocchio(arm: SerialArm, masses: MassSet, tool: Tool | None) -> None:
    model = pin.buildModelFromXML(arm_urdf(arm, masses, tool))
    data = model.createData()
    # Pinocchio's default gravity is the value gravity_torques uses.
    np.testing.assert_array_equal(model.gravity.linear, [0.0, 0.0, -STANDARD_GRAVITY_M_S2])
    q = _random_q(30, (N_PINOCCHIO,))
    expected = np.stack([pin.computeGeneralizedGravity(model, data, qk) for qk in q])
    ours = gravity_torques(arm, masses, Tool() if tool is None else tool, q)
    # Torques reach ~300 N·m; two exact formulas agree to 1e-9 N·m.
    np.testing.assert_allclose(ours, expected, rtol=0, atol=1e-9)


@pytest.mark.parametrize("arm", [pytest.param(a, id=n) for n, a in ROBOTS.items()])
def test_zero_mass_tool_is_no_tool(arm: SerialArm) -> None:
    q = _random_q(31, (2000,))
    weightless = Tool(name="weightless", mass_kg=0.0, com_m=(0.1, -0.2, 0.3), tcp=TOOL.tcp)
    masses = arm.mass_set()
    # A zero mass adds exact zeros: equal to the last bit.
    np.testing.assert_array_equal(gravity_torques(arm, masses, weightless, q), gravity_torques(arm, masses, Tool(), q))


@pytest.mark.parametrize("arm", [pytest.param(a, id=n) for n, a in ROBOTS.items()])
def test_tool_share_is_its_weight_through_the_com_jacobian(arm: SerialArm) -> None:
    q = _random_q(32, (2000,))
    masses = arm.mass_set()
    share = gravity_torques(arm, masses, TOOL, q) - gravity_torques(arm, masses, Tool(), q)
    # A point at the tool's centre of mass, reached through the kinematics module.
    com_point = np.eye(4)
    com_point[:3, 3] = TOOL.com_m
    at_com = Tool(name="com", tcp=tuple(tuple(row) for row in com_point))
    jac = tcp_jacobians(arm, at_com, q)
    # Holding the weight = the tool pushing up with m·g: τ = J_vᵀ (0, 0, m g).
    weight_up = np.array([0.0, 0.0, TOOL.mass_kg * STANDARD_GRAVITY_M_S2])
    expected = np.einsum("...ij,i->...j", jac[..., :3, :], weight_up)
    np.testing.assert_allclose(share, expected, rtol=0, atol=1e-10)


@pytest.mark.parametrize("lead", [(), (7,), (2, 3)], ids=["single", "flat", "grid"])
def test_any_leading_shape(lead: tuple[int, ...]) -> None:
    arm = ROBOTS["iiwa14"]
    q = _random_q(33, lead)
    batched = gravity_torques(arm, arm.mass_set(), TOOL, q)
    assert batched.shape == lead + (7,)
    flat = gravity_torques(arm, arm.mass_set(), TOOL, q.reshape(-1, 7))
    np.testing.assert_allclose(batched.reshape(-1, 7), flat, rtol=0, atol=1e-12)


def test_upright_arm_needs_no_torque_on_vertical_axes() -> None:
    # At q = 0 the axes of joints 1, 3, 5 and 7 are vertical: gravity has no moment about them.
    arm = ROBOTS["iiwa14"]
    tau = gravity_torques(arm, arm.mass_set(), Tool(), np.zeros(7))
    np.testing.assert_allclose(tau[[0, 2, 4, 6]], 0.0, rtol=0, atol=1e-12)


@pytest.mark.parametrize(("arm", "masses", "tool"), CASES)
def test_the_bound_holds_at_every_configuration(arm: SerialArm, masses: MassSet, tool: Tool | None) -> None:
    """No sampled configuration (±π on every joint, stretched ones included) exceeds the bound, which
    is within 1.5× of the largest torque seen on the loaded joints 2 and 4."""
    from pipeline.kinematics.gravity import gravity_torque_bound

    tool = Tool() if tool is None else tool
    bound = gravity_torque_bound(arm, masses, tool)
    q = _random_q(31, (50_000,))
    q[:10, 1], q[:10, 3] = math.pi / 2, 0.0  # the upper arm horizontal, the arm stretched
    seen = np.abs(gravity_torques(arm, masses, tool, q)).max(axis=0)
    assert np.all(seen <= bound)
    assert np.all(bound[[1, 3]] <= 1.5 * seen[[1, 3]])
