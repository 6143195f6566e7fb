"""Exact signed distances with Pinocchio and coal, one configuration at a time.

:class:`ExactClearance` builds a ``pin.GeometryModel`` holding the robot's capsules
(``coal.Capsule``, spheres for zero-length ones), the tool's (its mesh's ``coal.Convex``
hull when it has one) and the obstacles (``coal.Box``,
``Cylinder``, ``Sphere``, ``Halfspace``; a mesh as the ``coal.Convex`` hull of its
triangles), with the collision pairs of :class:`~pipeline.collision.batch.PairTable` in
the same order, and evaluates them with ``pin.computeDistances``. Coal's signed distance
is negative for penetrating solids (the penetration depth).
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from pipeline.collision.batch import BatchClearance
from pipeline.exceptions import InputError
from pipeline.geometry import rpy_matrix
from pipeline.robots.collision import ARM_COLLISION
from pipeline.robots.model import SerialArm, Tool
from pipeline.robots.urdf import arm_urdf
from pipeline.tasks.environment import Environment, Obstacle, ObstacleKind
from pipeline.types import FloatArray


@dataclass(frozen=True)
class ExactPair:
    """The nearest pair of one configuration: distance (m), index, names and nearest points (base frame, m)."""

    distance_m: float
    pair: int
    names: tuple[str, str]
    point_a: FloatArray
    point_b: FloatArray


def _z_along(direction: FloatArray) -> FloatArray:
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, direction)
    s, c = np.linalg.norm(axis), float(z @ direction)
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = axis / s
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    out: FloatArray = np.eye(3) + s * kx + (1 - c) * kx @ kx
    return out


def convex_hull(vertices: FloatArray, triangles: np.ndarray) -> coal.CollisionGeometry:
    """The ``coal.Convex`` hull of a triangle mesh (vertices in its own frame, m)."""
    mesh = coal.BVHModelOBBRSS()
    mesh.beginModel(0, 0)
    mesh.addVertices(np.asarray(vertices, dtype=float))
    mesh.addTriangles(np.asarray(triangles, dtype=np.int64))
    mesh.endModel()
    mesh.buildConvexHull(True, "Qt")
    return mesh.convex


def obstacle_geometry(obstacle: Obstacle) -> coal.CollisionGeometry:
    """The coal shape of ``obstacle`` in its own frame."""
    size = obstacle.size_m
    if obstacle.kind is ObstacleKind.BOX:
        return coal.Box(*size)
    if obstacle.kind is ObstacleKind.CYLINDER:
        return coal.Cylinder(size[0], size[1])
    if obstacle.kind is ObstacleKind.SPHERE:
        return coal.Sphere(size[0])
    if obstacle.kind is ObstacleKind.HALFSPACE:
        return coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)
    return convex_hull(np.asarray(obstacle.vertices_m), np.asarray(obstacle.triangles))


class ExactClearance:
    """Pinocchio + coal clearance over the pairs of a :class:`BatchClearance` (same order)."""

    def __init__(self, batch: BatchClearance, tool: Tool) -> None:
        self.batch = batch
        arm = batch.arm
        self.model = pin.buildModelFromXML(arm_urdf(arm, None, tool))
        self.data = self.model.createData()
        geom = pin.GeometryModel()
        bodies = batch.bodies
        ids = []
        for k, name in enumerate(bodies.names):
            if name == "tool" and tool.collision_mesh is not None:
                mesh = tool.collision_mesh
                hull = convex_hull(np.asarray(mesh.vertices_m), np.asarray(mesh.triangles))
                flange = pin.SE3(np.eye(3), np.array([0.0, 0.0, arm.flange_offset_m]))
                ids.append(geom.addGeometryObject(pin.GeometryObject(name, arm.n_joints, flange, hull)))
                continue
            a, b, r = bodies.a[k], bodies.b[k], float(bodies.radius[k])
            length = float(np.linalg.norm(b - a))
            shape = coal.Capsule(r, length) if length > 0 else coal.Sphere(r)
            rot = _z_along((b - a) / length) if length > 0 else np.eye(3)
            joint = int(bodies.frame[k])
            ids.append(geom.addGeometryObject(pin.GeometryObject(name, joint, pin.SE3(rot, (a + b) / 2), shape)))
        for obstacle in batch.environment.obstacles:
            placement = pin.SE3(obstacle.pose[:3, :3].copy(), obstacle.pose[:3, 3].copy())
            ids.append(geom.addGeometryObject(pin.GeometryObject(obstacle.name, 0, placement,
                                                                 obstacle_geometry(obstacle))))  # fmt: skip
        n_bodies = len(bodies.names)
        for i, j in bodies.self_pairs:
            geom.addCollisionPair(pin.CollisionPair(ids[int(i)], ids[int(j)]))
        for m, o in zip(batch.pairs.env_body, batch.pairs.env_obstacle, strict=True):
            geom.addCollisionPair(pin.CollisionPair(ids[int(m)], ids[n_bodies + int(o)]))
        self.geom = geom
        self.geom_data = pin.GeometryData(geom)

    def pair_distances(self, q: FloatArray) -> FloatArray:
        """Signed distance of every checked pair at one configuration ``q (7,)`` (m)."""
        pin.computeDistances(self.model, self.data, self.geom, self.geom_data, np.asarray(q, dtype=float))
        return np.array([res.min_distance for res in self.geom_data.distanceResults])

    def nearest(self, q: FloatArray) -> ExactPair:
        """The nearest pair at configuration ``q (7,)``, with its nearest points."""
        values = self.pair_distances(q)
        k = int(np.argmin(values))
        res = self.geom_data.distanceResults[k]
        return ExactPair(float(values[k]), k, self.batch.pairs.names[k], np.array(res.getNearestPoint1()),
                         np.array(res.getNearestPoint2()))  # fmt: skip

    def clearance(self, q: FloatArray) -> tuple[FloatArray, np.ndarray]:
        """Smallest signed distance ``(N,)`` and its pair ``(N,)`` of configurations ``q (N, 7)``, one at a time."""
        q = np.asarray(q, dtype=float).reshape(-1, self.model.nq)
        distance = np.full(q.shape[0], np.nan)
        pair = np.full(q.shape[0], -1, dtype=np.int64)
        results = self.geom_data.distanceResults
        for row in range(q.shape[0]):
            if np.isfinite(q[row]).all():
                # computeDistances returns the index of the nearest pair: no list of all 104 results.
                k = int(pin.computeDistances(self.model, self.data, self.geom, self.geom_data, q[row]))
                pair[row] = k
                distance[row] = results[k].min_distance
        return distance, pair


def base_contacts(arm: SerialArm, environment: Environment, source: str) -> None:
    """Raise :class:`InputError` for the first obstacle that intersects the base cylinder (unless it allows link_0)."""
    base = ARM_COLLISION[arm.name].base_cylinder
    shape = coal.Cylinder(base.radius_m, base.length_m)
    placement = coal.Transform3s(rpy_matrix(base.rpy_rad), np.asarray(base.xyz_m, dtype=float))
    for index, obstacle in enumerate(environment.obstacles):
        if "link_0" in obstacle.allowed:
            continue
        request, result = coal.DistanceRequest(), coal.DistanceResult()
        pose = coal.Transform3s(obstacle.pose[:3, :3].copy(), obstacle.pose[:3, 3].copy())
        coal.distance(shape, placement, obstacle_geometry(obstacle), pose, request, result)
        if result.min_distance < 0:
            raise InputError(
                f"obstacle {obstacle.name!r} intersects the robot's base (link_0) by "
                f"{-result.min_distance * 1000:.1f} mm: move it, or list link_0 in its allowed_contacts "
                "if the robot stands on it",
                file=source, line=obstacle.line, field=f"environment[{index}]",
            )  # fmt: skip
