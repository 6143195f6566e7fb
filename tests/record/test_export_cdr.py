"""The CDR messages of the ros2 export: the bytes mcap-ros2-support's own encoder writes."""

from __future__ import annotations

import numpy as np
from mcap_ros2._dynamic import serialize_dynamic

from pipeline.record.export import cdr
from pipeline.record.export.ros2 import JOINT_STATE_MSGDEF, JOINT_TRAJECTORY_MSGDEF

NAMES = [f"joint_{i + 1}" for i in range(7)]


def _reference(datatype: str, msgdef: str):  # type: ignore[no-untyped-def]
    return serialize_dynamic(datatype, msgdef)[datatype]  # type: ignore[no-untyped-call]


def test_joint_states_are_the_reference_encoding() -> None:
    rng = np.random.default_rng(11)
    q, qd, tau = rng.normal(size=(3, 5, 7))
    stamps = [(0, 0), (1, 5), (2, 999_999_999), (3, 1), (70_000, 123)]
    encode = _reference("sensor_msgs/msg/JointState", JOINT_STATE_MSGDEF)
    got = cdr.joint_states(stamps, "link_0", NAMES, q, qd, tau)
    expected = [
        encode(
            {
                "header": {"stamp": {"sec": sec, "nanosec": nanosec}, "frame_id": "link_0"},
                "name": NAMES,
                "position": q[p].tolist(),
                "velocity": qd[p].tolist(),
                "effort": tau[p].tolist(),
            }
        )
        for p, (sec, nanosec) in enumerate(stamps)
    ]
    assert got == expected


def test_a_joint_trajectory_is_the_reference_encoding() -> None:
    rng = np.random.default_rng(12)
    points = 9
    q, qd, qdd = rng.normal(size=(3, points, 7))
    times = [(i // 4, 250_000_000 * (i % 4)) for i in range(points)]
    encode = _reference("trajectory_msgs/msg/JointTrajectory", JOINT_TRAJECTORY_MSGDEF)
    for frame in ("link_0", "base_link_x"):  # string lengths that leave the points at either alignment
        got = cdr.joint_trajectory((0, 0), frame, NAMES, q, qd, qdd, times)
        expected = encode(
            {
                "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": frame},
                "joint_names": NAMES,
                "points": [
                    {
                        "positions": q[i].tolist(),
                        "velocities": qd[i].tolist(),
                        "accelerations": qdd[i].tolist(),
                        "effort": [],
                        "time_from_start": {"sec": sec, "nanosec": nanosec},
                    }
                    for i, (sec, nanosec) in enumerate(times)
                ],
            }
        )
        assert got == expected
