"""``ros2``: an MCAP file of ROS 2 messages (``ros2msg`` schemas, ``cdr`` encoding).

Written with ``mcap-ros2-support`` (no ROS installation needed); it plays back with
``ros2 bag play`` (rosbag2's MCAP storage) and opens in Foxglove. Channels:

- ``/plan/joint_trajectory`` — one ``trajectory_msgs/msg/JointTrajectory`` at log time
  0: the whole path timed by :func:`~pipeline.record.export.timing.time_path`
  (positions, velocities and accelerations per point, ``time_from_start`` strictly
  increasing; the poses are points where the arm is at rest);
- ``/joint_states`` — one ``sensor_msgs/msg/JointState`` per pose at the time the
  trajectory reaches it: the planned angles (rad), zero velocity and the planned joint
  torques (N·m, gravity and task wrench) as effort.

Joint names are the URDF's; ``header.frame_id`` is the robot's base link. The
metadata record ``plan_export`` holds the speed fraction and the limits used.
"""

from __future__ import annotations

import io
import json

import numpy as np
from mcap_ros2.writer import Writer

from pipeline import __version__
from pipeline.exceptions import InputError
from pipeline.record.channels import BASE_FRAME
from pipeline.record.export.plan_data import ExportPlan
from pipeline.record.export.timing import TimedPath, time_path

TRAJECTORY_TOPIC = "/plan/joint_trajectory"
JOINT_STATES_TOPIC = "/joint_states"
_SEPARATOR = "=" * 80

_TIME = "int32 sec\nuint32 nanosec\n"
_HEADER = "builtin_interfaces/Time stamp\nstring frame_id\n"
# the definitions a message with a std_msgs/Header depends on, in the order ROS 2 writes them
_HEADER_DEFINITIONS = [_SEPARATOR, "MSG: std_msgs/Header", _HEADER, _SEPARATOR, "MSG: builtin_interfaces/Time", _TIME]
JOINT_TRAJECTORY_MSGDEF = "\n".join(
    [
        "std_msgs/Header header\nstring[] joint_names\nJointTrajectoryPoint[] points",
        *_HEADER_DEFINITIONS,
        _SEPARATOR,
        "MSG: trajectory_msgs/JointTrajectoryPoint",
        "float64[] positions\nfloat64[] velocities\nfloat64[] accelerations\nfloat64[] effort\n"
        "builtin_interfaces/Duration time_from_start\n",
        _SEPARATOR,
        "MSG: builtin_interfaces/Duration",
        _TIME,
    ]
)
JOINT_STATE_MSGDEF = "\n".join(
    [
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort",
        *_HEADER_DEFINITIONS,
    ]
)
NS_PER_S = 1_000_000_000


def _stamp(seconds: float) -> dict[str, int]:
    sec, nanosec = divmod(round(seconds * NS_PER_S), NS_PER_S)
    return {"sec": sec, "nanosec": nanosec}


def _limits(plan: ExportPlan) -> tuple[np.ndarray, np.ndarray]:
    robot = plan.robot
    if robot.qdd_max_rad_s2 is None:
        raise InputError(f"robot {robot.name} has no published acceleration limits to time the path", field="robot")
    return np.asarray(robot.qd_max_rad_s, dtype=float), np.asarray(robot.qdd_max_rad_s2, dtype=float)


def timed_plan(plan: ExportPlan, speed: float) -> TimedPath:
    """The path of ``plan`` timed at ``speed`` × the robot's velocity and acceleration limits."""
    v_max, a_max = _limits(plan)
    return time_path(plan.q_rad, v_max, a_max, speed)


def write_ros2(plan: ExportPlan, speed: float) -> bytes:
    """The ``ros2`` export's bytes (see the module docstring)."""
    timed = timed_plan(plan, speed)
    v_max, a_max = _limits(plan)
    stream = io.BytesIO()
    writer = Writer(stream)
    trajectory_schema = writer.register_msgdef("trajectory_msgs/msg/JointTrajectory", JOINT_TRAJECTORY_MSGDEF)
    state_schema = writer.register_msgdef("sensor_msgs/msg/JointState", JOINT_STATE_MSGDEF)
    names = list(plan.joint_names)
    points = [
        {
            "positions": timed.position_rad[i].tolist(),
            "velocities": timed.velocity_rad_s[i].tolist(),
            "accelerations": timed.acceleration_rad_s2[i].tolist(),
            "effort": [],
            "time_from_start": _stamp(float(timed.time_s[i])),
        }
        for i in range(len(timed.time_s))
    ]
    trajectory = {"header": {"stamp": _stamp(0.0), "frame_id": BASE_FRAME}, "joint_names": names, "points": points}
    writer.write_message(TRAJECTORY_TOPIC, trajectory_schema, trajectory, log_time=0, publish_time=0, sequence=0)
    for p in range(len(plan.pose_names)):
        at = float(timed.time_s[timed.pose_point[p]])
        stamp = _stamp(at)
        state = {
            "header": {"stamp": stamp, "frame_id": BASE_FRAME},
            "name": names,
            "position": plan.q_rad[p].tolist(),
            "velocity": [0.0] * len(names),
            "effort": plan.joint_torques_nm[p].tolist(),
        }
        time_ns = stamp["sec"] * NS_PER_S + stamp["nanosec"]
        writer.write_message(
            JOINT_STATES_TOPIC, state_schema, state, log_time=time_ns, publish_time=time_ns, sequence=p
        )
    writer.add_metadata(
        "plan_export",
        {
            "software_version": __version__,
            "task_name": plan.task_name,
            "robot_model": plan.robot.name,
            "speed": repr(float(speed)),
            "velocity_limits_rad_s": json.dumps(v_max.tolist()),
            "acceleration_limits_rad_s2": json.dumps(a_max.tolist()),
            "pose_names": json.dumps(list(plan.pose_names)),
            "duration_s": repr(float(timed.time_s[-1])),
        },
    )
    writer.finish()  # type: ignore[no-untyped-call]
    return stream.getvalue()
