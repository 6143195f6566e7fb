"""Robot and tool descriptions as plain data.

A :class:`SerialArm` is a chain of revolute joints, each rotating about the local z
axis of its child link, placed by a fixed origin transform (``xyz`` in m, ``rpy`` in
rad, URDF convention ``R = Rz(yaw) Ry(pitch) Rx(roll)``) relative to the parent
link. Joint angles are in rad and follow the robot controller's own signs and zero.
A :class:`Tool` is rigidly attached to the flange frame.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from pipeline.geometry import axis_rotation, rpy_matrix
from pipeline.types import FloatArray


@dataclass(frozen=True)
class MassSet:
    """Inertial parameters of the moving links, one row per link 1..n.

    ``com_m`` is in the link frame (m), ``inertia_kgm2`` the principal moments
    (Ixx, Iyy, Izz) about the centre of mass in the link frame (products are zero in
    every public source used here). ``source`` names where the numbers come from.
    """

    name: str
    source: str
    mass_kg: tuple[float, ...]
    com_m: tuple[tuple[float, float, float], ...]
    inertia_kgm2: tuple[tuple[float, float, float], ...]


@dataclass(frozen=True)
class SerialArm:
    """A 7-DOF spherical-revolute-spherical arm with its limits and stiffness.

    Lengths are the SRS distances base–shoulder, shoulder–elbow, elbow–wrist and
    wrist–flange (m). Limits are symmetric: ``|q_i| <= q_max_rad[i]``,
    ``|tau_i| <= tau_max_nm[i]``, joint speeds ``|qd_i| <= qd_max_rad_s[i]`` and, where
    published, accelerations ``|qdd_i| <= qdd_max_rad_s2[i]`` (``None``: not known).
    ``joint_stiffness_nm_per_rad`` is ``None`` when no identified value is published for
    the robot.
    """

    name: str
    title: str
    joint_xyz_m: tuple[tuple[float, float, float], ...]
    joint_rpy_rad: tuple[tuple[float, float, float], ...]
    flange_offset_m: float
    q_max_rad: tuple[float, ...]
    qd_max_rad_s: tuple[float, ...]
    tau_max_nm: tuple[float, ...]
    joint_stiffness_nm_per_rad: tuple[float, ...] | None
    mass_sets: tuple[MassSet, ...]
    base_mass: MassSet
    sources: dict[str, str] = field(default_factory=dict)
    qdd_max_rad_s2: tuple[float, ...] | None = None

    @property
    def n_joints(self) -> int:
        """Number of actuated joints."""
        return len(self.joint_xyz_m)

    @property
    def d_bs(self) -> float:
        """Base–shoulder distance along base z (m)."""
        return self.joint_xyz_m[0][2] + self.joint_xyz_m[1][2]

    @property
    def d_se(self) -> float:
        """Shoulder–elbow distance (m)."""
        return float(np.linalg.norm(self.joint_xyz_m[2]) + np.linalg.norm(self.joint_xyz_m[3]))

    @property
    def d_ew(self) -> float:
        """Elbow–wrist distance (m)."""
        return float(np.linalg.norm(self.joint_xyz_m[4]) + np.linalg.norm(self.joint_xyz_m[5]))

    @property
    def d_wf(self) -> float:
        """Wrist–flange distance (m)."""
        return float(np.linalg.norm(self.joint_xyz_m[6]) + self.flange_offset_m)

    def mass_set(self, name: str | None = None) -> MassSet:
        """The mass set called ``name`` (the first one, the default, when ``None``)."""
        from pipeline.exceptions import UnknownNameError

        if name is None:
            return self.mass_sets[0]
        for candidate in self.mass_sets:
            if candidate.name == name:
                return candidate
        raise UnknownNameError("mass set", name, [m.name for m in self.mass_sets])

    def origin_rotations(self) -> FloatArray:
        """Fixed rotations of the joint origins, shape ``(n, 3, 3)`` (read-only, computed once per arm)."""
        return _origin_rotations(self.joint_rpy_rad)

    def origin_translations(self) -> FloatArray:
        """Fixed translations of the joint origins in the parent frame, shape ``(n, 3)`` (m)."""
        return np.asarray(self.joint_xyz_m, dtype=float)


@functools.lru_cache(maxsize=16)
def _origin_rotations(joint_rpy_rad: tuple[tuple[float, float, float], ...]) -> FloatArray:
    """The joint origins' rotation matrices of one arm, built once (the kinematics ask for them per batch)."""
    rotations = np.stack([rpy_matrix(rpy) for rpy in joint_rpy_rad])
    rotations.setflags(write=False)
    return rotations


@dataclass(frozen=True)
class ToolMesh:
    """The tool's collision mesh: vertices in the flange frame (m) and triangles, read from ``file``.

    The exact model takes its convex hull; the batched model a capsule around its vertices.
    """

    vertices_m: tuple[tuple[float, float, float], ...]
    triangles: tuple[tuple[int, int, int], ...]
    file: str


@dataclass(frozen=True)
class Tool:
    """An end-effector rigidly attached to the flange.

    ``com_m`` is the centre of mass in the flange frame (m); ``tcp`` the 4×4 pose of
    the tool centre point in the flange frame (m); ``inertia_kgm2`` the principal
    moments about the centre of mass, axes parallel to the flange frame (they do
    not affect static torques). ``collision_radius_m``: the tool's collision body is the
    capsule of this radius from the flange origin to the TCP point (``None``: no body);
    ``collision_mesh`` replaces that capsule by a mesh (:class:`ToolMesh`).
    """

    name: str = "none"
    mass_kg: float = 0.0
    com_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    tcp: tuple[tuple[float, ...], ...] = (
        (1.0, 0.0, 0.0, 0.0),
        (0.0, 1.0, 0.0, 0.0),
        (0.0, 0.0, 1.0, 0.0),
        (0.0, 0.0, 0.0, 1.0),
    )
    inertia_kgm2: tuple[float, float, float] = (0.0, 0.0, 0.0)
    collision_radius_m: float | None = None
    collision_mesh: ToolMesh | None = None

    @property
    def tcp_matrix(self) -> FloatArray:
        """The TCP pose in the flange frame as a 4×4 array."""
        return np.asarray(self.tcp, dtype=float)


def tcp_from_offset_tilt(offset_m: float, tilt_rad: float, length_m: float) -> tuple[tuple[float, ...], ...]:
    """TCP of the `001` Fig. 7 drilling end-effector design.

    The drill axis is tilted by ``tilt_rad`` about the flange x axis and its base sits
    ``offset_m`` off the flange axis along flange y; the TCP (drill tip) lies
    ``length_m`` further along the tilted axis. Returns the TCP pose in the flange
    frame (m).
    """
    rot = axis_rotation("x", tilt_rad)
    pos = np.array([0.0, offset_m, 0.0]) + rot[:, 2] * length_m
    out = np.eye(4)
    out[:3, :3] = rot
    out[:3, 3] = pos
    return tuple(tuple(float(v) for v in row) for row in out)
