"""Bounds of body–obstacle and body–body distances, dense (bounding spheres) and gathered (refinement).

Each obstacle is summarised by an :class:`ObstacleBall`: a centre with an outer radius
(the ball holds the obstacle) and an inner one (the ball lies inside it). For a body of
segment midpoint ``c``, radius ``r`` and bounding-sphere radius ``ρ = |b − a|/2 + r``:

- ``|c − p| − ρ − R_outer`` is a lower bound of the pair's signed distance (negative
  when they penetrate, for some point of the body is then within ``ρ`` of ``c`` and
  inside the ball);
- ``|c − p| − r − R_inner`` an upper bound (``c`` is a point of the segment and the
  inner ball a part of the obstacle).

Gathered refinement works on index arrays ``(body, configuration)`` of the survivors.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from pipeline.collision.distances import box_sdf, cylinder_sdf, point_segment_distance, segment_segment_distance
from pipeline.tasks.environment import Obstacle, ObstacleKind
from pipeline.types import FloatArray

if TYPE_CHECKING:
    from pipeline.collision.batch import Placed
    from pipeline.collision.bodies import RobotBodies


@dataclass(frozen=True)
class ObstacleBall:
    """An obstacle prepared for the bounds (base frame, m).

    ``rot``/``origin`` place the obstacle's own frame (for boxes, cylinders and mesh
    boxes: their centre), ``half`` holds the box's half sides or the cylinder's
    (radius, radius, half length); ``normal``/``offset`` the half-space ``n·x ≤ offset``.
    """

    kind: ObstacleKind
    centre: FloatArray
    outer: float
    inner: float
    rot: FloatArray
    origin: FloatArray
    half: FloatArray
    normal: FloatArray
    offset: float
    exact_upper: bool  # the point bound's upper value is an upper bound (not for a mesh's box)

    @property
    def sampled(self) -> bool:
        """The pair's value is the sampled bound (boxes, cylinders, meshes)."""
        return self.kind in (ObstacleKind.BOX, ObstacleKind.CYLINDER, ObstacleKind.MESH)

    def sdf(self, local: FloatArray) -> FloatArray:
        """Signed distance of points ``local (..., 3)`` (obstacle frame) to the box or cylinder."""
        if self.kind is ObstacleKind.CYLINDER:
            return cylinder_sdf(local, self.half[0], self.half[2])
        return box_sdf(local, self.half)

    def sampled_bound(
        self, placed: Placed, bodies: RobotBodies, half_spacing: FloatArray, samples: int, body: np.ndarray,
        config: np.ndarray,
    ) -> FloatArray:  # fmt: skip
        """``min_k sdf(p_k) − h/2 − r`` over ``samples`` points of each gathered body's segment."""
        la = (placed.a[body, :, config] - self.origin) @ self.rot
        lb = (placed.b[body, :, config] - self.origin) @ self.rot
        t = np.linspace(0.0, 1.0, samples)
        points = la[:, None, :] + t[None, :, None] * (lb - la)[:, None, :]
        out: FloatArray = self.sdf(points).min(axis=-1) - half_spacing[body] - bodies.radius[body]
        return out


def obstacle_ball(obstacle: Obstacle) -> ObstacleBall:
    """The :class:`ObstacleBall` of ``obstacle``."""
    rot, pos = obstacle.pose[:3, :3], obstacle.pose[:3, 3]
    none = np.zeros(3)
    kind = obstacle.kind
    if kind is ObstacleKind.HALFSPACE:
        normal = rot[:, 2]
        return ObstacleBall(kind, pos, np.inf, np.inf, rot, pos, none, normal, float(normal @ pos), True)
    if kind is ObstacleKind.SPHERE:
        r = float(obstacle.size_m[0])
        return ObstacleBall(kind, pos, r, r, rot, pos, none, none, 0.0, True)
    if kind is ObstacleKind.BOX:
        half = np.asarray(obstacle.size_m, dtype=float) / 2
        return ObstacleBall(kind, pos, float(np.linalg.norm(half)), float(half.min()), rot, pos, half, none, 0.0, True)
    if kind is ObstacleKind.CYLINDER:
        radius, half_length = float(obstacle.size_m[0]), float(obstacle.size_m[1]) / 2
        half = np.array([radius, radius, half_length])
        outer, inner = float(np.hypot(radius, half_length)), min(radius, half_length)
        return ObstacleBall(kind, pos, outer, inner, rot, pos, half, none, 0.0, True)
    # A mesh: its hull holds the vertex mean; the ball about it through the farthest vertex holds the hull.
    vertices = np.asarray(obstacle.vertices_m, dtype=float)
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    mean = vertices.mean(axis=0)
    outer = float(np.linalg.norm(vertices - mean, axis=1).max())
    return ObstacleBall(kind, pos + rot @ mean, outer, 0.0, rot, pos + rot @ ((lo + hi) / 2), (hi - lo) / 2, none,
                        0.0, False)  # fmt: skip


def refine_self(placed: Placed, bodies: RobotBodies, pair: np.ndarray, config: np.ndarray) -> FloatArray:
    """Exact capsule–capsule distances of self pairs ``pair`` at configurations ``config`` (gathered)."""
    i, j = bodies.self_pairs[pair, 0], bodies.self_pairs[pair, 1]
    d = segment_segment_distance(
        placed.a[i, :, config], placed.b[i, :, config], placed.a[j, :, config], placed.b[j, :, config]
    )
    out: FloatArray = d - bodies.radius[i] - bodies.radius[j]
    return out


def refine_obstacle(
    ball: ObstacleBall, placed: Placed, bodies: RobotBodies, reach: FloatArray, body: np.ndarray, config: np.ndarray
) -> tuple[FloatArray, FloatArray | None]:
    """A tighter lower bound of gathered body–obstacle pairs and, where one holds, an upper bound.

    A sphere gets its exact capsule distance (both); a box or cylinder the signed distance
    of the segment midpoint less the bounding-sphere radius (lower) and less the body
    radius (upper); a mesh's box the lower one only.
    """
    radius = bodies.radius[body]
    if ball.kind is ObstacleKind.SPHERE:
        exact: FloatArray = (
            point_segment_distance(ball.centre, placed.a[body, :, config], placed.b[body, :, config])
            - ball.outer
            - radius
        )
        return exact, exact
    local = (placed.centre[body, :, config] - ball.origin) @ ball.rot
    sdf = ball.sdf(local)
    return sdf - reach[body], (sdf - radius) if ball.exact_upper else None
