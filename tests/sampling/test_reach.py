"""Reach errors: the wrist point's annulus with both limits, and the joints that block a pose."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from pipeline.exceptions import UnreachablePoseError
from pipeline.kinematics.ik_srs import ik_swivel
from pipeline.robots import get_robot
from pipeline.sampling.reach import Annulus
from pipeline.sampling.sampler import sample_task
from pipeline.tasks.task import parse_task

from ..tasks.task_texts import compact_header

IIWA14 = get_robot("iiwa14")
# Flange z pointing down: the wrist point is d_wf = 0.126 m above the flange.
TASK = (
    compact_header("t", 30, 30, 40)
    + """\
poses:
  - name: p1
    position_m: [X, 0.0, Z]
    quaternion_wxyz: [0, 1, 0, 0]
    kind: mill
"""
)


def task_with_wrist_at(distance_m: float) -> str:
    """The task whose pose puts the wrist point ``distance_m`` from the shoulder, level with it."""
    return TASK.replace("X", repr(distance_m)).replace("Z", repr(IIWA14.d_bs - IIWA14.d_wf))


def test_the_inner_limit_comes_from_a4_and_the_outer_from_full_stretch() -> None:
    ring = Annulus.of(IIWA14)
    d_se, d_ew = IIWA14.d_se, IIWA14.d_ew
    assert ring.outer_m == pytest.approx(0.820)
    assert ring.inner_m == pytest.approx(math.sqrt(d_se**2 + d_ew**2 - d_se * d_ew))  # cos 120° = −1/2
    assert ring.folded_m == pytest.approx(0.020)
    # At the inner limit the IK's elbow is exactly A4's ±120°.
    flange = np.eye(4)
    flange[:3, :3] = np.diag([1.0, -1.0, -1.0])
    flange[:3, 3] = [ring.inner_m, 0.0, IIWA14.d_bs - IIWA14.d_wf]
    q = ik_swivel(IIWA14, flange[None], np.array([0.3])).q
    np.testing.assert_allclose(np.abs(q[..., 3]), math.radians(120.0), atol=1e-6)


def test_a_pose_too_close_names_the_inner_limit_and_the_orientation() -> None:
    message = (
        "out of reach: the position and orientation put the wrist point (A5–A7 crossing, 0.126 m behind the "
        "flange) 0.4000 m from the shoulder, inside the inner limit 0.410 m; the reachable annulus is 0.410 to "
        "0.820 m (inner limit: A4 at ±120°; outer limit: full stretch)"
    )
    with pytest.raises(UnreachablePoseError, match=re.escape(message)) as caught:
        sample_task(parse_task(task_with_wrist_at(0.400), "t.yaml"))
    assert caught.value.field == "position_m, quaternion_wxyz"
    assert caught.value.pose == "p1"


def test_a_pose_too_far_names_the_outer_limit() -> None:
    with pytest.raises(UnreachablePoseError, match=r"1\.0000 m from the shoulder, beyond the outer limit 0\.820 m"):
        sample_task(parse_task(task_with_wrist_at(1.0), "t.yaml"))


def test_a_pose_within_the_annulus_names_the_joints_that_block_it() -> None:
    # Wrist point 0.6 m ahead of the shoulder, flange z pointing back at the robot (−x):
    # the forearm is 44° off +x for every β, so A6 would have to bend about 136°.
    text = TASK.replace("X", repr(0.6 - IIWA14.d_wf)).replace("Z", repr(IIWA14.d_bs))
    task = parse_task(text.replace("[0, 1, 0, 0]", "[0.70710678, 0, -0.70710678, 0]"), "t.yaml")
    try:
        sample_task(task)
    except UnreachablePoseError as error:
        assert "0.6000 m from the shoulder, within the annulus 0.410 to 0.820 m, but of its" in error.message
        assert re.search(r"configurations A6 is beyond ±120° in 100 % of them", error.message), error.message
        assert error.message.endswith("check the orientation as well as the position")
    else:
        pytest.fail("expected the pose to be blocked by joint limits")
