"""Parent-to-child transforms of a URDF's joints, batched over configurations.

Only what the record stage needs to publish link frames from the URDF text alone:
revolute, continuous and fixed joints with an ``origin`` (xyz m, rpy rad, URDF
convention ``Rz(y) Ry(p) Rx(r)``) and a unit ``axis``. A joint's transform maps
child-link coordinates to parent-link coordinates:
``T = [R_origin, xyz; 0, 1] · Rot(axis, q)``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from pipeline.geometry import axis_angle_matrix, quaternions_xyzw, rpy_matrix
from pipeline.types import FloatArray

_MOVING = ("revolute", "continuous")


@dataclass(frozen=True)
class UrdfJoint:
    """One joint of a URDF: its links, fixed origin and rotation axis."""

    name: str
    kind: str
    parent: str
    child: str
    origin: FloatArray  # (4, 4), child frame at q = 0 in the parent frame
    axis: FloatArray  # (3,), unit, child frame

    @property
    def moving(self) -> bool:
        """True for revolute and continuous joints."""
        return self.kind in _MOVING


def _floats(text: str | None, count: int, default: float) -> tuple[float, ...]:
    if text is None:
        return (default,) * count
    values = tuple(float(part) for part in text.split())
    if len(values) != count:
        raise ValueError(f"expected {count} numbers, got {text!r}")
    return values


def parse_joints(urdf: str) -> tuple[UrdfJoint, ...]:
    """The joints of ``urdf`` in document order. Raises ``ValueError`` (with the joint
    named) on malformed XML, an unsupported joint type or a zero axis."""
    try:
        root = ET.fromstring(urdf)
    except ET.ParseError as error:
        raise ValueError(f"URDF is not well-formed XML: {error}") from error
    joints = []
    for element in root.iter("joint"):
        name = element.get("name", "")
        kind = element.get("type", "")
        if kind not in _MOVING + ("fixed",):
            raise ValueError(f"URDF joint {name!r} has unsupported type {kind!r}")
        parent, child = element.find("parent"), element.find("child")
        if parent is None or child is None:
            raise ValueError(f"URDF joint {name!r} lacks a parent or child link")
        origin_element = element.find("origin")
        xyz = _floats(None if origin_element is None else origin_element.get("xyz"), 3, 0.0)
        rpy = _floats(None if origin_element is None else origin_element.get("rpy"), 3, 0.0)
        axis_element = element.find("axis")
        axis = np.array(_floats(None if axis_element is None else axis_element.get("xyz"), 3, 0.0))
        if axis_element is None:
            axis = np.array([1.0, 0.0, 0.0])  # the URDF default
        norm = float(np.linalg.norm(axis))
        if norm == 0.0 and kind in _MOVING:
            raise ValueError(f"URDF joint {name!r} has a zero axis")
        origin = np.eye(4)
        origin[:3, :3] = rpy_matrix((rpy[0], rpy[1], rpy[2]))
        origin[:3, 3] = xyz
        joints.append(
            UrdfJoint(
                name=name,
                kind=kind,
                parent=parent.get("link", ""),
                child=child.get("link", ""),
                origin=origin,
                axis=axis / norm if norm > 0 else axis,
            )
        )
    return tuple(joints)


def joint_transforms(joints: tuple[UrdfJoint, ...], joint_names: tuple[str, ...], q: FloatArray) -> FloatArray:
    """Parent-from-child transforms of every joint in ``joints``, ``(..., J, 4, 4)``.

    ``q[..., i]`` (rad) drives the moving joint named ``joint_names[i]``; fixed joints
    keep their origin. Raises ``ValueError`` when a moving joint has no angle.
    """
    q = np.asarray(q, dtype=float)
    column = {name: i for i, name in enumerate(joint_names)}
    out = np.empty(q.shape[:-1] + (len(joints), 4, 4))
    for j, joint in enumerate(joints):
        if not joint.moving:
            out[..., j, :, :] = joint.origin
            continue
        if joint.name not in column:
            raise ValueError(f"no angle for URDF joint {joint.name!r}; joint names are {joint_names}")
        motion = np.zeros(q.shape[:-1] + (4, 4))
        motion[..., :3, :3] = axis_angle_matrix(joint.axis, q[..., column[joint.name]])
        motion[..., 3, 3] = 1.0
        out[..., j, :, :] = joint.origin @ motion
    return out


@dataclass(frozen=True, eq=False)
class JointFrames:
    """Every URDF joint's parent-from-child transform along a path: ``values[p, j]`` is joint
    ``joints[j]``'s translation (m) and rotation quaternion (x, y, z, w) at pose ``p``."""

    joints: tuple[UrdfJoint, ...]
    values: FloatArray  # (P, J, 7)


def joint_frames(urdf: str, joint_names: tuple[str, ...], q: FloatArray) -> JointFrames:
    """The :class:`JointFrames` of the URDF text ``urdf`` at the configurations ``q`` ``(P, n)`` (rad)."""
    joints = parse_joints(urdf)
    transforms = joint_transforms(joints, joint_names, q)  # (P, J, 4, 4)
    values = np.concatenate([transforms[..., :3, 3], quaternions_xyzw(transforms[..., :3, :3])], axis=2)
    return JointFrames(joints=joints, values=values)
