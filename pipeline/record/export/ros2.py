"""``ros2``: an MCAP file of ROS 2 messages (``ros2msg`` schemas, ``cdr`` encoding).

Serialised by :mod:`pipeline.record.export.cdr` in the file layout of ``mcap-ros2-support``
(no ROS installation needed); it plays back with ``ros2 bag play`` (rosbag2's MCAP storage)
and opens in Foxglove. Channels:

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

import mcap_ros2
import numpy as np
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import LIBRARY_IDENTIFIER, CompressionType
from mcap.writer import Writer as McapWriter

from pipeline import __version__
from pipeline.exceptions import InputError
from pipeline.record.channels import BASE_FRAME
from pipeline.record.export import cdr
from pipeline.record.export.plan_data import ExportPlan
from pipeline.record.export.timing import TimedPath, time_path
from pipeline.types import FloatArray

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
# The file's writer as rosbag2 and Foxglove see it: the messages are laid out as mcap-ros2-support lays them.
LIBRARY = f"{LIBRARY_IDENTIFIER} mcap-ros2-support/{mcap_ros2.__version__}"


def _limits(plan: ExportPlan) -> tuple[np.ndarray, np.ndarray]:
    robot = plan.robot
    if robot.qdd_max_rad_s2 is None:
        raise InputError(f"robot {robot.name} has no published acceleration limits to time the path", field="robot")
    return np.asarray(robot.qd_max_rad_s, dtype=float), np.asarray(robot.qdd_max_rad_s2, dtype=float)


def timed_plan(plan: ExportPlan, speed: float) -> TimedPath:
    """The path of ``plan`` timed at ``speed`` × the robot's velocity and acceleration limits."""
    v_max, a_max = _limits(plan)
    return time_path(plan.q_rad, v_max, a_max, speed)


def _stamps(seconds: FloatArray) -> list[tuple[int, int]]:
    """``(sec, nanosec)`` of each time (s), rounded to the nanosecond."""
    return [
        divmod(ns, NS_PER_S) for ns in np.round(np.asarray(seconds, dtype=float) * NS_PER_S).astype(np.int64).tolist()
    ]


def write_ros2(plan: ExportPlan, speed: float) -> bytes:
    """The ``ros2`` export's bytes (see the module docstring)."""
    timed = timed_plan(plan, speed)
    v_max, a_max = _limits(plan)
    stream = io.BytesIO()
    writer = McapWriter(stream, chunk_size=1024 * 1024, compression=CompressionType.ZSTD, enable_crcs=True)
    writer.start(profile="ros2", library=LIBRARY)
    trajectory_schema = writer.register_schema(
        "trajectory_msgs/msg/JointTrajectory", SchemaEncoding.ROS2, JOINT_TRAJECTORY_MSGDEF.encode()
    )
    state_schema = writer.register_schema(
        "sensor_msgs/msg/JointState", SchemaEncoding.ROS2, JOINT_STATE_MSGDEF.encode()
    )
    names = list(plan.joint_names)
    trajectory = cdr.joint_trajectory(
        (0, 0),
        BASE_FRAME,
        names,
        timed.position_rad,
        timed.velocity_rad_s,
        timed.acceleration_rad_s2,
        _stamps(timed.time_s),
    )
    channel = writer.register_channel(TRAJECTORY_TOPIC, MessageEncoding.CDR, trajectory_schema)
    writer.add_message(channel, log_time=0, data=trajectory, publish_time=0, sequence=0)
    stamps = _stamps(timed.time_s[timed.pose_point])
    states = cdr.joint_states(stamps, BASE_FRAME, names, plan.q_rad, np.zeros_like(plan.q_rad), plan.joint_torques_nm)
    channel = writer.register_channel(JOINT_STATES_TOPIC, MessageEncoding.CDR, state_schema)
    for p, ((sec, nanosec), state) in enumerate(zip(stamps, states, strict=True)):
        time_ns = sec * NS_PER_S + nanosec
        writer.add_message(channel, log_time=time_ns, data=state, publish_time=time_ns, sequence=p)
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
    writer.finish()
    return stream.getvalue()
