"""Reproductions of the seed papers' figures, computed honestly and pinned.

Seed 001 Fig. 4 (planar 3-DOF arm, λ_sat over θ) and seed 000 Fig. 6 (iiwa 14
stiffness along base y over the swivel angle β). The model is never tuned to the
papers: every reading of their ambiguous conventions is computed and pinned, and
the docstrings say which reading comes closest and by how much.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.indices import force_capacity
from pipeline.robots.planar3 import PLANAR3, gravity_torques, inverse_kinematics, jacobians

# ----------------------------------------------------------------------------- seed 001 Fig. 4

FIG4_TARGET_M = np.array([0.5, 0.5])
FIG4_FORCE_N = np.array([5.5, 27.5])
FIG4_THETA = np.linspace(-math.pi, math.pi, 100_001)  # step 6.3e-5 rad


def _fig4_curve(sign: float, branch: int) -> np.ndarray:
    """λ_sat over FIG4_THETA for the wrench ``sign · f`` applied by the tool, one elbow branch."""
    ik = inverse_kinematics(PLANAR3, FIG4_TARGET_M, FIG4_THETA)
    assert ik.valid.all()  # |M − l3 u(θ)| stays within [0.1, 1.3] m for every θ
    q = ik.q[:, branch]
    low, high = PLANAR3.tau_limits
    result = force_capacity(jacobians(PLANAR3, q), gravity_torques(PLANAR3, q), low, high, sign * FIG4_FORCE_N)
    assert not result.gravity_infeasible.any() and not result.unloaded.any()
    return result.lambda_sat


def _spans_at_least_one(curve: np.ndarray) -> list[tuple[float, float]]:
    """The θ intervals (rad) where λ_sat ≥ 1, ends found by linear interpolation."""
    above = curve >= 1.0
    edges = np.flatnonzero(np.diff(above.astype(int)))
    t = FIG4_THETA
    crossings = [t[i] + (1.0 - curve[i]) * (t[i + 1] - t[i]) / (curve[i + 1] - curve[i]) for i in edges]
    if above[0]:
        crossings.insert(0, float(t[0]))
    if above[-1]:
        crossings.append(float(t[-1]))
    return [(float(a), float(b)) for a, b in zip(crossings[::2], crossings[1::2], strict=True)]


# Per reading: (min λ_sat, max λ_sat, spans of λ_sat ≥ 1 in rad). Sign +1: f is the
# force the robot applies (the project's convention); −1: f acts on the robot.
# Branch 0: q2 ≥ 0; branch 1: q2 ≤ 0 (link 1 and 2 mirrored about the joint 1-3 line).
FIG4_PINNED = {
    (+1.0, 0): (0.354601, 0.860585, []),
    (+1.0, 1): (0.066296, 1.000918, [(1.75988, 1.76438)]),
    (-1.0, 0): (0.647575, 2.325445, [(-2.44089, -1.14654), (0.70070, 1.99505)]),
    (-1.0, 1): (0.589596, 1.706121, [(-2.44089, -1.79576), (1.14980, 1.99505)]),
}


@pytest.mark.parametrize(("sign", "branch"), list(FIG4_PINNED), ids=lambda v: str(v))
def test_fig4_planar_force_capacity(sign: float, branch: int) -> None:
    """The paper reads λ_sat from 0.43 to 1.50 with two spans of λ_sat ≥ 1.

    Closest reading: the force acting on the robot (sign −1) with the q2 ≤ 0 elbow
    (branch 1): 0.590 to 1.706 (+0.16 and +0.21 off the paper) with two spans,
    [−2.441, −1.796] and [1.150, 1.995] rad. Joint 3's λ_3 depends only on θ, so the
    outer ends of the spans (−2.441 and 1.995 rad) are the same on both branches.
    """
    curve = _fig4_curve(sign, branch)
    expected_min, expected_max, expected_spans = FIG4_PINNED[(sign, branch)]
    # Grid step 6.3e-5 rad and slopes below 10 per rad: extrema to 1e-3, span ends to 1e-4 rad.
    assert curve.min() == pytest.approx(expected_min, abs=1e-3)
    assert curve.max() == pytest.approx(expected_max, abs=1e-3)
    spans = _spans_at_least_one(curve)
    assert len(spans) == len(expected_spans)
    for (start, stop), (want_start, want_stop) in zip(spans, expected_spans, strict=True):
        assert start == pytest.approx(want_start, abs=1e-4)
        assert stop == pytest.approx(want_stop, abs=1e-4)


def test_fig4_closest_reading_has_two_spans_like_the_paper() -> None:
    paper_min, paper_max = 0.43, 1.50
    distance = {
        key: max(abs(low - paper_min), abs(high - paper_max)) for key, (low, high, _) in FIG4_PINNED.items()
    }
    closest = min(distance, key=distance.__getitem__)
    assert closest == (-1.0, 1)
    assert distance[closest] == pytest.approx(0.206, abs=1e-3)
    assert len(FIG4_PINNED[closest][2]) == 2
