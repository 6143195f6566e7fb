"""The arm drawn by its collision solids in the rerun recording.

The URDF's own geometry (thin visual cylinders, and the collision capsules split into
a cylinder and two spheres, URDF having no capsule) reads as plain pipes; this draws
each moving link as its collision capsule (:mod:`pipeline.robots.collision`, from
Drake's iiwa models) and the base as its cylinder, solid, on the URDF's link frames, so
they move with the joint transforms. The URDF geometry of those links stays in the
recording but :func:`hidden_urdf_geometry` leaves it out of the 3-D view (the tool's
visual is kept). Entities: ``robot/shape/link_<i>`` (static), base frame ``link_0``.
"""

from __future__ import annotations

import numpy as np
import rerun as rr

from pipeline.geometry import quaternions_xyzw, rpy_matrix
from pipeline.record.run_record import RunRecord
from pipeline.robots.collision import ARM_COLLISION, Capsule

_LINK_COLORS = ((236, 236, 232), (196, 200, 204))  # alternating light and darker grey housings
_FLANGE_COLOR = (255, 110, 0)  # link 7 (the flange) stands out, so the tool's side reads at a glance
_BASE_COLOR = (110, 110, 110)


def _z_to(direction: np.ndarray) -> np.ndarray:
    """The rotation matrix taking +z onto the unit vector ``direction`` (the shortest one)."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, direction)
    sine, cosine = float(np.linalg.norm(axis)), float(np.dot(z, direction))
    if sine < 1e-12:
        return np.eye(3) if cosine > 0 else np.diag([1.0, -1.0, -1.0])
    k = axis / sine
    skew = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    rotation: np.ndarray = np.eye(3) + sine * skew + (1 - cosine) * skew @ skew
    return rotation


def capsule_shape(capsule: Capsule) -> rr.Capsules3D:
    """The capsule as rerun draws it: from end ``a`` along its local +z for ``|b − a|`` (link frame, m)."""
    a, b = np.asarray(capsule.a_m), np.asarray(capsule.b_m)
    length = float(np.linalg.norm(b - a))
    rotation = np.eye(3) if length == 0.0 else _z_to((b - a) / length)
    color = _FLANGE_COLOR if capsule.link == 7 else _LINK_COLORS[capsule.link % 2]
    return rr.Capsules3D(
        lengths=[length],
        radii=[capsule.radius_m],
        translations=[a],
        quaternions=[rr.Quaternion(xyzw=quaternions_xyzw(rotation))],
        colors=[color],
        fill_mode="solid",
    )


def shaped_links(record: RunRecord) -> list[int]:
    """Links drawn by their collision solid (none when the robot has no collision model)."""
    collision = ARM_COLLISION.get(record.robot_name)
    return [] if collision is None else sorted({c.link for c in collision.capsules})


def hidden_urdf_geometry(record: RunRecord) -> list[str]:
    """Blueprint content expressions leaving out the URDF geometry of the shaped links."""
    links = shaped_links(record)
    if not links:
        return []
    prefix = f"/robot/{record.robot_name}"
    return [f"- {prefix}/collision_geometries/**", *(f"- {prefix}/visual_geometries/link_{i}/**" for i in links)]


def log_arm_shape(rec: rr.RecordingStream, record: RunRecord) -> None:
    """Log the base cylinder and each moving link's capsule on its URDF frame (nothing without a model)."""
    collision = ARM_COLLISION.get(record.robot_name)
    if collision is None:
        return
    base = collision.base_cylinder
    rotation = rpy_matrix(base.rpy_rad)
    cylinder = rr.Cylinders3D(
        lengths=[base.length_m],
        radii=[base.radius_m],
        centers=[base.xyz_m],
        quaternions=[rr.Quaternion(xyzw=quaternions_xyzw(rotation))],
        colors=[_BASE_COLOR],
        fill_mode="solid",
    )
    rec.log("robot/shape/link_0", cylinder, rr.CoordinateFrame("link_0"), static=True)
    for capsule in collision.capsules:
        if capsule.link == 0:  # the base is drawn as its cylinder
            continue
        rec.log(f"robot/shape/link_{capsule.link}", capsule_shape(capsule), rr.CoordinateFrame(f"link_{capsule.link}"),
                static=True)  # fmt: skip
