"""Batched conservative clearance: the smallest signed distance over the checked pairs, per configuration.

:class:`BatchClearance` evaluates configurations ``q (N, 7)`` in chunks with numpy
only, configurations on the last (contiguous) axis (:mod:`pipeline.collision.frames`).
Every body is a capsule (segment + radius); every pair gets a value that never exceeds
its exact distance when the pair is separated and is negative when it penetrates:

- capsule–capsule, capsule–sphere and capsule–half-space values are exact closed forms;
- against boxes, cylinders and meshes (a mesh is bounded by the box of its vertices in
  its own frame, which holds its convex hull) the capsule's segment is sampled at ``S``
  points and ``min_k sdf(p_k) − h/2 − r`` is used: a signed distance field is
  1-Lipschitz and every point of the segment lies within ``h/2`` of a sample (``h`` the
  spacing, at most :data:`SAMPLE_SPACING_M`). It understates the exact value by at most
  :attr:`BatchClearance.slack_m` (which adds, for a tool mesh, how far the tool's capsule
  reaches beyond the mesh's hull), so a caller lets coal decide states within that of a
  threshold.

:meth:`BatchClearance.evaluate` wants only the minimum over the pairs, and finds it by
pruning (:mod:`pipeline.collision.broad`): every pair first gets two bounds from one
dense pass over bounding spheres (a lower ``lb`` and an upper ``ub`` on its exact
distance); ``U = min ub`` bounds the minimum from above; only pairs with ``lb < U`` are
refined (a tighter point bound, then the value above). A pair left unrefined keeps its
``lb ≥ U``, so it cannot lower the minimum and never exceeds its exact distance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.collision.bodies import RobotBodies, environment_pairs, robot_bodies
from pipeline.collision.broad import ObstacleBall, obstacle_ball, refine_obstacle, refine_self
from pipeline.collision.frames import link_frames, place_points
from pipeline.robots.model import SerialArm, Tool
from pipeline.tasks.environment import Environment, ObstacleKind
from pipeline.types import FloatArray

SAMPLE_SPACING_M = 0.02
CHUNK_CONFIGURATIONS = 4096


@dataclass(frozen=True)
class PairTable:
    """The checked pairs, in one order shared by the batched and the exact model.

    Pair ``k`` is self pair ``k`` for ``k < n_self``; then ``(body[k], obstacle[k])``.
    """

    names: tuple[tuple[str, str], ...]
    n_self: int
    env_body: np.ndarray  # (E,) body index of environment pair k - n_self
    env_obstacle: np.ndarray  # (E,) obstacle index


@dataclass(frozen=True)
class Clearance:
    """Clearance of N configurations: smallest signed distance (m, NaN for NaN q) and its pair (−1 none)."""

    distance_m: FloatArray  # (N,)
    pair: np.ndarray  # (N,) int index into PairTable.names


@dataclass(frozen=True)
class Placed:
    """Segment ends and midpoints of every body at N configurations, ``(M, 3, N)`` each (base frame, m)."""

    a: FloatArray
    b: FloatArray
    centre: FloatArray


class BatchClearance:
    """Conservative clearance of an arm with its tool in an environment, vectorised over configurations."""

    def __init__(self, arm: SerialArm, tool: Tool, environment: Environment) -> None:
        self.arm = arm
        self.bodies: RobotBodies = robot_bodies(arm, tool)
        self.environment = environment
        bodies, obstacles = self.bodies, environment.obstacles
        mask = environment_pairs(bodies, environment)
        env_body, env_obstacle = np.nonzero(mask)
        names = [(bodies.names[i], bodies.names[j]) for i, j in bodies.self_pairs]
        names += [(bodies.names[m], obstacles[o].name) for m, o in zip(env_body, env_obstacle, strict=True)]
        n_self = len(bodies.self_pairs)
        self.pairs = PairTable(tuple(names), n_self, env_body, env_obstacle)
        length = np.linalg.norm(bodies.b - bodies.a, axis=-1)
        self.n_samples = max(2, int(np.ceil(length.max() / SAMPLE_SPACING_M)) + 1)
        sampled = [o.kind in (ObstacleKind.BOX, ObstacleKind.CYLINDER, ObstacleKind.MESH) for o in obstacles]
        self._half_spacing = length / (self.n_samples - 1) / 2
        self.slack_m = (float(self._half_spacing.max()) if any(sampled) else 0.0) + bodies.tool_excess_m
        self._half_length = length / 2
        self._reach = self._half_length + bodies.radius  # bounding-sphere radius of each body
        self._capsule = np.flatnonzero(length > 0)
        self._origins = (arm.origin_rotations(), arm.origin_translations())
        self._balls: list[ObstacleBall] = [obstacle_ball(o) for o in obstacles]
        # Dense pass over the ball obstacles (not half-spaces): moving bodies × balls.
        self._moving = np.flatnonzero(bodies.frame > 0)
        self._ball_ids = np.array([o for o, b in enumerate(self._balls) if b.kind is not ObstacleKind.HALFSPACE], int)
        self._ball_centres = np.array([self._balls[o].centre for o in self._ball_ids]).reshape(-1, 3).T.copy()
        place_of_body = np.full(len(bodies.names), -1)
        place_of_body[self._moving] = np.arange(self._moving.size)
        place_of_ball = np.full(len(obstacles), -1)
        place_of_ball[self._ball_ids] = np.arange(self._ball_ids.size)
        dense = place_of_ball[env_obstacle] >= 0
        self._dense_rows = n_self + np.flatnonzero(dense)
        self._dense_flat = place_of_body[env_body[dense]] * self._ball_ids.size + place_of_ball[env_obstacle[dense]]
        outer = np.array([b.outer for b in self._balls])
        inner = np.array([b.inner for b in self._balls])
        self._dense_lower = (self._reach[env_body] + outer[env_obstacle])[dense][:, None]
        self._dense_upper = (bodies.radius[env_body] + inner[env_obstacle])[dense][:, None]
        # Rows of each obstacle's pairs in the pair table, and their bodies.
        self._rows = [n_self + np.flatnonzero(env_obstacle == o) for o in range(len(obstacles))]
        self._row_bodies = [env_body[env_obstacle == o] for o in range(len(obstacles))]

    def place(self, q: FloatArray) -> Placed:
        """Segment ends and midpoints of every body at finite configurations ``q (N, 7)``."""
        frames = link_frames(self.arm, np.ascontiguousarray(np.asarray(q, dtype=float).T), self._origins)
        bodies = self.bodies
        a = place_points(frames, bodies.frame, bodies.a)
        b = a.copy()
        cap = self._capsule
        if cap.size:
            b[cap] = place_points(frames, bodies.frame[cap], bodies.b[cap])
        centre = a.copy()
        if cap.size:
            centre[cap] += b[cap]
            centre[cap] *= 0.5
        return Placed(a, b, centre)

    def segments(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """World segment ends ``(N, M, 3)`` of every body at configurations ``q (N, 7)``."""
        placed = self.place(q)
        return placed.a.transpose(2, 0, 1), placed.b.transpose(2, 0, 1)

    def evaluate(self, q: FloatArray) -> Clearance:
        """Clearance of configurations ``q (..., 7)`` (rad); leading shape kept."""
        q = np.asarray(q, dtype=float)
        lead = q.shape[:-1]
        flat = q.reshape(-1, q.shape[-1])
        distance = np.full(flat.shape[0], np.nan)
        pair = np.full(flat.shape[0], -1, dtype=np.int64)
        finite = np.isfinite(flat).all(axis=-1)
        rows = np.flatnonzero(finite)
        if not self.pairs.names:
            distance[rows] = np.inf
            return Clearance(distance.reshape(lead), pair.reshape(lead))
        for start in range(0, rows.size, CHUNK_CONFIGURATIONS):
            chunk = rows[start : start + CHUNK_CONFIGURATIONS]
            values = self._values(flat[chunk], prune=True)
            best = np.argmin(values, axis=0)
            distance[chunk] = values[best, np.arange(chunk.size)]
            pair[chunk] = best
        return Clearance(distance.reshape(lead), pair.reshape(lead))

    def pair_distances(self, q: FloatArray) -> FloatArray:
        """Conservative signed distance of every checked pair, ``(N, pairs)`` (m), for finite ``q (N, 7)``."""
        return self._values(np.asarray(q, dtype=float).reshape(-1, self.arm.n_joints), prune=False).T

    def _values(self, q: FloatArray, prune: bool) -> FloatArray:
        """Values ``(pairs, N)``: every pair refined (``prune=False``) or only those that can be the minimum."""
        placed = self.place(q)
        n = q.shape[0]
        bodies, n_self = self.bodies, self.pairs.n_self
        values = np.empty((len(self.pairs.names), n))
        upper = np.full(n, np.inf)
        exact_rows = np.zeros(len(self.pairs.names), dtype=bool)
        # Dense pass: bounding spheres (lb into values, ub into upper); half-spaces exactly.
        c = placed.centre
        if n_self:
            i, j = bodies.self_pairs[:, 0], bodies.self_pairs[:, 1]
            gap = c[i] - c[j]
            dist = np.sqrt(np.einsum("skn,skn->sn", gap, gap))
            values[:n_self] = dist - (self._reach[i] + self._reach[j])[:, None]
            np.minimum(upper, (dist - (bodies.radius[i] + bodies.radius[j])[:, None]).min(axis=0), out=upper)
        if self._dense_rows.size:
            gap = c[self._moving][:, :, None, :] - self._ball_centres[None, :, :, None]
            gap *= gap
            dist = gap[:, 0] + gap[:, 1]
            dist += gap[:, 2]
            np.sqrt(dist, out=dist)
            dist = dist.reshape(-1, n)[self._dense_flat]
            values[self._dense_rows] = dist - self._dense_lower
            dist -= self._dense_upper
            np.minimum(upper, dist.min(axis=0), out=upper)
        for o, ball in enumerate(self._balls):
            rows, body = self._rows[o], self._row_bodies[o]
            if rows.size == 0 or ball.kind is not ObstacleKind.HALFSPACE:
                continue
            height = np.minimum(
                np.einsum("k,mkn->mn", ball.normal, placed.a[body]), np.einsum("k,mkn->mn", ball.normal, placed.b[body])
            )
            exact = height - (ball.offset + bodies.radius[body][:, None])
            values[rows] = exact
            exact_rows[rows] = True
            np.minimum(upper, exact.min(axis=0), out=upper)
        # Refinement of the pairs that can still be the minimum.
        todo = ~exact_rows[:, None] & ((values < upper[None, :]) if prune else np.ones((1, n), dtype=bool))
        upper2 = upper.copy()
        deferred = []
        if n_self:
            k, m = np.nonzero(todo[:n_self])
            if k.size:
                values[k, m] = refine_self(placed, bodies, k, m)
                np.minimum.at(upper2, m, values[k, m])
        for o, ball in enumerate(self._balls):
            rows = self._rows[o]
            if rows.size == 0 or ball.kind is ObstacleKind.HALFSPACE:
                continue
            k, m = np.nonzero(todo[rows])
            if k.size == 0:
                continue
            body = self._row_bodies[o][k]
            point_bound, upper_bound = refine_obstacle(ball, placed, bodies, self._reach, body, m)
            values[rows[k], m] = point_bound
            if upper_bound is not None:
                np.minimum.at(upper2, m, upper_bound)
            if ball.sampled:
                deferred.append((o, k, m, body))
        for o, k, m, body in deferred:
            rows, ball = self._rows[o], self._balls[o]
            if prune:
                keep = values[rows[k], m] < upper2[m]
                k, m, body = k[keep], m[keep], body[keep]
            if k.size:
                sampled = ball.sampled_bound(placed, bodies, self._half_spacing, self.n_samples, body, m)
                values[rows[k], m] = np.maximum(values[rows[k], m], sampled)
        return values
